"""egoradar.estimate: the CLI's `estimate` on frames held in NumPy."""

from __future__ import annotations

import csv
import io
import math

import numpy as np
import pytest

import egoradar
from conftest import SCENES, run_cli


def fixed6(v: float) -> str:
    s = f"{v:.6f}"
    return s[1:] if s.startswith("-") and set(s[1:]) <= set("0.") else s


def opt(v):
    return "" if v is None or not np.isfinite(v) else fixed6(v)


@pytest.mark.parametrize("scene,frames,seed", [("speed_ugv_0p015", 3, 7), ("refl_1static_1dynamic", 2, 3)])
def test_equals_the_cli_estimate(scene, frames, seed, cli, cli_capture):
    cap = cli_capture(scene, frames, seed)
    c = egoradar.read_capture(cap)
    ours = egoradar.estimate(c["adc"], c["cfg"], methods="all", imu=c["imu"])
    theirs = list(csv.DictReader(io.StringIO(run_cli(cli, "estimate", str(cap)).stdout)))
    assert len(ours) == len(theirs) == frames * len(egoradar.METHOD_NAMES)
    for o, t in zip(ours, theirs):
        assert (str(o["frame"]), o["method"]) == (t["frame"], t["method"])
        if o["status"] != "ok":
            assert t["status"] == o["status"].replace('"', ";").replace(",", ";")
            continue
        v = o["velocity_m_s"] or (None, None, None)
        got = [fixed6(o["speed_m_s"]), f"{o['sigma_speed_m_s']:.3e}".replace("e-0", "e-").replace("e+0", "e"),
               opt(v[0]), opt(v[1]), opt(v[2]), opt(o["heading_rad"]), str(o["n_static"]), "ok"]
        want = [t[k] for k in ("speed_m_s", "sigma_speed_m_s", "vx_m_s", "vy_m_s", "vz_m_s",
                               "heading_rad", "n_static", "status")]
        assert got[0] == want[0] and got[2:] == want[2:], (o, t)
        assert float(want[1]) == pytest.approx(o["sigma_speed_m_s"], rel=1e-3)
        cov = np.array(o["covariance_m2_s2"])
        assert cov.shape == (3, 3) and np.allclose(cov, cov.T)
        # A least-squares fit without v_z says how much of the true v_z it takes in.
        if o["method"] == "doppler-lsq":
            assert (o["vz_gradient"] is None) == (v[2] is not None), o
            if v[2] is None:
                assert len(o["vz_gradient"]) == 3 and o["vz_gradient"][2] == 0.0, o
        # The CLI's dspeed_dvz is the speed's share of that gradient, (v·g)/|v|.
        g = o.get("vz_gradient")
        if g is not None and o["speed_m_s"] > 0:
            vv = [x or 0.0 for x in v]
            share = sum(a * b for a, b in zip(vv, g)) / math.sqrt(sum(a * a for a in vv))
            assert float(t["dspeed_dvz"]) == pytest.approx(share, abs=1.5e-6), (o, t)
        else:
            assert t["dspeed_dvz"] == "", (o, t)


def test_closed_loop_sub_doppler_within_1mm_s():
    # 15 mm/s, a third of a Doppler bin, noiseless: the phase recovers the frame-mean truth.
    sim = egoradar.Scene.from_file(SCENES / "speed_ugv_0p015.toml").simulate(frames=4, seed=5, realism="noiseless")
    truth = sim.truth["frame"]["speed_m_s"]
    est = egoradar.estimate(sim.adc, sim.cfg, methods=["radartrack"])
    assert [e["status"] for e in est] == ["ok"] * 4
    err = np.abs(np.array([e["speed_m_s"] for e in est]) - truth)
    # The closed-loop precision the estimator's own tests state (1 mm/s, there on point
    # targets; here with the floor's multipath and the UGV's suspension), on the mean; no frame
    # off by a tenth of the Doppler bin.
    assert err.mean() < 1e-3, err
    assert err.max() < 0.1 * sim.cfg["velocity_resolution_mps"], err


def test_single_frame_and_first_frame():
    sim = egoradar.Scene.from_file(SCENES / "speed_ugv_0p015.toml").simulate(frames=2, seed=5)
    both = egoradar.estimate(sim.adc, sim.cfg, methods="doppler-interp")
    one = egoradar.estimate(sim.adc[1], sim.cfg, methods="doppler-interp", first_frame=1)
    assert one[0]["frame"] == 1 and one[0]["speed_m_s"] == both[1]["speed_m_s"]
    # Any complex dtype is accepted (converted to complex64).
    wide = egoradar.estimate(sim.adc.astype(np.complex128), sim.cfg, methods="doppler-interp")
    assert [w["speed_m_s"] for w in wide] == [b["speed_m_s"] for b in both]


