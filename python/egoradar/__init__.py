"""egoradar from Python: simulate a TI IWR1843 + DCA1000 radar on a moving platform, read and
write DCA1000 captures, estimate the ego speed, and bench estimators, your own among them.

    import egoradar
    scene = egoradar.Scene.from_file("scenes/speed_sub_doppler.toml")
    sim = scene.simulate(frames=10, seed=1)            # sim.adc: complex64 [frame, loop, chirp, rx, sample]
    est = egoradar.estimate(sim.adc, sim.cfg, methods=["radartrack", "doppler-interp"])
    report = egoradar.bench(methods="all", python_estimators={"mine": my_estimator}, frames=5)

Everything runs in the Rust library (the CLI's own code paths): the GIL is released while a call
synthesises or estimates, and ``threads=`` sets the worker count. Bad input raises
``InputError`` with the CLI's message (file, line or byte offset, field); other failures raise
``EgoradarError``.
"""

from __future__ import annotations

from collections.abc import Mapping
from os import PathLike
from typing import Any, Callable, Optional, Sequence, Union

import numpy as np

from egoradar import _native
from egoradar._native import (
    METHOD_NAMES,
    EgoradarError,
    InputError,
    RadarConfig,
    Scene,
    Simulation,
    __version__,
    load_cfg,
    read_capture,
)

__all__ = [
    "METHOD_NAMES",
    "EgoradarError",
    "InputError",
    "RadarConfig",
    "Scene",
    "Simulation",
    "__version__",
    "bench",
    "estimate",
    "load_cfg",
    "read_bin",
    "read_capture",
    "write_bin",
]

# A RadarConfig reads like a read-only dict of its derived figures.
Mapping.register(RadarConfig)


def _cube(adc: Any) -> np.ndarray:
    """``adc`` as a C-contiguous complex64 array (no copy when it already is one)."""
    return np.ascontiguousarray(adc, dtype=np.complex64)


def read_bin(
    path: Union[str, PathLike], cfg: RadarConfig, strict: bool = False, offset_binary: bool = False
) -> np.ndarray:
    """Read a DCA1000 ``.bin`` of ``cfg``'s layout: complex64 ``[frame, loop, chirp, rx, sample]``.

    A last frame cut short (the normal end of a real capture) is skipped with a warning;
    ``strict=True`` makes it an ``InputError``. ``offset_binary=True`` converts offset-binary
    ADC words to two's complement first.
    """
    return _native.read_bin(path, cfg, strict, offset_binary)


def write_bin(path: Union[str, PathLike], adc: Any, cfg: RadarConfig) -> None:
    """Write frames (``[frame, loop, chirp, rx, sample]`` or one frame) as a DCA1000 ``.bin``.

    Samples must be integers within the ADC's range: the writer refuses (``InputError`` naming
    the frame, loop, chirp, rx and sample), it never rounds or clips, and a refused write leaves
    nothing at ``path``.
    """
    _native.write_bin(path, _cube(adc), cfg)


def estimate(
    adc: Any,
    cfg: RadarConfig,
    methods: Union[str, Sequence[str], None] = None,
    imu: Optional[Mapping[str, Any]] = None,
    heading_prior_deg: Optional[float] = None,
    seed: int = 0,
    cfar: str = "doppler",
    first_frame: int = 0,
    threads: Optional[int] = None,
    axis_prior_deg: Optional[float] = None,
    paper_segmentation: bool = False,
) -> list[dict[str, Any]]:
    """Estimate the ego speed of every frame with each method, as ``egoradar estimate`` does.

    ``adc`` is ``[frame, loop, chirp, rx, sample]`` (or one frame), any complex dtype (converted
    to complex64). ``methods`` is ``"all"`` (default), a name or a list of names of
    ``METHOD_NAMES``; ``imu`` a ``{column: array}`` dict as ``Simulation.imu`` (needed by
    ``imu``); frames are numbered from ``first_frame``. ``heading_prior_deg`` tells the methods
    the direction of travel (degrees from boresight toward +x); ``axis_prior_deg`` instead the
    axis of a wheeled platform that may reverse (its body x axis in the radar frame).
    ``paper_segmentation`` gives ``radartrack`` the paper's single-frame segmentation instead
    of the temporal one (static points confirmed by their drift over the last frames); the
    methods keep their state from frame to frame, so pass a capture's frames in order.
    Returns one dict per frame and method:
    ``frame``, ``method``, ``status`` (``"ok"`` or why there is no estimate), ``speed_m_s``,
    ``sigma_speed_m_s``, ``velocity_m_s`` (``(vx, vy, vz)``, ``vz`` ``None`` when not
    observed), ``covariance_m2_s2`` (3×3), ``vz_gradient`` (how far the velocity moves per
    m/s of a true v_z the fit did not estimate, ``None`` when v_z was estimated or the method
    does not give it; docs/CRB.md §8), ``heading_rad``, ``n_static``.
    """
    return _native.estimate(
        _cube(adc),
        cfg,
        methods,
        imu,
        heading_prior_deg,
        seed,
        cfar,
        first_frame,
        threads,
        axis_prior_deg,
        paper_segmentation,
    )


Estimator = Callable[[np.ndarray, RadarConfig], Optional[Mapping[str, Any]]]


def bench(
    suite: Union[str, PathLike, None] = None,
    methods: Union[str, Sequence[str], None] = None,
    python_estimators: Optional[Mapping[str, Estimator]] = None,
    frames: Optional[int] = None,
    seed: Optional[int] = None,
    out: Union[str, PathLike, None] = None,
    threads: Optional[int] = None,
    cfar: str = "doppler",
    realism: Optional[str] = None,
) -> dict[str, Any]:
    """Run a bench suite with the built-in ``methods`` and your ``python_estimators``.

    ``suite`` is ``None`` (the embedded paper suite) or a folder of scene files. ``realism``
    (``"ideal"`` or ``"lab"``) replaces every scene's profile; the embedded suite runs in
    ``"lab"`` unless it is given.
    ``python_estimators`` maps a name to ``f(adc_frame, cfg)``, called in-process on every frame
    (complex64 ``[loop, chirp, rx, sample]``) beside the built-ins; it returns ``None`` (no
    estimate) or a dict with ``speed_m_s`` and optionally ``velocity_m_s`` (radar frame) and
    ``sigma_speed_m_s``. An exception in it becomes that frame's status; the run goes on. With
    ``out`` the CLI's report folder is written. Returns ``{"rows", "scenes", "failures", "out"}``
    (rows as in ``results.json``).
    """
    return _native.bench(
        suite, methods, dict(python_estimators or {}), frames, seed, out, threads, cfar, realism
    )
