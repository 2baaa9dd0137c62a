"""Synthesis and estimation release the GIL: Python threads run while they work."""

from __future__ import annotations

import threading
import time

import egoradar
from conftest import SCENES


def ticks_while(work) -> tuple[int, float]:
    """Python-level loop iterations on this thread while `work` runs on another."""
    done = threading.Event()
    t = threading.Thread(target=lambda: (work(), done.set()))
    start = time.perf_counter()
    t.start()
    n = 0
    while not done.is_set():
        n += 1
    t.join()
    return n, time.perf_counter() - start


def test_simulate_and_estimate_release_the_gil():
    scene = egoradar.Scene.from_file(SCENES / "refl_2static_1dynamic.toml")
    n, s = ticks_while(lambda: scene.simulate(frames=6, seed=1, threads=1))
    # A call that held the GIL would leave this thread only the interpreter's switch interval
    # (5 ms) now and then; free, it spins millions of times per second.
    assert s > 0.1 and n / s > 100_000, (n, s)
    sim = scene.simulate(frames=6, seed=1)
    n, s = ticks_while(lambda: egoradar.estimate(sim.adc, sim.cfg, threads=1))
    assert s > 0.03 and n / s > 100_000, (n, s)