def test_bad_arguments():
    sim = egoradar.Scene.from_file(SCENES / "speed_ugv_0p015.toml").simulate(frames=1, seed=5)
    with pytest.raises(egoradar.InputError, match="unknown method 'nope'"):
        egoradar.estimate(sim.adc, sim.cfg, methods=["nope"])
    with pytest.raises(egoradar.InputError, match=r"adc: shape \[1, 182, 3, 4, 255\]"):
        egoradar.estimate(sim.adc[..., :255], sim.cfg)
    with pytest.raises(egoradar.InputError, match="cfar: unknown 'xx' \\(known: ca, os, caso, doppler\\)"):
        egoradar.estimate(sim.adc, sim.cfg, cfar="xx")
    with pytest.raises(egoradar.InputError, match="heading_prior_deg: NaN is not finite"):
        egoradar.estimate(sim.adc, sim.cfg, heading_prior_deg=float("nan"))
    with pytest.raises(egoradar.InputError, match="axis_prior_deg: inf is not finite"):
        egoradar.estimate(sim.adc, sim.cfg, axis_prior_deg=float("inf"))
    with pytest.raises(egoradar.InputError, match="give one of them"):
        egoradar.estimate(sim.adc, sim.cfg, heading_prior_deg=0.0, axis_prior_deg=0.0)
    # The axis prior is accepted and used: the scene's UGV drives forward along boresight, so
    # it gives what the heading prior gives, and not the unconstrained planar fit.
    one = dict(methods=["doppler-interp"])
    (a,) = egoradar.estimate(sim.adc, sim.cfg, axis_prior_deg=0.0, **one)
    (h,) = egoradar.estimate(sim.adc, sim.cfg, heading_prior_deg=0.0, **one)
    (f,) = egoradar.estimate(sim.adc, sim.cfg, **one)
    assert a["status"] == "ok" and a["speed_m_s"] == h["speed_m_s"] != f["speed_m_s"], (a, h, f)
    # The paper's segmentation is a setting of radartrack only: the other methods answer the
    # same with it.
    for m in ["doppler-interp", "radartrack"]:
        (p,) = egoradar.estimate(sim.adc, sim.cfg, methods=[m], paper_segmentation=True)
        (t,) = egoradar.estimate(sim.adc, sim.cfg, methods=[m])
        assert p["status"] == t["status"] == "ok", (p, t)
        if m == "doppler-interp":
            assert p["speed_m_s"] == t["speed_m_s"], (p, t)
    bad_imu = dict(sim.imu)
    bad_imu["az_m_s2"] = bad_imu["az_m_s2"].copy()
    bad_imu["az_m_s2"][3] = np.nan
    with pytest.raises(egoradar.InputError, match="imu: sample 3: az_m_s2"):
        egoradar.estimate(sim.adc, sim.cfg, methods="imu", imu=bad_imu)


def test_every_detector_name_runs_and_maps_to_its_detector():
    # The CLI's --cfar names (ca, os, caso, doppler) are the package's too; on the sub-Doppler
    # UGV run (three corners) each gives the frame an estimate.
    sim = egoradar.Scene.from_file(SCENES / "speed_ugv_0p015.toml").simulate(frames=1, seed=5)
    for name in ["ca", "os", "caso", "doppler"]:
        est = egoradar.estimate(sim.adc, sim.cfg, methods="doppler-interp", cfar=name)
        assert est[0]["status"] == "ok", (name, est[0]["status"])
    # In a furnished room the range tests differ (docs/SCENES.md, "The detector"): the CA range
    # window masks the static scatterers that smallest-of and the noise floor let through, so
    # radartrack's temporal segmentation confirms more frames.
    room = egoradar.Scene.from_file(SCENES.parent / "rooms" / "room_busy.toml").simulate(frames=12)
    ok = {
        name: sum(
            e["status"] == "ok"
            for e in egoradar.estimate(room.adc, room.cfg, methods="radartrack", cfar=name)
        )
        for name in ["ca", "caso", "doppler"]
    }
    assert ok["doppler"] > ok["ca"] and ok["caso"] > ok["ca"], ok
