#!/usr/bin/env bash
# Runs one fuzz target on the stable toolchain:  fuzz/run.sh TARGET [libFuzzer flags...]
#   e.g. fuzz/run.sh png -runs=1000000
# New inputs go to fuzz/corpus/TARGET (not committed), crashes to fuzz/artifacts/TARGET.
# Run fuzz/seed.sh first. RUSTC_BOOTSTRAP lets the stable compiler take the -Z flags that
# cargo-fuzz passes; no sanitizer: the code under test is safe Rust (unsafe_code is denied in
# the workspace), so what the fuzzer looks for is panics, aborts, hangs and memory blow-ups.
set -euo pipefail
cd "$(dirname "$0")/.."
target=$1
shift
mkdir -p "fuzz/corpus/$target"
RUSTC_BOOTSTRAP=1 exec cargo fuzz run --sanitizer none -O "$target" \
  "fuzz/corpus/$target" "fuzz/seeds/$target" -- -timeout=30 -rss_limit_mb=3072 "$@"
