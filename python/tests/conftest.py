"""Shared fixtures: the repository, the CLI binary the package is compared with, scratch dirs.

The comparisons with the CLI need its binary: ``EGORADAR_BIN`` (default
``target/release/egoradar``). Without it those tests are skipped, unless
``EGORADAR_PY_REQUIRED=1`` (as ``.ci/run`` sets), which makes a missing CLI or OpenRadar a
failure instead.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCENES = ROOT / "scenes" / "paper"
CFG = ROOT / "scenes" / "radar" / "iwr1843_radartrack.cfg"
REQUIRED = os.environ.get("EGORADAR_PY_REQUIRED") == "1"


def need(what: str) -> None:
    """Skip (or fail, when required) for a missing optional tool."""
    if REQUIRED:
        pytest.fail(f"{what} is required (EGORADAR_PY_REQUIRED=1)")
    pytest.skip(f"{what} not available")


@pytest.fixture(scope="session")
def cli() -> Path:
    p = Path(os.environ.get("EGORADAR_BIN", ROOT / "target" / "release" / "egoradar"))
    if not p.is_file():
        need(f"the egoradar CLI at {p} (set EGORADAR_BIN)")
    return p


def run_cli(cli: Path, *args: str, cwd: Path | None = None, check: bool = True) -> subprocess.CompletedProcess:
    r = subprocess.run([str(cli), *args], cwd=cwd, capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"egoradar {' '.join(args)} exited {r.returncode}: {r.stderr}")
    return r


@pytest.fixture(scope="session")
def cli_capture(cli: Path, tmp_path_factory: pytest.TempPathFactory):
    """Capture folders written by ``egoradar simulate`` (scene name, frames, seed) → folder."""
    made: dict[tuple[str, int, int], Path] = {}

    def make(scene: str, frames: int, seed: int) -> Path:
        key = (scene, frames, seed)
        if key not in made:
            out = tmp_path_factory.mktemp("cap") / scene
            run_cli(cli, "simulate", str(SCENES / f"{scene}.toml"), "--out", str(out),
                    "--frames", str(frames), "--seed", str(seed))
            made[key] = out
        return made[key]

    return make


@pytest.fixture()
def small_suite(tmp_path: Path) -> Path:
    """A folder suite of two paper scenes and their cfg (the scenes' relative cfg path holds)."""
    suite = tmp_path / "suite" / "paper"
    suite.mkdir(parents=True)
    (tmp_path / "suite" / "radar").mkdir()
    shutil.copy(CFG, tmp_path / "suite" / "radar" / CFG.name)
    for name in ("speed_ugv_0p015", "refl_2static_1dynamic"):
        shutil.copy(SCENES / f"{name}.toml", suite / f"{name}.toml")
    return suite
