"""Type stubs of egoradar's extension module (the Rust library through PyO3)."""

from os import PathLike
from typing import Any, Callable, Iterator, Mapping, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

__version__: str
METHOD_NAMES: list[str]

_Path = Union[str, PathLike[str]]
Columns = dict[str, npt.NDArray[Any]]

class EgoradarError(Exception):
    """A failure inside egoradar (I/O, synthesis, a run that could not finish)."""

class InputError(EgoradarError):
    """Bad input: the message names the file, line or byte offset and field, as the CLI's."""

class RadarConfig:
    """A TI mmWave ``.cfg``, parsed and validated; reads like a mapping of derived figures."""

    @staticmethod
    def from_file(path: _Path, device: Optional[str] = None) -> RadarConfig: ...
    @staticmethod
    def from_text(text: str, device: Optional[str] = None) -> RadarConfig: ...
    def figures(self) -> dict[str, Union[float, int, str]]:
        """The derived figures (SI units) in ``egoradar config show`` order."""
    def units(self) -> dict[str, str]:
        """Each figure's unit (``""`` for counts and names)."""
    def keys(self) -> list[str]: ...
    def __getitem__(self, key: str) -> Union[float, int, str]: ...
    def __contains__(self, key: object) -> bool: ...
    def __len__(self) -> int: ...
    def __iter__(self) -> Iterator[str]: ...
    @property
    def text(self) -> str:
        """The cfg as egoradar writes it (a capture's ``radar.cfg``)."""
    @property
    def frame_shape(self) -> tuple[int, int, int, int]:
        """``(loop, chirp, rx, sample)`` of one frame."""

def load_cfg(path: _Path, device: Optional[str] = None) -> RadarConfig:
    """Load and validate a ``.cfg``: a ``RadarConfig``, read like a dict of its derived figures."""

class Simulation:
    """A simulated capture in memory."""

    adc: npt.NDArray[np.complex64]
    """complex64 ``[frame, loop, chirp, rx, sample]``: the samples of the CLI's ``adc_data.bin``."""
    truth: dict[str, Columns]
    """``{"frame": truth.csv columns, "chirp": truth_chirps.csv columns}``."""
    imu: Columns
    """``imu.csv``'s columns."""
    cfg: RadarConfig
    seed: int
    frames: int
    clipped_samples: int
    realism: str

class Scene:
    """A scene file, loaded and validated as ``egoradar scene check`` does."""

    @staticmethod
    def from_file(path: _Path) -> Scene: ...
    @staticmethod
    def from_toml(text: str, name: str = "<string>", base_dir: Optional[_Path] = None) -> Scene: ...
    @property
    def name(self) -> str: ...
    @property
    def seed(self) -> int: ...
    @property
    def cfg(self) -> RadarConfig: ...
    def simulate(
        self,
        frames: Optional[int] = None,
        seed: Optional[int] = None,
        realism: str = "scene",
        threads: Optional[int] = None,
    ) -> Simulation:
        """Simulate ``frames`` frames (default: the whole scene); ``realism`` is ``"scene"`` (the
        scene's ``[signal]`` and ``[realism]``, as ``egoradar simulate``), ``"noiseless"``, or a
        realism profile, ``"ideal"`` or ``"lab"`` (as ``egoradar simulate --realism``)."""

def read_bin(
    path: _Path, cfg: RadarConfig, strict: bool = False, offset_binary: bool = False
) -> npt.NDArray[np.complex64]: ...
def write_bin(path: _Path, adc: npt.NDArray[np.complex64], cfg: RadarConfig) -> None: ...
def read_capture(
    dir: _Path, strict: bool = False, device: Optional[str] = None
) -> dict[str, Any]:
    """``{"cfg", "adc", "imu" | None, "truth" | None}`` of a capture folder."""

def estimate(
    adc: npt.NDArray[np.complex64],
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
) -> list[dict[str, Any]]: ...
def bench(
    suite: Optional[_Path] = None,
    methods: Union[str, Sequence[str], None] = None,
    python_estimators: Optional[
        Mapping[str, Callable[[npt.NDArray[np.complex64], RadarConfig], Optional[Mapping[str, Any]]]]
    ] = None,
    frames: Optional[int] = None,
    seed: Optional[int] = None,
    out: Optional[_Path] = None,
    threads: Optional[int] = None,
    cfar: str = "doppler",
    realism: Optional[str] = None,
) -> dict[str, Any]: ...
