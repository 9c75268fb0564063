"""Infrared NUC from Python: MIRE on the bundled FLIR frame, its temperatures, a video.

Run from the repository root after `pip install ./crates/photonlab-py`:
    python examples/python/nuc_frame.py
"""
import numpy as np
import photonlab
from photonlab import nuc

frame = photonlab.io.read("assets/infrared/flir_t420.fff")  # uint16 counts + metadata
out, info = nuc.mire(frame)  # thesis Part II §4.3
print(frame.dtype, "->", out.dtype, info)
t, _ = photonlab.ir.temperature(out, frame.metadata["camera"]["calibration"])
print(f"temperatures {np.nanmin(t):.2f} .. {np.nanmax(t):.2f} °C")

# A short flickering sequence, corrected frame by frame as it streams in.
rng = np.random.default_rng(0)
stack = [np.clip(frame * (1 + 0.02 * rng.standard_normal()), 0, 65535).astype(np.uint16)
         for _ in range(20)]
vc = nuc.VideoCorrector(window=4, s="fixed")
done = [f for s in stack for f in vc.push(s)] + vc.finish()
print(len(done), "frames corrected;", "same as correct_video:",
      np.array_equal(np.stack(done), nuc.correct_video(np.stack(stack), window=4)))
