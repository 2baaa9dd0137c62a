"""RadarConfig: the derived figures of `egoradar config show`, read like a mapping."""

from __future__ import annotations

import json
from collections.abc import Mapping

import pytest

import egoradar
from conftest import CFG, run_cli


def test_figures_equal_config_show_json(cli):
    cfg = egoradar.load_cfg(CFG)
    cli_figs = json.loads(run_cli(cli, "config", "show", str(CFG), "--json").stdout)
    assert cfg.figures() == cli_figs


def test_reads_like_a_mapping():
    cfg = egoradar.load_cfg(CFG)
    assert isinstance(cfg, Mapping)
    assert dict(cfg) == cfg.figures()
    assert len(cfg) == len(cfg.figures())
    assert "max_velocity_mps" in cfg and "nonsense" not in cfg
    # IWR1843 RadarTrack cfg: 77 GHz start, 3 TX, 4 RX, 256 samples, 182 loops.
    assert cfg["start_freq_hz"] == pytest.approx(77e9)
    assert cfg["num_tx"] == 3 and cfg["num_rx"] == 4 and cfg["num_adc_samples"] == 256
    assert cfg.frame_shape == (182, 3, 4, 256)
    assert cfg.units()["max_velocity_mps"] == "m/s"
    with pytest.raises(KeyError):
        cfg["nonsense"]


def test_text_round_trips():
    cfg = egoradar.load_cfg(CFG)
    again = egoradar.RadarConfig.from_text(cfg.text)
    assert again.figures() == cfg.figures()


def test_bad_cfg_text_names_the_line():
    text = CFG.read_text().replace("profileCfg 0 77", "profileCfg 0 7x7", 1)
    with pytest.raises(egoradar.InputError, match=r"profileCfg\.startFreq.*7x7"):
        egoradar.RadarConfig.from_text(text)


def test_unknown_device():
    with pytest.raises(egoradar.InputError, match="unknown board 'iwr9999'"):
        egoradar.load_cfg(CFG, device="iwr9999")


def test_missing_file_is_input_error(tmp_path):
    with pytest.raises(egoradar.InputError, match="nope.cfg"):
        egoradar.load_cfg(tmp_path / "nope.cfg")
    assert issubclass(egoradar.InputError, egoradar.EgoradarError)
