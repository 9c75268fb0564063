#!/usr/bin/env bash
# CI smoke run of every fuzz target: replays the seeds and the bad-input corpus, then fuzzes
# each target for SMOKE_SECONDS (default 8) seconds: about 80 s of fuzzing in all, after
# the build (a few minutes from scratch). Exits non-zero on the first crash, hang or leak
# of memory past the limit; the input that did it is left in fuzz/artifacts/TARGET/.
#   bash fuzz/smoke.sh
set -euo pipefail
cd "$(dirname "$0")/.."
command -v cargo-fuzz >/dev/null 2>&1 || cargo install cargo-fuzz --locked
RUSTC_BOOTSTRAP=1 cargo fuzz build --sanitizer none -O
bash fuzz/seed.sh
log=$(mktemp)
trap 'rm -f "$log"' EXIT
for t in code_text density_text raw fff seq csq megawave png tiff pnm; do
  if ! bash fuzz/run.sh "$t" -max_total_time="${SMOKE_SECONDS:-8}" -print_final_stats=1 >"$log" 2>&1; then
    tail -n 40 "$log"
    echo "fuzz target $t failed; the input is in fuzz/artifacts/$t/" >&2
    exit 1
  fi
  echo "fuzz $t: $(grep -E '^stat::number_of_executed_units' "$log" | awk '{print $2}') executions, no crash"
done
