#!/usr/bin/env bash
# Writes the seed corpora fuzz/seeds/<target>/: small valid files (make_fuzz_seeds) plus the
# committed bad-input corpus (tests/corpus/bad/), each file given to the targets of its type.
set -euo pipefail
cd "$(dirname "$0")/.."
rm -rf fuzz/seeds
cargo run -q -p photonlab-tools --bin make_fuzz_seeds -- fuzz/seeds >/dev/null
bad=tests/corpus/bad
add() {
  local target=$1
  shift
  mkdir -p "fuzz/seeds/$target"
  for f in "$@"; do
    if [ -f "$f" ]; then cp "$f" "fuzz/seeds/$target/bad_$(basename "$f")"; fi
  done
}
add png "$bad"/*.png "$bad"/mixed_depth/*.png
add tiff "$bad"/*.tif "$bad"/*.tiff
add pnm "$bad"/*.pgm "$bad"/*.ppm
add fff "$bad"/*.fff
add seq "$bad"/*.seq
add csq "$bad"/*.csq
add megawave "$bad"/*.img
add raw "$bad"/*.raw
add code_text "$bad"/code_*.txt
add density_text "$bad"/density_*.csv
