#!/bin/sh
# The noise-estimator variants of docs/nuc/noise.md ("Variants that did
# not replace it"), each scored on the σ table of `nuc_sigma` (not run by CI).
# From the repository root: sh bench/noise_variants.sh. Builds bench/noise_variants.patch in a
# temporary worktree (removed at exit), prints one summary line per variant.
set -eu
ROOT=$(pwd)
WT=$(mktemp -d)
OUT=$(mktemp -d)
trap 'git -C "$ROOT" worktree remove --force "$WT" 2>/dev/null || rm -rf "$WT"; rm -rf "$OUT"' EXIT INT TERM
git worktree add --detach "$WT" HEAD >/dev/null
git -C "$WT" apply "$ROOT/bench/noise_variants.patch"
( cd "$WT" && cargo build --release --quiet -p photonlab-experiments --bin nuc_sigma )
EX="${CARGO_TARGET_DIR:-$WT/target}/release/nuc_sigma"
run() { name=$1; shift; env "$@" "$EX" > "$OUT/$name.txt"; }
run default X=1
for t in 6 7; do
  run "split k+l<=$t, chi 0.9" PL_SPLIT=chi PL_T=$t PL_CONF=0.9
  run "split k+l<=$t, flattest 10%" PL_SPLIT=rank PL_T=$t PL_Q=0.1
  run "split k+l<=$t, chi 0.9 from flattest 5%" PL_SPLIT=chilow PL_T=$t PL_Q=0.05 PL_CONF=0.9
done
run "split k+l<=8, chi 0.9 from flattest 5%" PL_SPLIT=chilow PL_T=8 PL_Q=0.05 PL_CONF=0.9
for c in 0.5 0.8 0.95; do run "split checkerboard, chi $c" PL_SPLIT=checker PL_CONF=$c; done
for c in 0.8 0.9 0.95; do run "truncation-corrected, chi $c" PL_TRUNC=1 PL_CONF=$c; done
for c in 0.5 0.8; do run "corrected $c, then default" PL_LOW=$c; done
for ov in 1 3; do run "smallest eigenvalue, n over $ov" PL_MIN=$ov; done
python3 - "$OUT" <<'PY'
import math, pathlib, sys
print("| variant | within 20% | misses at the floor | other misses | smooth + man-made misses | textured within 20% | ratio range | mean abs log ratio |")
print("|---|---|---|---|---|---|---|---|")
files = sorted(pathlib.Path(sys.argv[1]).glob("*.txt"), key=lambda p: (p.stem != "default", p.stem))
for f in files:
    ok = tot = floor = own = plain = tex_ok = tex = 0
    lo, hi, err = 9.0, 0.0, 0.0
    for line in f.read_text().splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if not line.startswith("| ") or len(cells) != 8 or "MAD" in cells[1] or cells[0] == "scene":
            continue
        textured = "textured" in cells[0]
        for c in cells[2:7]:
            v = float(c.split()[0])
            tot += 1
            tex += textured
            err += abs(math.log(max(v, 1e-3)))
            lo, hi = min(lo, v), max(hi, v)
            if "✗" not in c:
                ok += 1
                tex_ok += textured
            elif "floor" in c:
                floor += 1
            else:
                own += 1
            plain += "✗" in c and not textured
    print(f"| {f.stem} | {ok}/{tot} | {floor} | {own} | {plain} | {tex_ok}/{tex} | {lo:.2f}–{hi:.2f} | {err / tot:.3f} |")
PY
for cell in "grass 4" "sky 4"; do
  echo
  echo "threshold scan, $cell (clean + noise):"
  # shellcheck disable=SC2086
  PL_CURVE=1 "$EX" curve $cell 2>&1 | grep -v NaN
done
