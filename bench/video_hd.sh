#!/usr/bin/env bash
# `photonlab nuc video` at 640x512 and 1280x1024, 16-bit, whole process with
# I/O (multi-page TIFF file and raw standard input), --s auto / fixed / tracked, and auto / fixed
# with --map-every 8 (MIRE on key frames, column maps in between): hyperfine
# medians (fps = frames / median), peak memory (/usr/bin/time -v), the latency probe of
# `experiments/src/bin/video_hd.rs` and its per-stage profile. Run on an otherwise idle machine.
#
#   bench/video_hd.sh [FRAMES=200] [RUNS=10]
#
# Needs hyperfine (`cargo install hyperfine` or `apt-get install hyperfine`) and GNU time.
set -euo pipefail
cd "$(dirname "$0")/.."
FRAMES=${1:-200}
RUNS=${2:-10}
cargo build --release -p photonlab-tools -p photonlab-experiments --bin video_sequence --bin video_hd
cargo build --release -p photonlab-cli
BIN=target/release/photonlab
EX=target/release
DIR=$(mktemp -d)
trap 'rm -rf "$DIR"' EXIT
for size in 640x512 1280x1024; do
  w=${size%x*}; h=${size#*x}
  "$EX/video_sequence" "$DIR/seq_$size.tiff" "$FRAMES" "$w" "$h"
  # The same frames as a raw little-endian u16 stream (what a camera link delivers).
  "$BIN" nuc video --input "$DIR/seq_$size.tiff" --out "$DIR/raw_$size" --window 0 --s 0 \
    --frame-ext raw >/dev/null
  cat "$DIR"/raw_"$size"/*.raw > "$DIR/seq_$size.raw"
  rm -rf "$DIR/raw_$size"
done
for size in 640x512 1280x1024; do
  for s in auto fixed tracked "auto --map-every 8" "fixed --map-every 8"; do
    tiff="$BIN nuc video --input $DIR/seq_$size.tiff --out $DIR/out.tiff --s $s"
    raw="$BIN nuc video --input - --raw $size:u16le --out $DIR/out.tiff --s $s < $DIR/seq_$size.raw"
    hyperfine -N -w 1 -r "$RUNS" --export-json "$DIR/h.json" "$tiff" >/dev/null 2>&1 || \
      hyperfine -w 1 -r "$RUNS" --export-json "$DIR/h.json" "$tiff" >/dev/null
    t_tiff=$(python3 -c "import json;print(json.load(open('$DIR/h.json'))['results'][0]['median'])")
    hyperfine -w 1 -r "$RUNS" --export-json "$DIR/h.json" "$raw" >/dev/null
    t_raw=$(python3 -c "import json;print(json.load(open('$DIR/h.json'))['results'][0]['median'])")
    rss=$(/usr/bin/time -v $tiff 2>&1 >/dev/null | awk '/Maximum resident/ {print $6}')
    python3 -c "f=$FRAMES; print(f'$size --s $s: TIFF {f/$t_tiff:.1f} fps (median {$t_tiff:.3f} s), raw stdin {f/$t_raw:.1f} fps (median {$t_raw:.3f} s), peak RSS {$rss/1024:.0f} MiB')"
  done
done
# Latency on a paced raw-rate stream (frames handed over at the camera's rate), W = 8 and causal.
for s in auto fixed tracked; do
  "$EX/video_hd" latency "$DIR/seq_1280x1024.tiff" 30 8 "$s"
  "$EX/video_hd" latency "$DIR/seq_1280x1024.tiff" 30 8 causal "$s"
done
"$EX/video_hd" profile "$DIR/seq_1280x1024.tiff" 60
