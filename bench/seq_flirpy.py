#!/usr/bin/env python3
"""flirpy 0.6.2's `.seq` -> temperature TIFF, timed, for the comparison with
`photonlab ir temperature` in `bench/csq_bench.sh`.

Not run by CI. Usage (in a venv with `pip install flirpy==0.6.2 numpy`):

    python bench/seq_flirpy.py FILE.seq OUT_DIR [repeats=3]

Runs `flirpy.io.seq.Splitter(OUT_DIR).process([FILE.seq])` with only the radiometric TIFFs
exported (no preview, no copied `.fff` frames, no ExifTool metadata): per frame, flirpy's
`Fff` reads the calibration, `get_radiometric_image` converts the counts to °C and the
Splitter writes a 16-bit TIFF (kelvin / 0.04). Prints the median and range of the runs and
the number of TIFFs written.
"""

import glob
import os
import shutil
import sys
import time

from flirpy.io.seq import Splitter


def run(seq, out):
    if os.path.exists(out):
        shutil.rmtree(out)
    s = Splitter(out, split_folders=False)
    s.export_meta = False
    s.export_preview = False
    s.split_filetypes = False
    # No ExifTool pass (flirpy reads the calibration from the FFF itself without it).
    s.exiftool.path = None
    t = time.perf_counter()
    s.process([seq])
    dt = time.perf_counter() - t
    return dt, len(glob.glob(os.path.join(out, "*.tiff")))


if __name__ == "__main__":
    if len(sys.argv) < 3:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    seq, out = sys.argv[1], sys.argv[2]
    repeats = int(sys.argv[3]) if len(sys.argv) > 3 else 3
    runs, n = [], 0
    for _ in range(repeats):
        dt, n = run(seq, out)
        runs.append(dt)
    runs.sort()
    med = runs[len(runs) // 2]
    print(
        f"flirpy 0.6.2 Splitter, {n} TIFFs: median {med:.2f} s "
        f"(range {runs[0]:.2f}..{runs[-1]:.2f}, {repeats} runs), {n / med:.1f} frames/s"
    )
    print(f"MEDIAN {med} MIN {runs[0]} MAX {runs[-1]} FRAMES {n}")
