#!/usr/bin/env bash
# Installs what building and testing need, idempotently (skips what is already there):
#   bash scripts/setup.sh web    # the demo page: node/npm, the wasm32 target (stable and nightly,
#                                #   with nightly's rust-src), wasm-bindgen-cli
#   bash scripts/setup.sh all    # + rustfmt/clippy, lavapipe, Chromium + chromedriver,
#                                #   Firefox ESR + geckodriver, Xvfb, cargo-fuzz
# Used by scripts/serve.sh (web) and .ci/run (all).
set -euo pipefail
what=${1:-all}

if ! command -v cargo >/dev/null; then
  echo "cargo not found: this project needs a Rust toolchain (rustup, stable >= 1.88: the meshopt decoder, meshoptimizer-rs, needs 1.88)" >&2
  exit 1
fi
if [[ $what == all ]]; then
  for component in rustfmt clippy; do
    if ! rustup component list --installed 2>/dev/null | grep -q "^$component"; then
      rustup component add "$component"
    fi
  done
fi
# Debian packages: node/npm (the npm package, the page's TypeScript, playwright-core); for the
# tests also lavapipe (Vulkan on the CPU) for the native GPU tests, and Chromium with its
# driver for the browser tests (Debian's, never a downloaded browser).
need_apt=()
command -v node >/dev/null || need_apt+=(nodejs)
command -v npm >/dev/null || need_apt+=(npm)
if [[ $what == all ]]; then
  command -v dpkg-deb >/dev/null || need_apt+=(dpkg)
  [[ -e /usr/share/vulkan/icd.d/lvp_icd.x86_64.json ]] || need_apt+=(mesa-vulkan-drivers)
  command -v chromium >/dev/null || need_apt+=(chromium)
  command -v chromedriver >/dev/null || need_apt+=(chromium-driver)
  # A second WebGPU implementation for the browser parity tests (wgpu inside Firefox, on
  # lavapipe), next to Chromium's Dawn on SwiftShader.
  command -v firefox-esr >/dev/null || need_apt+=(firefox-esr)
  # Xvfb for the example app's e2e: Firefox has WebGL only when not headless.
  command -v xvfb-run >/dev/null || need_apt+=(xvfb)
  command -v xauth >/dev/null || need_apt+=(xauth)
fi
if ((${#need_apt[@]})); then
  apt-get update
  DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "${need_apt[@]}"
fi
# wasm: the target, and the wasm-bindgen CLI / test runner matching the crates' pinned 0.2.130.
rustup target list --installed | grep -q '^wasm32-unknown-unknown$' || rustup target add wasm32-unknown-unknown
# The threaded wasm build (js/scripts/build.sh) rebuilds std with atomics: nightly Rust with its
# rust-src and wasm32 target.
cargo +nightly --version >/dev/null 2>&1 || rustup toolchain install nightly --profile minimal
rustup component list --toolchain nightly --installed | grep -q '^rust-src' ||
  rustup component add rust-src --toolchain nightly
rustup target list --toolchain nightly --installed | grep -q '^wasm32-unknown-unknown$' ||
  rustup target add wasm32-unknown-unknown --toolchain nightly
if [[ "$(wasm-bindgen --version 2>/dev/null)" != "wasm-bindgen 0.2.130" ]]; then
  cargo install wasm-bindgen-cli --version 0.2.130
fi
# geckodriver drives Firefox for wasm-bindgen-test (built from crates.io, ~3 min once).
if [[ $what == all ]] && [[ "$("$HOME/.cargo/bin/geckodriver" --version 2>/dev/null | head -n1)" != "geckodriver 0.37.1"* ]]; then
  echo "installing geckodriver 0.37.1 (cargo install, a few minutes once)"
  cargo install geckodriver --version 0.37.1
fi
# Fuzzing needs nightly (this kind of machine has it) and cargo-fuzz from crates.io.
if [[ $what == all ]] && cargo +nightly --version >/dev/null 2>&1 && ! cargo +nightly fuzz --version >/dev/null 2>&1; then
  cargo install cargo-fuzz
fi
cargo --version
rustc --version
node --version
