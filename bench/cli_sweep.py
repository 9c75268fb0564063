#!/usr/bin/env python3
"""Bad-input sweep of the `photonlab` CLI (not CI: about 2,000 runs, several minutes).

Every value-taking flag of every command, read from the command's own `--help` (so new flags
are swept without editing this file), is given each hostile value below on top of a valid
base invocation. A run is a problem when it breaks a rule of docs/cli.md's "Errors, inputs
and outputs":

- PANIC: a Rust panic, or an exit status other than 0, 1 or 2;
- IO: exit 1 (real I/O failures only) for a flag value;
- LINES: an error that is not exactly one stderr line;
- NONAME: an exit-2 error that does not name the flag;
- LEFTOVER: a failed run that left an output behind;
- NONFINITE: a successful run whose float TIFF output holds NaN or infinity (read with the
  `photonlab` Python package when it is importable, skipped otherwise);
- SLOW: more than `--slow` seconds (default 10); TIMEOUT: more than 60.

The same sweep runs in folder mode (a directory `--input`) and on a radiometric correction's
FLIR overrides; then every command that writes is given hostile output paths (a link to a
device, a named pipe, a hard link to an input, a folder of the user's files), each of which
must be refused with exit 2 naming the flag and left intact (OUTPUT lines).

    python3 bench/cli_sweep.py [--bin target/release/photonlab] [--only simulate,deblur]

Prints one line per problem and a summary; exits 1 when there is any problem.
"""

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
ASSETS = ROOT / "assets"
CAMERA = str(ASSETS / "images" / "camera.png")
FFF = str(ASSETS / "infrared" / "flir_t420.fff")

# A valid invocation of each command; OUT, OUT_DIR and BLUR are replaced per run.
BASE = {
    "snr": ["--code", "agrawal"],
    "snapshot": ["--velocity", "1"],
    "mip-camera": ["--accel", "1", "--exposure", "1"],
    "code show": ["agrawal"],
    "nuc mire": ["--input", CAMERA, "--out", "OUT.png"],
    "nuc admire": ["--input", CAMERA, "--out", "OUT.png"],
    "nuc tvline": ["--input", CAMERA, "--out", "OUT.png"],
    "nuc colstats": ["--input", CAMERA, "--out", "OUT.png"],
    "nuc simulate": ["--input", CAMERA, "--out", "OUT.png"],
    "nuc sigma": ["--input", CAMERA],
    "nuc stripes": ["--input", CAMERA],
    "ir info": ["--input", FFF],
    "ir temperature": ["--input", FFF, "--out", "OUT.tiff"],
    "denoise dct": ["--input", CAMERA, "--out", "OUT.png", "--sigma", "5"],
    "simulate": ["--input", CAMERA, "--code", "agrawal", "--out", "OUT_DIR"],
    "metrics": ["--reference", CAMERA, "--estimate", CAMERA],
    "estimate-velocity": ["--input", "BLUR", "--code", "agrawal"],
    "deblur": ["--input", "BLUR", "--code", "agrawal", "--velocity", "1", "--out", "OUT.tiff"],
    "design": ["--density", "gaussian", "--sigma", "0.25"],
    "reverse": ["--code", "agrawal"],
    "nuc video": ["--input", "SEQ", "--out", "OUT.tiff", "--window", "1"],
}

# Folder mode (a directory `--input`, `--out` a folder) and the FLIR overrides of a
# radiometric correction: swept like BASE, under their own labels.
FOLDER_BASE = {
    "nuc mire (folder)": ("nuc mire", ["--input", "FRAMES", "--out", "OUT_DIR"]),
    "nuc admire (folder)": ("nuc admire", ["--input", "FRAMES", "--out", "OUT_DIR"]),
    "nuc tvline (folder)": ("nuc tvline", ["--input", "FRAMES", "--out", "OUT_DIR"]),
    "denoise dct (folder)": ("denoise dct", ["--input", "FRAMES", "--out", "OUT_DIR",
                                              "--sigma", "5"]),
    "ir temperature (folder)": ("ir temperature", ["--input", "FLIR", "--out", "OUT_DIR"]),
    "nuc mire --temperature": ("nuc mire", ["--input", FFF, "--out", "OUT.tiff",
                                            "--temperature"]),
}

