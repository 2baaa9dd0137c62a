//! `egoradar.RadarConfig` and `egoradar.load_cfg`: a TI mmWave `.cfg`, parsed and validated,
//! read like a mapping of its derived figures (the figures of `egoradar config show`).

use crate::errors::input;
use egoradar_radar::{BOARDS, Board, FrameShape, RadarConfig};
use pyo3::exceptions::PyKeyError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// A TI mmWave `.cfg`, parsed and validated. Read it like a mapping of its derived figures
/// (SI units, `cfg["max_velocity_mps"]`, `dict(cfg)`); `text` is the cfg as egoradar writes
/// it, `frame_shape` the `(loop, chirp, rx, sample)` shape of one frame.
#[pyclass(module = "egoradar", name = "RadarConfig", frozen)]
#[derive(Clone)]
pub struct PyRadarConfig {
    pub(crate) inner: RadarConfig,
}

impl PyRadarConfig {
    fn figure(&self, key: &str) -> Option<serde_json::Value> {
        self.inner
            .derived_figures()
            .into_iter()
            .find(|(k, _, _)| *k == key)
            .map(|(_, v, _)| v)
    }
}

fn board(device: Option<&str>) -> PyResult<Option<Board>> {
    device
        .map(|d| {
            Board::parse(d).ok_or_else(|| {
                let names: Vec<&str> = BOARDS.iter().map(|b| b.name()).collect();
                input(format!(
                    "device: unknown board '{d}' (known: {})",
                    names.join(", ")
                ))
            })
        })
        .transpose()
}

/// Load and validate a `.cfg` file (`device` names the board when the cfg does not tell).
pub(crate) fn open(path: &str, device: Option<&str>) -> PyResult<RadarConfig> {
    RadarConfig::from_file_for(path, board(device)?).map_err(input)
}

#[pymethods]
impl PyRadarConfig {
    /// Load and validate a `.cfg` file; `device` (`iwr1843boost`, `xwr1642boost`,
    /// `xwr6843isk`) when the cfg's own lines do not tell the board.
    #[staticmethod]
    #[pyo3(signature = (path, device=None))]
    fn from_file(path: std::path::PathBuf, device: Option<&str>) -> PyResult<Self> {
        Ok(PyRadarConfig {
            inner: open(&path.to_string_lossy(), device)?,
        })
    }

    /// Parse and validate cfg text.
    #[staticmethod]
    #[pyo3(signature = (text, device=None))]
    fn from_text(text: &str, device: Option<&str>) -> PyResult<Self> {
        Ok(PyRadarConfig {
            inner: RadarConfig::parse_for(text, board(device)?).map_err(input)?,
        })
    }

    /// The derived figures as a plain dict, in `config show` order.
    fn figures<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (k, v, _) in self.inner.derived_figures() {
            d.set_item(k, crate::array::json(py, &v)?)?;
        }
        Ok(d)
    }

    /// The unit of each figure (`""` for counts and names).
    fn units<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (k, _, unit) in self.inner.derived_figures() {
            d.set_item(k, unit)?;
        }
        Ok(d)
    }

    /// The figures' names.
    fn keys(&self) -> Vec<&'static str> {
        self.inner
            .derived_figures()
            .into_iter()
            .map(|(k, _, _)| k)
            .collect()
    }

    fn __getitem__<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        match self.figure(key) {
            Some(v) => crate::array::json(py, &v),
            None => Err(PyKeyError::new_err(key.to_string())),
        }
    }

    fn __contains__(&self, key: &str) -> bool {
        self.figure(key).is_some()
    }

    fn __len__(&self) -> usize {
        self.inner.derived_figures().len()
    }

    fn __iter__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.keys()
            .into_pyobject(py)?
            .try_iter()
            .map(|i| i.into_any())
    }

    /// The cfg as egoradar writes it (the `radar.cfg` of a capture).
    #[getter]
    fn text(&self) -> String {
        self.inner.to_cfg_string()
    }

    /// `(loop, chirp, rx, sample)`: one frame's shape.
    #[getter]
    fn frame_shape(&self) -> (usize, usize, usize, usize) {
        let s = FrameShape::from(&self.inner);
        (s.loops, s.chirps, s.rx, s.samples)
    }

    fn __repr__(&self) -> String {
        let s = FrameShape::from(&self.inner);
        format!(
            "RadarConfig(start_freq_hz={:.6e}, loops={}, chirps={}, rx={}, samples={}, frame_period_s={})",
            self.inner.start_freq_hz(),
            s.loops,
            s.chirps,
            s.rx,
            s.samples,
            self.inner.frame_period_s()
        )
    }
}

/// Load and validate a TI mmWave `.cfg`: a [`PyRadarConfig`], read like a dict of its derived
/// figures.
#[pyfunction]
#[pyo3(signature = (path, device=None))]
pub(crate) fn load_cfg(path: std::path::PathBuf, device: Option<&str>) -> PyResult<PyRadarConfig> {
    PyRadarConfig::from_file(path, device)
}
