"""The flutter-shutter half against the CLI and the thesis' closed forms."""

import numpy as np
import pytest

import photonlab


@pytest.fixture(scope="module")
def camera(assets):
    return photonlab.io.read(assets / "images" / "camera.png")


def test_codes_and_code(cli):
    names = [c["name"] for c in photonlab.codes()]
    assert len(names) == 7 and "agrawal" in names and "snapshot" in names
    a = photonlab.Code("agrawal")
    assert len(a) == 52 and a.coeffs.sum() == 26.0  # docs/flutter/theory.md: ‖α‖₁ = 26
    custom = photonlab.Code([1.0, 0.0, 1.0, 1.0], dt=0.5)
    assert custom.coeffs.tolist() == [1.0, 0.0, 1.0, 1.0]
    # |α̂(0)| = Δt |Σ α_k| (III.18 at ξ = 0, sinc(0) = 1).
    sp = custom.spectrum(velocity=1.0, n=1001)
    mid = sp[len(sp) // 2]
    assert mid[0] == pytest.approx(0.0, abs=1e-12)
    assert mid[1] == pytest.approx(0.5 * 3.0, rel=1e-12)
    with pytest.raises(photonlab.Error):
        photonlab.Code("no-such-code")
    with pytest.raises(photonlab.Error):
        photonlab.Code([1.0, 1.0], dt=-1.0)


def test_snr_and_best_snapshot_equal_cli(cli):
    r = photonlab.snr("agrawal", velocity=1.0)
    c = cli("snr", "--code", "agrawal", "--velocity", "1", "--json")
    for k in ("invertible", "min_abs_ft", "l1_norm", "l2_norm_sq", "noise_integral",
              "gain_vs_best_snapshot"):
        assert r[k] == c[k], k
    assert round(r.gain_vs_best_snapshot, 4) == 0.5638  # docs/flutter/theory.md table
    # Agrawal is binary (‖α‖₁ = ‖α‖₂²): both shutters agree; a non-binary code differs.
    a = photonlab.snr("agrawal", velocity=1.0, analog=True)
    assert a.kind == "analog" and a.noise_integral == pytest.approx(r.noise_integral, rel=1e-12)
    gains = [1.0, 0.5, 0.25, 1.0, 0.75]
    rn, ra = photonlab.snr(gains, dt=0.25), photonlab.snr(gains, dt=0.25, analog=True)
    ca = cli("snr", "--code", "1,0.5,0.25,1,0.75", "--dt", "0.25", "--analog", "--json")
    assert ra.noise_integral == ca["noise_integral"] != rn.noise_integral
    b = photonlab.best_snapshot()
    cb = cli("snapshot", "--json")
    assert b.best_blur == cb["best_blur"] and round(b.best_blur, 4) == 1.0903  # Thm V.1.2
    assert round(b.ideal_flutter_gain, 4) == 1.1715


def test_simulate_equals_cli(cli, camera, tmp_path):
    sim = photonlab.simulate(camera, "agrawal", velocity=1.0, snr=100, seed=0)
    rep = cli("simulate", "--code", "agrawal", "--out", tmp_path / "sim", "--json")
    assert round(sim.rmse, 3) == 2.357  # docs/flutter/simulator.md (the lsq boundary, the default)
    mirror = photonlab.simulate(camera, "agrawal", velocity=1.0, snr=100, seed=0, boundary="mirror")
    assert round(mirror.rmse, 3) == 3.219  # docs/flutter/simulator.md, the thesis' mirror boundary
    for k in ("rmse", "psnr", "rmse_ci", "psnr_ci", "predicted_rmse", "noise_rmse", "bias_rmse"):
        got = rep[k] if k in rep else rep["metrics"][k]
        assert sim[k] == got, k
    acq = np.asarray(photonlab.io.read(tmp_path / "sim" / "acquired.tiff"))
    res = np.asarray(photonlab.io.read(tmp_path / "sim" / "restored.tiff"))
    assert sim.acquired.dtype == np.float32
    assert sim.acquired.tobytes() == acq.tobytes()
    assert sim.restored.tobytes() == res.tobytes()
    np.testing.assert_array_equal(sim.residual, sim.restored - sim.truth)
    np.testing.assert_array_equal(sim.acquired,
                                  sim.acquired_counts * np.float32(1 / (sim_code_integral())))
    assert "rmse=" in repr(sim)


def sim_code_integral():
    return float(photonlab.Code("agrawal").coeffs.sum()) * 1.0


def test_simulate_is_thread_independent_and_seeded(camera):
    crop = np.asarray(camera)[:96, :320]
    a = photonlab.simulate(crop, "agrawal", seed=3, threads=1)
    b = photonlab.simulate(crop, "agrawal", seed=3, threads=2)
    c = photonlab.simulate(crop, "agrawal", seed=4, threads=2)
    assert a.acquired.tobytes() == b.acquired.tobytes() and a.rmse == b.rmse
    assert a.acquired.tobytes() != c.acquired.tobytes()


def test_estimate_deblur_metrics_equal_cli(cli, camera, tmp_path):
    rep = cli("simulate", "--code", "agrawal", "--velocity", "1.3", "--out", tmp_path / "s",
              "--json")
    acq_path = tmp_path / "s" / "acquired.tiff"
    acq = photonlab.io.read(acq_path)
    e = photonlab.estimate_velocity(acq, "agrawal")
    ce = cli("estimate-velocity", "--input", acq_path, "--code", "agrawal", "--json")
    assert e.velocity == ce["velocity"] and abs(e.velocity - 1.3) < 0.05
    out, info = photonlab.deblur(acq, "agrawal")
    cd = cli("deblur", "--input", acq_path, "--code", "agrawal", "--out", tmp_path / "d.tiff",
             "--json")
    assert info.velocity == cd["velocity"] and info.estimated and info.margin == cd["margin"]
    assert out.tobytes() == np.asarray(photonlab.io.read(tmp_path / "d.tiff")).tobytes()
    ref = tmp_path / "s" / "restored.tiff"
    m = photonlab.metrics(photonlab.io.read(ref), photonlab.io.read(tmp_path / "s" / "restored.png"),
                          border=8)
    cm = cli("metrics", "--reference", ref, "--estimate", tmp_path / "s" / "restored.png",
             "--border", "8", "--json")
    assert dict(m) == {k: cm[k] for k in ("rmse", "psnr", "rmse_ci", "psnr_ci")}
    with pytest.raises(photonlab.Error, match="estimate"):
        photonlab.metrics(np.zeros((8, 8), np.float32), np.zeros((8, 9), np.float32))


def test_a_tiny_slot_is_refused_naming_dt(camera):
    # dt = 1e-300: deblur on the mirror boundary once returned an all-NaN image.
    for boundary in ("lsq", "mirror"):
        with pytest.raises(ValueError, match="invalid dt.*longer `dt`"):
            photonlab.deblur(camera, "agrawal", velocity=1.0, dt=1e-300, boundary=boundary)
        with pytest.raises(ValueError, match="invalid dt.*longer `dt`"):
            photonlab.simulate(camera, "agrawal", dt=1e-300, boundary=boundary)
    # The SNR theory holds for any slot length: it depends on v·dt only.
    tiny = photonlab.snr("agrawal", velocity=1e300, dt=1e-300)
    one = photonlab.snr("agrawal", velocity=1.0, dt=1.0)
    assert tiny.invertible and tiny.gain_vs_best_snapshot == pytest.approx(
        one.gain_vs_best_snapshot, rel=1e-9)


def test_design_and_reverse_equal_cli(cli, tmp_path):
    d = photonlab.design("gaussian", sigma=0.25, length=52, exposure_factor=5)
    cd = cli("design", "--density", "gaussian", "--sigma", "0.25", "--length", "52",
             "--exposure-factor", "5", "--json")
    assert d.code == cd["code"] and d.dt == cd["dt"] and d.average_gain == cd["average_gain"]
    r = photonlab.reverse("agrawal")
    cr = cli("reverse", "--code", "agrawal", "--json")
    assert [round(x, 4) for x in r.support] == [-1.1164, 1.1164]  # docs/flutter/design.md
    assert r.support == cr["support"] and r.mass_near_zero == cr["mass_near_zero"]
    with pytest.raises(photonlab.Error, match="sigma"):
        photonlab.design("gaussian")


def test_burst_still_scene_and_mip_table_equal_cli(cli):
    """The thesis' comparisons (burst, still scene, snapshot sweep) from Python: the numbers of the CLI, and the theory."""
    b = photonlab.burst(16, velocity=1.0)
    rep = cli("snr", "--burst", "16", "--velocity", "1", "--json")
    assert b.gain_vs_best_snapshot == rep["gain_vs_best_snapshot"]
    assert abs(b.gain_vs_best_snapshot - 4.0) < 1e-9  # Thm II.7.1: sqrt(L)
    s = photonlab.still_scene("agrawal")
    rep = cli("snr", "--code", "agrawal", "--velocity", "0", "--json")
    assert s.gain_vs_best_snapshot is None  # undefined at v = 0 (Thm II.5.1)
    assert s.gain_vs_accumulation == pytest.approx(2 ** -0.5, abs=1e-9)  # 26 of 52 slots open
    assert s.gain_vs_accumulation == rep["gain_vs_accumulation"]
    grid = photonlab.mip_camera_table([1.0, 10.0], [1.0, 0.1])
    assert len(grid) == 2 and len(grid[0]) == 2
    assert grid[0][0]["report"]["gain_vs_best_snapshot"] == pytest.approx(0.99296, abs=1e-5)
    with pytest.raises(photonlab.Error, match="fixed"):
        photonlab.mip_camera_table(fixed="time")
    with pytest.raises(photonlab.Error, match="frames"):
        photonlab.burst(0)


def test_evaluate_and_still_mixture_equal_cli(cli):
    """``design --evaluate`` and ``--density still-mixture`` from Python (ch. VII-VIII)."""
    e = photonlab.evaluate("agrawal", "gaussian", sigma=0.25, exposure_factor=5)
    ce = cli("design", "--density", "gaussian", "--sigma", "0.25", "--evaluate", "agrawal",
             "--exposure-factor", "5", "--json")
    for k in ("code", "kind", "length", "dt", "exposure_factor", "best_snapshot_dt",
              "average_gain", "risk", "variance", "expected_noise", "expected_noise_gain",
              "curve"):
        assert e[k] == ce[k], k
    assert e.exposure_factor == pytest.approx(5.0, rel=1e-12)  # L dt = c dt* (VIII §3)
    assert len(e.curve) >= 201
    g = photonlab.evaluate("agrawal", "uniform", vmax=1.0, dt=0.05, analog=True, points=50)
    cg = cli("design", "--density", "uniform", "--vmax", "1", "--evaluate", "agrawal", "--dt",
             "0.05", "--constraint", "analog", "--points", "50", "--json")
    assert g.dt == 0.05 and g.kind == cg["kind"] == "analog"
    assert g.average_gain == cg["average_gain"] and g.curve == cg["curve"]
    m = photonlab.still_mixture(0.01, 15.0, exposure_factor=9)
    cm = cli("design", "--density", "still-mixture", "--epsilon", "0.01", "--speed", "15",
             "--exposure-factor", "9", "--json")
    assert {k: m[k] for k in cm} == cm
    # The registered burst's still part is sqrt(L dt / dt*) = sqrt(c) (Thm II.7.1).
    assert m.burst_still == pytest.approx(3.0, rel=1e-9)
    d = photonlab.design("still-mixture", epsilon=0.01, speed=15.0, exposure_factor=9)
    assert d.code == m.code
    with pytest.raises(photonlab.Error, match="epsilon"):
        photonlab.evaluate("agrawal", "still-mixture", speed=15.0)


def test_snapshot_sweep_mip_camera_and_motion_equal_cli(cli, camera, tmp_path, assets):
    s = photonlab.snapshot_sweep(camera, (0.5, 1.5), points=3, snr=50.0, seed=4)
    cs = cli("snapshot", "--sweep", "0.5:1.5", "--points", "3", "--snr", "50", "--seed", "4",
             "--input", assets / "images" / "camera.png", "--json")
    assert s.points == cs["points"] and s.best == cs["best"]
    assert [p["blur"] for p in s.points] == [0.5, 1.0, 1.5]
    with pytest.raises(photonlab.Error, match="sweep"):
        photonlab.snapshot_sweep(camera, (1.5, 0.5))
    m = photonlab.mip_camera(1.0, 1.0, velocity=1.0)
    cm = cli("mip-camera", "--accel", "1", "--exposure", "1", "--velocity", "1", "--json")
    assert dict(m) == cm
    with pytest.raises(photonlab.Error, match="exposure"):
        photonlab.mip_camera(1.0, -1.0)
    cli("simulate", "--code", "agrawal", "--velocity", "-1.3", "--direction", "columns",
        "--out", tmp_path / "s", "--json")
    acq_path = tmp_path / "s" / "acquired.tiff"
    acq = photonlab.io.read(acq_path)
    mo = photonlab.estimate_motion(acq, "agrawal")
    cmo = cli("estimate-velocity", "--input", acq_path, "--code", "agrawal", "--json")
    assert dict(mo) == cmo
    assert mo.direction == "columns" and mo.direction_estimated and abs(mo.speed - 1.3) < 0.05
    pl = photonlab.estimate_velocity_per_line(acq, "agrawal", direction="columns",
                                              lines_per_region=64, bin_width=0.1)
    cpl = cli("estimate-velocity", "--input", acq_path, "--code", "agrawal", "--direction",
              "columns", "--per-line", tmp_path / "h.txt", "--lines-per-region", "64",
              "--bin-width", "0.1", "--json")
    assert pl.bands == cpl["bands"] and pl.histogram == cpl["histogram"]
    assert len(pl.bands) == 8  # 512 columns in bands of 64
    # Each kept band weighs its lines (the histogram counts lines, not bands).
    kept = [b for b in pl.bands if b["contrast"] >= pl.min_contrast]
    assert sum(w for _, w in pl.histogram) == sum(b["lines"] for b in kept)
    assert all(abs(b["velocity"] - 1.3) < 0.2 for b in kept)
