"""read_bin / write_bin / read_capture against the CLI's files and OpenRadar's reader."""

from __future__ import annotations

import importlib.util
import warnings

import numpy as np
import pytest

import egoradar
from conftest import need


def openradar_adc():
    """OpenRadar's `mmwave/dataloader/adc.py` (PyPI `openradar`), loaded on its own: the
    package's `__init__` pulls in scipy and scikit-learn, which reading a `.bin` does not need."""
    spec = importlib.util.find_spec("mmwave")
    if spec is None or not spec.submodule_search_locations:
        need("OpenRadar (pip install openradar --no-deps)")
    path = next(iter(spec.submodule_search_locations)) + "/dataloader/adc.py"
    s = importlib.util.spec_from_file_location("openradar_adc", path)
    mod = importlib.util.module_from_spec(s)
    s.loader.exec_module(mod)
    return mod


def test_read_bin_equals_openradar_with_the_int16_fix(cli_capture):
    cap = cli_capture("refl_1static_1dynamic", 2, 3)
    cfg = egoradar.load_cfg(cap / "radar.cfg")
    ours = egoradar.read_bin(cap / "adc_data.bin", cfg)
    adc = openradar_adc()
    loops, chirps, rx, samples = cfg.frame_shape
    # OpenRadar reads uint16 words; the DCA1000 writes signed int16 ("the int16 fix").
    raw = np.fromfile(cap / "adc_data.bin", dtype=np.int16)
    per_frame = loops * chirps * rx * samples * 2
    assert raw.size == 2 * per_frame
    for f in range(2):
        theirs = adc.DCA1000.organize(raw[f * per_frame:(f + 1) * per_frame], loops * chirps, rx, samples)
        if cfg["iq_order"] == "QI":
            # OpenRadar assumes I first (mmWave Studio's order); with `adcbufCfg` sample swap 1
            # (the SDK demo's) the DCA1000 stream holds Q first, so its "I" is Q.
            theirs = theirs.imag + 1j * theirs.real
        assert np.array_equal(ours[f].reshape(loops * chirps, rx, samples), theirs)
    # Without the fix, negative samples read as large positive ones.
    wrong = adc.DCA1000.organize(raw[:per_frame].astype(np.uint16), loops * chirps, rx, samples)
    if cfg["iq_order"] == "QI":
        wrong = wrong.imag + 1j * wrong.real
    assert not np.array_equal(ours[0].reshape(loops * chirps, rx, samples), wrong)


def test_write_bin_is_byte_identical_to_the_cli(tmp_path, cli_capture):
    cap = cli_capture("speed_ugv_0p015", 3, 7)
    cfg = egoradar.load_cfg(cap / "radar.cfg")
    adc = egoradar.read_bin(cap / "adc_data.bin", cfg)
    out = tmp_path / "again.bin"
    egoradar.write_bin(out, adc, cfg)
    assert out.read_bytes() == (cap / "adc_data.bin").read_bytes()
    egoradar.write_bin(tmp_path / "one.bin", adc[1], cfg)  # one frame without the first axis
    assert np.array_equal(egoradar.read_bin(tmp_path / "one.bin", cfg)[0], adc[1])


def test_write_bin_refuses_and_leaves_nothing(tmp_path):
    scene = egoradar.Scene.from_file(egoradar_scene())
    sim = scene.simulate(frames=1, seed=1, realism="noiseless")
    out = tmp_path / "x.bin"
    with pytest.raises(egoradar.InputError, match=r"frame 0 loop 0 chirp 0 rx 0 sample \d+: I = .* is not an integer"):
        egoradar.write_bin(out, sim.adc, sim.cfg)
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(egoradar.InputError, match=r"adc: shape \[2, 3\]"):
        egoradar.write_bin(out, np.zeros((2, 3), np.complex64), sim.cfg)


def egoradar_scene():
    from conftest import SCENES
    return SCENES / "speed_ugv_0p015.toml"


def test_cut_short_frame_warns_or_fails(tmp_path, cli_capture):
    cap = cli_capture("speed_ugv_0p015", 3, 7)
    cfg = egoradar.load_cfg(cap / "radar.cfg")
    cut = tmp_path / "cut.bin"
    data = (cap / "adc_data.bin").read_bytes()
    cut.write_bytes(data[: len(data) - 100])
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        adc = egoradar.read_bin(cut, cfg)
    assert adc.shape[0] == 2
    assert any("cut short" in str(x.message) for x in w)
    with pytest.raises(egoradar.InputError, match="cut.bin"):
        egoradar.read_bin(cut, cfg, strict=True)


def test_read_capture(cli_capture):
    cap = cli_capture("speed_ugv_0p015", 3, 7)
    c = egoradar.read_capture(cap)
    sim = egoradar.Scene.from_file(egoradar_scene()).simulate(frames=3, seed=7)
    assert np.array_equal(c["adc"], sim.adc)
    for k, v in sim.truth["frame"].items():
        assert np.array_equal(c["truth"]["frame"][k], v), k
    for k, v in sim.imu.items():
        assert np.array_equal(c["imu"][k], v), k
    assert c["cfg"].figures() == sim.cfg.figures()
