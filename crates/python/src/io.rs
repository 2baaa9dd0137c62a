//! `egoradar.read_bin`, `write_bin` and `read_capture`: DCA1000 `.bin` files and capture
//! folders, with the readers and writer the CLI uses (`egoradar_radar::bin_io`).

use crate::array::{columns, complex_array, cube_shape, frames_of};
use crate::cfg::PyRadarConfig;
use crate::errors::{failure, input};
use egoradar_bench::{
    CaptureError, MAX_SIDECAR_BYTES, StagedCapture, TRUTH_CSV_HEADER, read_truth_csv,
};
use egoradar_radar::{BinReader, BinWriter, Complex32, FrameShape, RadarConfig, read_imu_csv};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::io::{BufReader, Write};
use std::path::{Path, PathBuf};

/// Every whole frame of a `.bin`, and the warning about a last frame cut short.
fn read_frames(
    path: &Path,
    cfg: &RadarConfig,
    strict: bool,
    offset_binary: bool,
) -> Result<(Vec<Complex32>, usize, Option<String>), String> {
    let r = if strict {
        BinReader::open_strict(path, cfg)
    } else {
        BinReader::open(path, cfg)
    }
    .map_err(|e| e.to_string())?
    .offset_binary(offset_binary);
    let mut r = r;
    let mut data = Vec::new();
    let mut n = 0usize;
    for f in r.by_ref() {
        let f = f.map_err(|e| e.to_string())?;
        data.extend_from_slice(&f.data);
        n += 1;
    }
    if n == 0 {
        return Err(format!(
            "{}: byte offset 0: no whole frame ({} bytes per frame)",
            path.display(),
            cfg.bytes_per_frame()
        ));
    }
    let warning = r.partial_frame().map(|p| {
        format!(
            "{}: {p}; it is skipped (strict=True makes this an error)",
            path.display()
        )
    });
    Ok((data, n, warning))
}

fn warn(py: Python<'_>, msg: &str) -> PyResult<()> {
    let cat = py.get_type::<pyo3::exceptions::PyUserWarning>();
    PyErr::warn(
        py,
        &cat,
        &std::ffi::CString::new(msg).unwrap_or_default(),
        1,
    )
}

/// Read a DCA1000 `.bin` of `cfg`'s layout: complex64 `[frame, loop, chirp, rx, sample]`.
/// A last frame cut short (the normal end of a real capture) is skipped with a warning;
/// `strict=True` makes it an error. `offset_binary=True` converts offset-binary words first.
#[pyfunction]
#[pyo3(signature = (path, cfg, strict=false, offset_binary=false))]
pub(crate) fn read_bin<'py>(
    py: Python<'py>,
    path: PathBuf,
    cfg: &PyRadarConfig,
    strict: bool,
    offset_binary: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let c = &cfg.inner;
    let (data, n, warning) = py
        .detach(|| read_frames(&path, c, strict, offset_binary))
        .map_err(input)?;
    if let Some(w) = warning {
        warn(py, &w)?;
    }
    Ok(complex_array(py, data, &cube_shape(n, FrameShape::from(c)))?.into_any())
}

/// Write frames (complex64 `[frame, loop, chirp, rx, sample]`, or one frame) as a DCA1000
/// `.bin` of `cfg`'s layout. Samples must be integers within the ADC's range (the writer
/// refuses, it never rounds or clips). The file is written under a temporary name and moved
/// into place when complete: a refused frame leaves nothing at `path`.
#[pyfunction]
pub(crate) fn write_bin(
    py: Python<'_>,
    path: PathBuf,
    adc: &Bound<'_, PyAny>,
    cfg: &PyRadarConfig,
) -> PyResult<()> {
    let c = &cfg.inner;
    let frames = frames_of(adc, FrameShape::from(c), 0, "adc")?;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .ok_or_else(|| input(format!("{}: no file name", path.display())))?;
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
        .to_path_buf();
    py.detach(|| -> Result<(), PyErrLike> {
        let mut st = StagedCapture::new(&dir);
        let mut w = BinWriter::new(st.create(&name)?, c)?;
        for f in &frames {
            w.write_frame(f)?;
        }
        let mut inner = w.finish()?;
        inner
            .flush()
            .map_err(|e| PyErrLike::Io(format!("{}: {e}", path.display())))?;
        drop(inner);
        st.commit()?;
        Ok(())
    })
    .map_err(|e| match e {
        PyErrLike::Input(m) => input(m),
        PyErrLike::Io(m) => failure(m),
    })
}

