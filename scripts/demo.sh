#!/usr/bin/env bash
# The main job: build the CLI and deform the embedded Stanford bunny with and without volume
# preservation, printing volumes and per-stage times; writes target/demo-bunny.glb.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
command -v cargo >/dev/null || { echo "this project needs a Rust toolchain (rustup)" >&2; exit 1; }
cargo run --release --quiet -- demo -o target/demo-bunny.glb "$@"
