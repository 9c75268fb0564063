"""How much of the noise-estimate misses is the scenes' own floor.

Two measurements on the clean benchmark crops (the crops of `experiments/src/nuc_bench.rs scenes()`;
grey = Rec. 709 luma of the 8-bit RGB, which may differ from photonlab's grey conversion in the
last grey level):

1. The radially averaged amplitude spectrum (Hann window), per frequency band in cycles per
   pixel: white noise of σ has a flat amplitude σ in these units, so a scene whose finest band
   carries an amplitude far above 1 hides a σ = 1 noise under its own texture.
2. A second estimator family, blind to patch flatness: the kurtosis estimator of Zoran & Weiss
   ("Scale invariance and noise in natural images", ICCV 2009), on the 8x8 DCT filters of
   nonzero vertical and horizontal frequency (stripes projected out, as in photonlab's). It
   assumes the clean image's band kurtosis is the same in every band; the noise σ² is the
   value that makes the noisy bands' excess kurtosis fit (κ − 3)·((v_k − σ²)/v_k)².
   Printed as estimate / true σ for σ = 1, 2, 4, 6, 10 and the clean scene's own reading.

    python3 -m venv /tmp/nf && /tmp/nf/bin/pip install numpy scipy pillow
    /tmp/nf/bin/python bench/noise_floor.py

Not run by CI; the figures are in docs/nuc/noise.md.
"""
from pathlib import Path

import numpy as np
from PIL import Image
from scipy.signal import fftconvolve

ASSETS = Path(__file__).resolve().parent.parent / "assets" / "images"


def crop(name, x, y, size=256):
    rgb = np.asarray(Image.open(ASSETS / f"{name}.png").convert("RGB"), dtype=np.float64)
    grey = rgb @ np.array([0.2126, 0.7152, 0.0722])
    return grey[y : y + size, x : x + size]


SCENES = {
    "sky": ("rocket", 200, 0),
    "moon": ("moon", 128, 128),
    "grass": ("grass", 0, 0),
    "gravel": ("gravel", 0, 0),
    "fabric": ("astronaut", 40, 256),
    "brick": ("brick", 128, 128),
    "towers": ("rocket", 0, 100),
    "text": ("text", 0, 0),
    "camera": ("camera", 128, 128),
}
BANDS = [(0.05, 0.1), (0.1, 0.2), (0.2, 0.3), (0.3, 0.4), (0.4, 0.5), (0.5, 0.71)]
SIGMAS = [1, 2, 4, 6, 10]


def band_amplitudes(img):
    img = img - img.mean()
    h, w = img.shape
    win = np.outer(np.hanning(h), np.hanning(w))
    power = np.abs(np.fft.fft2(img * win)) ** 2 / np.sum(win**2)
    r = np.hypot(*np.meshgrid(np.fft.fftfreq(h), np.fft.fftfreq(w), indexing="ij"))
    return [np.sqrt(power[(r >= a) & (r < b)].mean()) for a, b in BANDS]


def dct_matrix(n):
    k = np.arange(n)[:, None]
    i = np.arange(n)[None, :]
    m = np.sqrt(2.0 / n) * np.cos(np.pi * (2 * i + 1) * k / (2 * n))
    m[0] /= np.sqrt(2.0)
    return m


def zoran_weiss(img, n=8, grid=400):
    d = dct_matrix(n)
    var, kurt = [], []
    for k in range(1, n):
        for l in range(1, n):
            r = fftconvolve(img, np.outer(d[k], d[l]), mode="valid").ravel()
            r = r - r.mean()
            v = np.mean(r**2)
            var.append(v)
            kurt.append(np.mean(r**4) / v**2)
    var, kurt = np.array(var), np.array(kurt)
    y = np.sqrt(np.maximum(kurt - 3.0, 0.0))
    best = (np.inf, 0.0)
    for s2 in np.linspace(0.0, var.min() * 0.999, grid):
        a = (var - s2) / var
        c = max((a @ y) / (a @ a), 0.0)
        err = np.sum(np.abs(y - c * a))
        if err < best[0]:
            best = (err, s2)
    return float(np.sqrt(best[1]))


def main():
    print("amplitude spectrum (grey levels; white noise of σ reads σ in every band)\n")
    print("| scene | " + " | ".join(f"{a}–{b}" for a, b in BANDS) + " |")
    print("|---|" + "---|" * len(BANDS))
    for name, (f, x, y) in SCENES.items():
        amps = band_amplitudes(crop(f, x, y))
        print(f"| {name} | " + " | ".join(f"{v:.2f}" for v in amps) + " |")
    print("\nZoran & Weiss kurtosis estimator: estimate / true σ (✗: more than 20% off)\n")
    print("| scene | " + " | ".join(f"σ = {s}" for s in SIGMAS) + " | σ = 0 |")
    print("|---|" + "---|" * (len(SIGMAS) + 1))
    rng = np.random.default_rng(1)
    ok = 0
    for name, (f, x, y) in SCENES.items():
        img = crop(f, x, y)
        cells = []
        for s in SIGMAS:
            r = zoran_weiss(img + rng.normal(0.0, s, img.shape)) / s
            ok += abs(r - 1.0) <= 0.2
            cells.append(f"{r:.2f}" + ("" if abs(r - 1.0) <= 0.2 else " ✗"))
        cells.append(f"{zoran_weiss(img):.2f}")
        print(f"| {name} | " + " | ".join(cells) + " |")
    print(f"\nwithin 20%: {ok}/{len(SCENES) * len(SIGMAS)}")


if __name__ == "__main__":
    main()
