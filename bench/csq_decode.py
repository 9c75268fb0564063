#!/usr/bin/env python3
"""FLIR `.csq` frames decoded by an independent decoder (CharLS, through pillow-jpls) against
photonlab's, and the decode throughput of both.

Not run by CI. Usage (in a venv with `pip install pillow pillow-jpls numpy`):

    python bench/csq_decode.py compare FILE.csq COUNTS.u16
    python bench/csq_decode.py time FILE.csq [repeats=7]

The frames are located by walking the FFF records here, independently of photonlab: each
frame is an FFF (64-byte header: `FFF\\0`, creator, u32 version, u32 directory offset, u32
entry count, in the byte order in which the version reads below 200), whose directory entries
(32 bytes: u16 type, u16 subtype, u32 version, u32 index, u32 offset, u32 length) give the
raw thermal record (type 1, subtype 4): a 32-byte header (u16 width and height at bytes 2
and 4, in the order of its byte-order marker 2) then one JPEG-LS stream. The next frame
starts where the farthest record (or the directory) of this one ends.

`compare` decodes every frame with CharLS and compares it with COUNTS.u16 (photonlab's
counts of every frame, u16 little-endian, frame after frame, as `csq_counts` of
photonlab-tools writes them): prints the frame count and the number of differing frames.
`time` decodes every frame `repeats` times in this process (file already in memory, one
thread) and prints the median and range of the runs, in seconds and frames per second, and
the median CPU time of the process (a figure less sensitive to a loaded machine).
"""

import io
import struct
import sys
import time

import numpy as np
import pillow_jpls  # noqa: F401  (registers the JPEG-LS plugin of Pillow)
from PIL import Image


def frames(data):
    """(index, width, height, JPEG-LS bytes) of every frame of a `.csq` held in `data`."""
    pos, k = 0, 0
    while pos + 64 <= len(data):
        if data[pos : pos + 4] != b"FFF\0":
            raise ValueError(f"frame {k} at byte {pos}: no FFF magic")
        order = "<"
        version, dir_off, n = struct.unpack_from("<III", data, pos + 20)
        if version >= 200:
            order = ">"
            version, dir_off, n = struct.unpack_from(">III", data, pos + 20)
        end = dir_off + 32 * n
        raw = None
        for e in range(n):
            ty, sub, _ver, _idx, off, length = struct.unpack_from(
                order + "HHIIII", data, pos + dir_off + 32 * e
            )
            end = max(end, off + length)
            if ty == 1:
                raw = (sub, data[pos + off : pos + off + length])
        if raw is None:
            raise ValueError(f"frame {k}: no raw thermal record")
        sub, rec = raw
        if sub != 4:
            raise ValueError(f"frame {k}: raw record subtype {sub}, not 4 (JPEG-LS)")
        rorder = "<" if struct.unpack_from("<H", rec, 0)[0] == 2 else ">"
        w, h = struct.unpack_from(rorder + "HH", rec, 2)
        yield k, w, h, bytes(rec[32:])
        pos += end
        k += 1


def charls(stream, w, h):
    im = Image.open(io.BytesIO(stream))
    if im.size != (w, h):
        raise ValueError(f"stream is {im.size}, the raw header says {w}x{h}")
    return np.asarray(im, dtype=np.uint16).reshape(h, w)


def compare(path, counts_path):
    data = open(path, "rb").read()
    ours = np.fromfile(counts_path, dtype="<u2")
    at, n, bad = 0, 0, []
    for k, w, h, s in frames(data):
        ref = charls(s, w, h)
        got = ours[at : at + w * h].reshape(h, w)
        at += w * h
        n += 1
        if got.shape != ref.shape or not np.array_equal(got, ref):
            bad.append(k)
    extra = len(ours) - at
    print(
        f"{path}: {n} frames, {len(bad)} differ from CharLS"
        + (f" (frames {bad[:10]})" if bad else "")
        + (f"; {extra} counts left over in {counts_path}" if extra else "")
    )
    return 0 if not bad and extra == 0 else 1


def timing(path, repeats):
    data = open(path, "rb").read()
    fr = list(frames(data))
    runs, cpu = [], []
    for _ in range(repeats):
        t, c = time.perf_counter(), time.process_time()
        for _k, w, h, s in fr:
            charls(s, w, h)
        runs.append(time.perf_counter() - t)
        cpu.append(time.process_time() - c)
    runs.sort()
    cpu.sort()
    med = runs[len(runs) // 2]
    print(
        f"CharLS (pillow-jpls), {len(fr)} frames: median {med:.3f} s "
        f"(range {runs[0]:.3f}..{runs[-1]:.3f}, {repeats} runs), {len(fr) / med:.1f} frames/s; "
        f"CPU time median {cpu[len(cpu) // 2]:.3f} s"
    )
    print(f"MEDIAN {med} MIN {runs[0]} MAX {runs[-1]} FRAMES {len(fr)}")


if __name__ == "__main__":
    if len(sys.argv) >= 4 and sys.argv[1] == "compare":
        sys.exit(compare(sys.argv[2], sys.argv[3]))
    if len(sys.argv) >= 3 and sys.argv[1] == "time":
        timing(sys.argv[2], int(sys.argv[3]) if len(sys.argv) > 3 else 7)
        sys.exit(0)
    print(__doc__, file=sys.stderr)
    sys.exit(2)
