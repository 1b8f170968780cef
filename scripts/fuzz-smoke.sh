#!/usr/bin/env bash
# Bounded fuzzing of every cargo-fuzz target in fuzz/ (one reader per mesh format, format
# detection, .lattice.json, .take.json, .surface.json, and the whole deform path), starting from the committed seeds in
# fuzz/corpus/<target>/. Exits non-zero if any target crashes, hangs, leaks past the RSS limit or
# times out on an input; the offending input is kept under fuzz/artifacts/<target>/.
#
#   bash scripts/fuzz-smoke.sh                 # 30 s per target
#   FUZZ_SECONDS=600 bash scripts/fuzz-smoke.sh obj ply   # longer, chosen targets
#
# Needs a nightly toolchain and cargo-fuzz (`cargo install cargo-fuzz`); without them it says so
# and exits 0, so it can sit in CI on machines that have neither.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

seconds="${FUZZ_SECONDS:-30}"
rss_mb="${FUZZ_RSS_MB:-2048}"
niceness="${FUZZ_NICE:-19}"

if ! cargo +nightly --version >/dev/null 2>&1; then
  echo "fuzz-smoke: skipped: no nightly toolchain (rustup toolchain install nightly)"
  exit 0
fi
if ! cargo +nightly fuzz --version >/dev/null 2>&1; then
  echo "fuzz-smoke: skipped: cargo-fuzz is not installed (cargo install cargo-fuzz)"
  exit 0
fi

all=(gltf glb scene obj stl ply off detect lattice_json take_json surface_json deform)
targets=("$@")
((${#targets[@]})) || targets=("${all[@]}")

# Largest input per target: enough for the seeds and their mutations, small enough that every
# execution stays fast.
max_len() {
  case "$1" in
    deform) echo 4096 ;;
    lattice_json | take_json | surface_json) echo 16384 ;;
    *) echo 32768 ;;
  esac
}

echo "==> building fuzz targets (nightly, address sanitizer, debug assertions)"
nice -n "$niceness" cargo +nightly fuzz build

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
failed=()
for t in "${targets[@]}"; do
  if [[ ! -d "fuzz/corpus/$t" ]]; then
    echo "fuzz-smoke: unknown target $t (have: ${all[*]})" >&2
    exit 2
  fi
  # New inputs go to a scratch corpus, so the committed seeds stay as they are.
  mkdir -p "$work/$t"
  echo "==> $t: ${seconds}s, -max_len=$(max_len "$t"), -rss_limit_mb=$rss_mb"
  if ! nice -n "$niceness" cargo +nightly fuzz run "$t" "$work/$t" "fuzz/corpus/$t" -- \
    -max_total_time="$seconds" -max_len="$(max_len "$t")" -rss_limit_mb="$rss_mb" \
    -malloc_limit_mb="$rss_mb" -timeout=20 -print_final_stats=1 2>"$work/$t.log"; then
    tail -n 60 "$work/$t.log" >&2
    failed+=("$t")
  else
    grep -E '^(stat::number_of_executed_units|stat::peak_rss_mb)' "$work/$t.log" || true
  fi
done

if ((${#failed[@]})); then
  echo "fuzz-smoke: FAILED: ${failed[*]} (inputs under fuzz/artifacts/)" >&2
  exit 1
fi
echo "fuzz-smoke: ${#targets[@]} target(s) ran ${seconds}s each without a crash"