# Where each command writes, for the output-path kinds: (command, base with OUT, extension).
WRITERS = [
    ("nuc mire", ["--input", "IMAGE", "--out", "OUT"], ".png"),
    ("nuc mire", ["--input", "FRAMES", "--out", "OUT"], ""),
    ("ir temperature", ["--input", "FLIR_FRAME", "--out", "OUT"], ".tiff"),
    ("ir temperature", ["--input", "FLIR", "--out", "OUT"], ""),
    ("denoise dct", ["--input", "IMAGE", "--out", "OUT", "--sigma", "5"], ".png"),
    ("simulate", ["--input", "IMAGE", "--code", "agrawal", "--out", "OUT"], ""),
    ("deblur", ["--input", "BLUR", "--code", "agrawal", "--velocity", "1", "--out", "OUT"],
     ".tiff"),
    ("nuc video", ["--input", "SEQ", "--out", "OUT", "--window", "1"], ".tiff"),
    ("design", ["--density", "gaussian", "--sigma", "0.25", "--plot", "OUT"], ".svg"),
    ("snr", ["--code", "agrawal", "--spectrum", "OUT"], ".csv"),
]

# Output paths a hostile user gives: a link to a device, a named pipe, a hard link to an
# input, and a folder of the user's files.
KINDS = ["device", "fifo", "hardlink", "folder"]

# Flags that name files or choose among words: swept by their own tests, not by numbers.
SKIP = {"--input", "--out", "--reference", "--estimate", "--code", "--spectrum", "--per-line",
        "--calibration", "--frames-out", "--density", "--family", "--rule", "--anchor",
        "--axis", "--direction", "--boundary", "--unit", "--format", "--raw", "--s",
        "--constraint", "--fixed", "--frame-ext", "--parametrisation", "--save-code"}

VALUES = ["-1", "0", "1e-300", "1e308", "-1e308", "nan", "inf", "-inf", "0.5", "3",
          "99999999999999999999", "18446744073709551615", "x", "", "1,2"]

OUTPUTS = ["OUT.png", "OUT.tiff", "OUT_DIR"]


def flags_of(binary, command):
    """The value-taking long flags of a command, from its --help."""
    out = subprocess.run([binary, *command.split(), "--help"], capture_output=True, text=True)
    flags = re.findall(r"^\s+(?:-\w, )?(--[a-z0-9-]+) <", out.stdout, re.M)
    return [f for f in dict.fromkeys(flags) if f not in SKIP]


def nonfinite_tiffs(paths):
    """The float TIFFs among `paths` holding NaN or infinity (None: cannot read them)."""
    try:
        import numpy as np
        import photonlab.io as pio
    except ImportError:
        return None
    bad = []
    for p in paths:
        if p.suffix != ".tiff":
            continue
        try:
            # Every page (a `nuc video` output is a multi-page TIFF).
            pages = [np.asarray(f) for f in pio.frames(str(p))]
        except Exception:  # noqa: BLE001 - an unreadable output is reported as such
            bad.append(f"{p.name} (unreadable)")
            continue
        if any(a.dtype.kind == "f" and not np.isfinite(a).all() for a in pages):
            bad.append(p.name)
    return bad


def outputs_in(work):
    found = []
    for name in OUTPUTS:
        p = work / name
        if p.is_dir():
            found += sorted(p.iterdir())
        elif p.exists():
            found.append(p)
    return found


def make_kind(work, kind, ext, input_file):
    """Creates an output path of `kind` in `work` (a hard link links to `input_file`); returns
    its name and a check that the thing it names is still intact."""
    name = f"{kind}{ext}"
    p = work / name
    if kind == "device":
        p.symlink_to("/dev/null")
        return name, lambda: p.is_symlink() and Path("/dev/null").is_char_device()
    if kind == "fifo":
        os.mkfifo(p)
        return name, lambda: p.is_fifo()
    if kind == "hardlink":
        os.link(input_file, p)
        before = p.read_bytes()
        return name, lambda: Path(input_file).read_bytes() == before
    p.mkdir()
    (p / "mine.txt").write_text("keep")
    return name, lambda: (p / "mine.txt").read_text() == "keep"


