#!/usr/bin/env python3
"""`photonlab denoise dct` against OpenCV's `cv2.xphoto.dctDenoising` (psize 8, grey 512x512).

Not run by CI. Needs OpenCV 4.10 (the 5.x releases are 1.2-1.7x slower):

    python3 -m venv /tmp/cvenv
    /tmp/cvenv/bin/pip install opencv-contrib-python-headless==4.10.0.84 numpy
    cargo build --release -p photonlab-cli
    /tmp/cvenv/bin/python bench/dct_vs_opencv.py [--sigma 20] [--runs 15] [--bin target/release/photonlab]

Both denoisers get the same float32 noisy input (camera.png + Gaussian noise of standard
deviation sigma, seed 0). PSNR is measured against the clean image on the region OpenCV
covers (it never places a patch at the last row and column, which come out NaN); photonlab
covers every pixel and its full-image PSNR is printed too. Times are medians: OpenCV's is
the in-process function call; photonlab's is the whole command (process start, TIFF read,
denoising, TIFF write), so it overstates our cost.
"""

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

import cv2
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def psnr(ref, est):
    mse = float(np.mean((ref.astype(np.float64) - est.astype(np.float64)) ** 2))
    return 10.0 * np.log10(255.0**2 / mse)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sigma", type=float, default=20.0)
    ap.add_argument("--runs", type=int, default=15)
    ap.add_argument("--image", default=os.path.join(ROOT, "assets/images/camera.png"))
    ap.add_argument("--bin", default=os.path.join(ROOT, "target/release/photonlab"))
    a = ap.parse_args()

    clean = cv2.imread(a.image, cv2.IMREAD_GRAYSCALE).astype(np.float32)
    rng = np.random.default_rng(0)
    noisy = (clean + rng.normal(0.0, a.sigma, clean.shape)).astype(np.float32)

    # OpenCV 4.10: dctDenoising(src, dst, sigma, psize) fills a preallocated dst.
    def opencv():
        dst = np.zeros_like(noisy)
        cv2.xphoto.dctDenoising(noisy, dst, a.sigma, 8)
        return dst

    opencv()  # warm-up
    t_cv = []
    for _ in range(a.runs):
        t0 = time.perf_counter()
        out_cv = opencv()
        t_cv.append(time.perf_counter() - t0)

    with tempfile.TemporaryDirectory() as d:
        src, dst = os.path.join(d, "noisy.tiff"), os.path.join(d, "ours.tiff")
        if not cv2.imwrite(src, noisy):
            sys.exit("cannot write the float TIFF input")
        cmd = [a.bin, "denoise", "dct", "--sigma", str(a.sigma), "--patch", "8", "--input", src, "--out", dst, "--float"]
        subprocess.run(cmd, check=True, capture_output=True)  # warm-up (page cache)
        t_ours = []
        for _ in range(a.runs):
            t0 = time.perf_counter()
            subprocess.run(cmd, check=True, capture_output=True)
            t_ours.append(time.perf_counter() - t0)
        out_ours = cv2.imread(dst, cv2.IMREAD_UNCHANGED)

    h, w = clean.shape
    nan_cv = int(np.isnan(out_cv).sum())
    region = (slice(0, h - 1), slice(0, w - 1))
    p_cv = psnr(clean[region], out_cv[region])
    p_ours = psnr(clean[region], out_ours[region])
    print(f"OpenCV {cv2.__version__} xphoto.dctDenoising, psize 8, sigma {a.sigma}, {w}x{h} grey, {a.runs} runs")
    print(f"  input PSNR                 {psnr(clean[region], noisy[region]):.3f} dB")
    print(f"  OpenCV   median {statistics.median(t_cv) * 1e3:8.1f} ms   PSNR {p_cv:.3f} dB   ({nan_cv} NaN pixels)")
    print(f"  photonlab median {statistics.median(t_ours) * 1e3:7.1f} ms   PSNR {p_ours:.3f} dB   "
          f"(full image {psnr(clean, out_ours):.3f} dB, {int(np.isnan(out_ours).sum())} NaN)")
    print(f"  speed-up {statistics.median(t_cv) / statistics.median(t_ours):.2f}x (whole photonlab command vs OpenCV call), "
          f"PSNR difference {p_ours - p_cv:+.3f} dB")
    # Away from the last 8 rows and columns both average exactly the same patches.
    same = (slice(0, h - 8), slice(0, w - 8))
    print(f"  max |photonlab - OpenCV| where both use the same patches: "
          f"{float(np.max(np.abs(out_ours[same] - out_cv[same]))):.5f}")


if __name__ == "__main__":
    main()