/// A failure made without the GIL, turned into an exception after it.
enum PyErrLike {
    Input(String),
    Io(String),
}

impl From<CaptureError> for PyErrLike {
    fn from(e: CaptureError) -> Self {
        PyErrLike::Io(e.to_string())
    }
}

impl From<egoradar_radar::BinError> for PyErrLike {
    fn from(e: egoradar_radar::BinError) -> Self {
        PyErrLike::Input(format!("adc: {e}"))
    }
}

fn sidecar(path: &Path) -> PyResult<Option<std::fs::File>> {
    if !path.exists() {
        return Ok(None);
    }
    let m = std::fs::metadata(path).map_err(|e| input(format!("{}: {e}", path.display())))?;
    if m.len() > MAX_SIDECAR_BYTES {
        return Err(input(format!(
            "{}: larger than {MAX_SIDECAR_BYTES} bytes, the most a capture's sidecar file may hold",
            path.display()
        )));
    }
    std::fs::File::open(path)
        .map(Some)
        .map_err(|e| input(format!("{}: {e}", path.display())))
}

/// Read a capture folder as `egoradar simulate` writes it or a DCA1000 session leaves it:
/// `{"cfg": RadarConfig, "adc": array, "imu": {column: array} | None, "truth": {"frame":
/// {column: array}} | None}` from `radar.cfg`, `adc_data.bin` and, when present, `imu.csv`
/// and `truth.csv`.
#[pyfunction]
#[pyo3(signature = (dir, strict=false, device=None))]
pub(crate) fn read_capture<'py>(
    py: Python<'py>,
    dir: PathBuf,
    strict: bool,
    device: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    let cfg = crate::cfg::open(&dir.join("radar.cfg").to_string_lossy(), device)?;
    let bin = dir.join("adc_data.bin");
    let (data, n, warning) = py
        .detach(|| read_frames(&bin, &cfg, strict, false))
        .map_err(input)?;
    if let Some(w) = warning {
        warn(py, &w)?;
    }
    let out = PyDict::new(py);
    out.set_item(
        "adc",
        complex_array(py, data, &cube_shape(n, FrameShape::from(&cfg)))?,
    )?;
    let p_imu = dir.join("imu.csv");
    match sidecar(&p_imu)? {
        Some(f) => {
            let imu = read_imu_csv(BufReader::new(f))
                .map_err(|e| input(format!("{}: {e}", p_imu.display())))?;
            out.set_item("imu", crate::scene::imu_columns(py, &imu)?)?;
        }
        None => out.set_item("imu", py.None())?,
    }
    let p_truth = dir.join("truth.csv");
    match sidecar(&p_truth)? {
        Some(f) => {
            // The capture writer's reader (it checks every field and names the line and column).
            let rows: Vec<[f64; 21]> =
                read_truth_csv(BufReader::new(f), &p_truth.display().to_string())
                    .map_err(input)?
                    .values()
                    .map(|r| r.values())
                    .collect();
            let t = PyDict::new(py);
            t.set_item("frame", columns(py, TRUTH_CSV_HEADER, &rows)?)?;
            out.set_item("truth", t)?;
        }
        None => out.set_item("truth", py.None())?,
    }
    out.set_item("cfg", Py::new(py, PyRadarConfig { inner: cfg })?)?;
    Ok(out)
}