def sweep_output_kinds(binary, work, named):
    """Every writer on every hostile output-path kind: exit 2, one line naming the flag, the
    path's target intact, nothing written."""
    problems = []
    for command, base, ext in WRITERS:
        flag = base[base.index("OUT") - 1]
        given = named.get(base[base.index("--input") + 1]) if "--input" in base else None
        input_file = given if given and Path(given).is_file() else None
        for kind in KINDS:
            if kind == "hardlink" and not input_file:
                continue
            name, intact = make_kind(work, kind, ext, input_file)
            argv = [binary, *command.split(),
                    *[name if a == "OUT" else named.get(a, a) for a in base]]
            try:
                r = subprocess.run(argv, capture_output=True, text=True, timeout=60,
                                   cwd=work, stdin=subprocess.DEVNULL)
            except subprocess.TimeoutExpired:
                problems.append(("TIMEOUT", command, flag, kind, ""))
                continue
            lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
            bad = None
            if r.returncode != 2:
                bad = f"exit {r.returncode}"
            elif len(lines) != 1 or flag not in r.stderr:
                bad = "message"
            elif not intact():
                bad = "DESTROYED"
            if bad:
                problems.append((bad, command, flag, kind, r.stderr.strip()[:240]))
                print("OUTPUT", bad, command, flag, kind, r.stderr.strip()[:240], flush=True)
            p = work / name
            if p.is_dir() and not p.is_symlink():
                shutil.rmtree(p)
            else:
                p.unlink()
    return problems


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", default=str(ROOT / "target" / "release" / "photonlab"))
    ap.add_argument("--only", default="", help="comma-separated commands (default: all)")
    ap.add_argument("--slow", type=float, default=10.0)
    args = ap.parse_args()
    binary = os.path.abspath(args.bin)
    commands = [c for c in BASE if not args.only or c in args.only.split(",")]
    work = Path(tempfile.mkdtemp(prefix="photonlab-sweep-"))
    try:
        blur = work / "blur"
        subprocess.run([binary, "simulate", "--input", CAMERA, "--code", "agrawal",
                        "--acquire-only", "--out", str(blur)], check=True, capture_output=True)
        shutil.copy(blur / "acquired.tiff", work / "BLUR.tiff")
        # A three-frame 16-bit sequence for `nuc video`: the camera through simulated NU.
        seq = work / "seq"
        seq.mkdir()
        for k in range(3):
            subprocess.run([binary, "nuc", "simulate", "--input", CAMERA, "--seed", str(k + 1),
                            "--out", str(seq / f"f{k}.png")], check=True, capture_output=True)
        # Folders for folder mode: two images, and two FLIR frames.
        (work / "FRAMES").mkdir()
        for n in ("a", "b"):
            shutil.copy(CAMERA, work / "FRAMES" / f"{n}.png")
        (work / "FLIR").mkdir()
        for n in ("a", "b"):
            shutil.copy(FFF, work / "FLIR" / f"{n}.fff")
        named = {"BLUR": str(work / "BLUR.tiff"), "SEQ": str(work / "seq"),
                 "FRAMES": str(work / "FRAMES"), "FLIR": str(work / "FLIR"),
                 "IMAGE": str(work / "FRAMES" / "a.png"),
                 "FLIR_FRAME": str(work / "FLIR" / "a.fff")}
        problems, runs, skipped = [], 0, 0
        cases = [(c, c, BASE[c]) for c in commands]
        cases += [(label, c, b) for label, (c, b) in FOLDER_BASE.items()
                  if not args.only or c in args.only.split(",")]
        for label, command, base in cases:
            base = [named.get(a, a) for a in base]
            for flag in flags_of(binary, command):
                for value in VALUES:
                    for p in OUTPUTS:
                        shutil.rmtree(work / p, ignore_errors=True)
                        (work / p).unlink(missing_ok=True)
                    # `--flag=value`: clap takes a separate "-inf" for a flag of its own.
                    argv = [binary, *command.split(), *base, f"{flag}={value}"]
                    runs += 1
                    t0 = time.monotonic()
                    try:
                        r = subprocess.run(argv, capture_output=True, text=True, timeout=60,
                                           cwd=work)
                    except subprocess.TimeoutExpired:
                        problems.append(("TIMEOUT", label, flag, value, ""))
                        continue
                    dt = time.monotonic() - t0
                    err = r.stderr.strip()
                    lines = [ln for ln in err.splitlines() if ln.strip()]
                    left = outputs_in(work)
                    kind = None
                    if "required arguments were not provided" in err:
                        # The flag needs another one (snapshot --points needs --sweep): the
                        # base invocation does not exercise it, which is not the CLI's fault.
                        skipped += 1
                        continue
                    if "panicked" in err or r.returncode not in (0, 1, 2):
                        kind = "PANIC"
                    elif r.returncode == 1:
                        kind = "IO"
                    elif r.returncode == 2 and len(lines) != 1:
                        kind = "LINES"
                    elif r.returncode == 2 and flag not in err:
                        kind = "NONAME"
                    elif r.returncode != 0 and left:
                        kind = "LEFTOVER"
                    elif r.returncode == 0 and (nonfinite_tiffs(left) or []):
                        kind = "NONFINITE"
                        err = ", ".join(nonfinite_tiffs(left))
                    elif dt > args.slow:
                        kind = "SLOW"
                        err = f"{dt:.1f} s"
                    if kind:
                        problems.append((kind, label, flag, value, err[:240]))
                        print(kind, label, flag, repr(value), r.returncode, err[:240],
                              flush=True)
        problems += sweep_output_kinds(binary, work, named)
        print(f"{runs} runs over {len(cases)} cases, {len(problems)} problems "
              f"({skipped} runs skipped: the flag needs one the base invocation lacks)")
        return 1 if problems else 0
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
