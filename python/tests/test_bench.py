"""egoradar.bench: the CLI's bench, with Python callables as in-process methods."""

from __future__ import annotations

import numpy as np
import pytest

import egoradar
from conftest import run_cli


def test_builtins_give_the_cli_results_csv(small_suite, tmp_path, cli):
    out = tmp_path / "py-report"
    r = egoradar.bench(small_suite, methods=["radartrack", "doppler-interp"], frames=2, seed=4, out=out)
    cli_out = tmp_path / "cli-report"
    run_cli(cli, "bench", str(small_suite), "--methods", "radartrack,doppler-interp",
            "--frames", "2", "--seed", "4", "--out", str(cli_out))
    assert (out / "results.csv").read_bytes() == (cli_out / "results.csv").read_bytes()
    assert sorted(r["scenes"]) == ["refl_2static_1dynamic", "speed_ugv_0p015"]
    assert r["failures"] == [] and len(r["rows"]) == 2 * 2 * 2
    assert r["out"] == str(out)


def test_python_estimators_run_beside_the_builtins(small_suite):
    seen = []

    def constant(adc_frame, cfg):
        seen.append((adc_frame.shape, adc_frame.dtype, cfg["num_loops"]))
        return {"speed_m_s": 0.1, "velocity_m_s": (0.0, 0.1, 0.0), "sigma_speed_m_s": 0.01}

    def via_egoradar(adc_frame, cfg):
        e = egoradar.estimate(adc_frame, cfg, methods="doppler-interp", threads=1)[0]
        return None if e["status"] != "ok" else {"speed_m_s": e["speed_m_s"]}

    def raises(adc_frame, cfg):
        raise ValueError("boom\nsecond line")

    def wrong(adc_frame, cfg):
        return {"speed_m_s": -1.0}

    r = egoradar.bench(
        small_suite,
        methods=["doppler-interp"],
        python_estimators={"const": constant, "mine": via_egoradar, "raises": raises, "wrong": wrong},
        frames=2,
        seed=4,
    )
    rows = {(x["scene"], x["frame"], x["method"]): x for x in r["rows"]}
    assert len(rows) == 2 * 2 * 5
    for (scene, frame, method), x in rows.items():
        if method == "const":
            assert x["status"] == "ok" and x["speed_m_s"] == 0.1 and x["vy_m_s"] == 0.1
            assert x["sigma_speed_m_s"] == 0.01
            assert x["heading_rad"] == 0.0
        elif method == "raises":
            assert x["status"] == "in-process failed: ValueError: boom second line"
            assert x["speed_m_s"] is None
        elif method == "wrong":
            assert x["status"].startswith("in-process failed: 'speed_m_s' = -1.0 is not a finite number")
        elif method == "mine":
            # The frame's time does not enter doppler-interp: in-process equals built-in.
            builtin = rows[(scene, frame, "doppler-interp")]
            if builtin["status"] == "ok":
                assert x["status"] == "ok" and x["speed_m_s"] == builtin["speed_m_s"]
            else:
                assert x["status"] == "in-process: no estimate for this frame"
        # Truth is the bench's, whatever the method.
        assert x["truth_speed_m_s"] == rows[(scene, frame, "doppler-interp")]["truth_speed_m_s"]
    assert len(seen) == 4 and all(s == ((182, 3, 4, 256), np.complex64, 182) for s in seen)


def test_bad_estimators_and_suites(small_suite, tmp_path):
    with pytest.raises(egoradar.InputError, match="'radartrack' is a built-in"):
        egoradar.bench(small_suite, python_estimators={"radartrack": lambda a, c: None})
    with pytest.raises(egoradar.InputError, match="'x y'"):
        egoradar.bench(small_suite, python_estimators={"x y": lambda a, c: None})
    with pytest.raises(egoradar.InputError, match="'f' is not callable"):
        egoradar.bench(small_suite, python_estimators={"f": 3})
    (small_suite / "broken.toml").write_text("duration_s = 1.0\n")
    with pytest.raises(egoradar.InputError, match="broken"):
        egoradar.bench(small_suite, frames=1, out=tmp_path / "never")
    assert not (tmp_path / "never").exists()


def test_realism_replaces_the_scenes_profile_and_is_checked(small_suite):
    # realism= is the CLI's --realism: the lab world changes the frames, so the estimates move.
    ideal = egoradar.bench(small_suite, methods="doppler-argmax", frames=1, seed=2)
    lab = egoradar.bench(small_suite, methods="doppler-argmax", frames=1, seed=2, realism="lab")
    assert len(ideal["rows"]) == len(lab["rows"]) > 0
    assert any(a["speed_m_s"] != b["speed_m_s"] for a, b in zip(ideal["rows"], lab["rows"]))
    same = egoradar.bench(small_suite, methods="doppler-argmax", frames=1, seed=2, realism="ideal")
    assert [r["speed_m_s"] for r in same["rows"]] == [r["speed_m_s"] for r in ideal["rows"]]
    with pytest.raises(egoradar.InputError, match="realism: unknown \"xx\" \\(known: ideal, lab\\)"):
        egoradar.bench(small_suite, frames=1, realism="xx")
