"""Synthesis and estimation release the GIL: Python threads run while they work."""

from __future__ import annotations

import threading
import time

import egoradar
from conftest import SCENES


def python_runs_during(work) -> tuple[int, float]:
    """How many times this thread ran Python code while `work` ran in native code on another
    thread, and how long `work` took. A call that held the GIL would leave this thread no
    iteration inside its window: the worker holds the GIL from its first timestamp to the
    native call and again from the call's return to its second timestamp."""
    window: dict[str, float] = {}

    def worker() -> None:
        window["start"] = time.perf_counter()
        work()
        window["end"] = time.perf_counter()

    t = threading.Thread(target=worker)
    t.start()
    stamps = []
    while t.is_alive():
        stamps.append(time.perf_counter())
    t.join()
    inside = sum(window["start"] < s < window["end"] for s in stamps)
    return inside, window["end"] - window["start"]


def test_simulate_and_estimate_release_the_gil():
    scene = egoradar.Scene.from_file(SCENES / "refl_2static_1dynamic.toml")
    n, s = python_runs_during(lambda: scene.simulate(frames=4, seed=1, threads=1))
    # Free, this thread appends ≈ 10⁶ timestamps a second here; behind a C call that holds the
    # GIL (e.g. `sum(range(3 * 10**7))`) it managed ≈ 7·10³ a second.
    assert n / s > 100_000, (n, s)
    sim = scene.simulate(frames=4, seed=1)
    n, s = python_runs_during(lambda: egoradar.estimate(sim.adc, sim.cfg, threads=1))
    assert n / s > 100_000, (n, s)
