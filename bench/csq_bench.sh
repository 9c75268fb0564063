#!/usr/bin/env bash
# FLIR sequences, side by side in one run (figures in docs/performance.md, ".csq and .seq"):
#  1. every frame of the committed .csq fixtures and of a generated 200-frame 640x512 .csq
#     decoded by CharLS (pillow-jpls, bench/csq_decode.py, frames located by its own FFF walk)
#     and by photonlab (csq_counts): identical counts on every frame, else the run fails;
#  2. decode throughput of those 200 frames: CharLS in one Python process (file in memory)
#     against photonlab's csq_counts process (reading the file) at RAYON_NUM_THREADS=1 and 2;
#  3. a 500-frame .seq (the bundled T420 frame 500 times) to a temperature TIFF:
#     `photonlab ir temperature` against flirpy 0.6.2's Splitter (bench/seq_flirpy.py);
#  4. peak RSS (GNU time) of `photonlab ir temperature` on 100 and on 1000 frames.
#
#   bench/csq_bench.sh [VENV=/work/venv-bench] [RUNS=10]
#
# The venv: python3 -m venv VENV && VENV/bin/pip install pillow pillow-jpls flirpy==0.6.2
# numpy tifffile. Needs hyperfine and GNU time; run on an otherwise idle machine.
set -euo pipefail
cd "$(dirname "$0")/.."
VENV=${1:-/work/venv-bench}
RUNS=${2:-10}
PY=$VENV/bin/python
T=${CARGO_TARGET_DIR:-target}/release
cargo build --release -p photonlab-cli -p photonlab-tools --bin photonlab --bin csq_counts --bin make_csq
DIR=$(mktemp -d)
trap 'rm -rf "$DIR"' EXIT
lscpu | grep -E "Model name|^CPU\(s\)"

echo "== 1. counts against CharLS"
"$T/make_csq" --bench "$DIR/big.csq" 200
for f in assets/infrared/*.csq "$DIR/big.csq"; do
  "$T/csq_counts" "$f" "$DIR/counts.u16" 2>/dev/null
  "$PY" bench/csq_decode.py compare "$f" "$DIR/counts.u16"
done
ls -l "$DIR/big.csq" | awk '{print "big.csq:", $5, "bytes"}'

echo "== 2. decode throughput, 200 frames of 640x512"
"$PY" bench/csq_decode.py time "$DIR/big.csq" "$RUNS"
for threads in 1 2; do
  RAYON_NUM_THREADS=$threads hyperfine -N -w 2 -r "$RUNS" --export-json "$DIR/h.json" \
    "$T/csq_counts $DIR/big.csq" >/dev/null
  "$PY" -c "import json;r=json.load(open('$DIR/h.json'))['results'][0];t=sorted(r['times']);print(f'photonlab csq_counts, $threads thread(s): median {r[\"median\"]:.3f} s (range {t[0]:.3f}..{t[-1]:.3f}, {len(t)} runs), {200/r[\"median\"]:.1f} frames/s')"
done

echo "== 3. .seq -> temperature TIFF, 500 frames of 320x240"
for n in 100 500 1000; do
  "$PY" -c "import sys;d=open('assets/infrared/flir_t420.fff','rb').read();open('$DIR/t$n.seq','wb').write(d*$n)"
done
hyperfine -N -w 1 -r 5 --prepare "rm -f $DIR/t.tiff" --export-json "$DIR/h.json" \
  "$T/photonlab ir temperature --input $DIR/t500.seq --out $DIR/t.tiff" >/dev/null
"$PY" -c "import json;r=json.load(open('$DIR/h.json'))['results'][0];t=sorted(r['times']);print(f'photonlab ir temperature, 500 frames: median {r[\"median\"]:.3f} s (range {t[0]:.3f}..{t[-1]:.3f}, {len(t)} runs), {500/r[\"median\"]:.0f} frames/s')"
"$PY" bench/seq_flirpy.py "$DIR/t500.seq" "$DIR/flirpy" 3 2>/dev/null | head -1

echo "== 4. peak RSS of ir temperature"
for n in 100 1000; do
  rm -f "$DIR/t.tiff"
  /usr/bin/time -v "$T/photonlab" ir temperature --input "$DIR/t$n.seq" --out "$DIR/t.tiff" \
    2>&1 >/dev/null | awk -v n="$n" '/Maximum resident/ {printf "%d frames: peak RSS %.1f MiB\n", n, $6/1024}'
done
