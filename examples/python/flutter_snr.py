"""Flutter shutter from Python: SNR of the built-in codes, a simulated camera, the velocity.

Run from the repository root after `pip install ./crates/photonlab-py`:
    python examples/python/flutter_snr.py
"""
import photonlab

for c in photonlab.codes():
    r = photonlab.snr(c["name"], velocity=1.0)  # Thm III.1.3
    gain = "-" if r.gain_vs_best_snapshot is None else f"{r.gain_vs_best_snapshot:.4f}"
    print(f"{c['name']:>12}  invertible={r.invertible!s:5}  gain={gain}")
print("best snapshot blur:", round(photonlab.best_snapshot().best_blur, 4), "px")  # Thm V.1.2

img = photonlab.io.read("assets/images/camera.png")
sim = photonlab.simulate(img, "agrawal", velocity=1.3, snr=100, seed=0)
print(f"RMSE {sim.rmse:.3f} (theory {sim.predicted_rmse:.3f})")
est = photonlab.estimate_velocity(sim.acquired, "agrawal")
print(f"estimated velocity {est.velocity:.4f} for a true 1.3")
