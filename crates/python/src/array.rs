//! NumPy and Python values to and from the library's types.

use crate::errors::input;
use egoradar_radar::{AdcFrame, Complex32, FrameShape};
use numpy::ndarray::{ArrayD, IxDyn};
use numpy::{IntoPyArray, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// A complex64 array of `shape` that takes over `data` (no copy: NumPy's buffer is the Vec's).
pub(crate) fn complex_array<'py>(
    py: Python<'py>,
    data: Vec<Complex32>,
    shape: &[usize],
) -> PyResult<Bound<'py, PyArrayDyn<Complex32>>> {
    let a = ArrayD::from_shape_vec(IxDyn(shape), data)
        .map_err(|e| crate::errors::failure(format!("array shape {shape:?}: {e}")))?;
    Ok(a.into_pyarray(py))
}

/// The `[frame, loop, chirp, rx, sample]` shape of `frames` frames.
pub(crate) fn cube_shape(frames: usize, s: FrameShape) -> [usize; 5] {
    [frames, s.loops, s.chirps, s.rx, s.samples]
}

/// `{column: array}` of a table given by its CSV header and one value row per record:
/// integer-valued columns (`frame`, `loop`, `chirp`, `chirps`) as int64, the rest float64.
pub(crate) fn columns<'py, const N: usize>(
    py: Python<'py>,
    header: &str,
    rows: &[[f64; N]],
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, name) in header.split(',').enumerate() {
        let col: Vec<f64> = rows.iter().map(|r| r[k]).collect();
        if matches!(name, "frame" | "loop" | "chirp" | "chirps") {
            let ints: Vec<i64> = col.iter().map(|v| *v as i64).collect();
            d.set_item(name, ints.into_pyarray(py))?;
        } else {
            d.set_item(name, col.into_pyarray(py))?;
        }
    }
    Ok(d)
}

/// Frames of `shape` out of a complex64 array `[frame, loop, chirp, rx, sample]`, or one frame
/// `[loop, chirp, rx, sample]`, numbered from `first_frame`. A wrong dtype or shape is bad
/// input naming `what` and both shapes.
pub(crate) fn frames_of(
    adc: &Bound<'_, PyAny>,
    shape: FrameShape,
    first_frame: u64,
    what: &str,
) -> PyResult<Vec<AdcFrame>> {
    let arr = adc.cast::<PyArrayDyn<Complex32>>().map_err(|_| {
        input(format!(
            "{what}: expected a complex64 NumPy array (np.asarray(x, dtype=np.complex64)), got {}",
            adc.get_type()
                .name()
                .map_or_else(|_| "an object".into(), |n| n.to_string())
        ))
    })?;
    let want = [shape.loops, shape.chirps, shape.rx, shape.samples];
    let dims = arr.shape().to_vec();
    let n_frames = match dims.len() {
        4 if dims[..] == want[..] => 1,
        5 if dims[1..] == want[..] => dims[0],
        _ => {
            return Err(input(format!(
                "{what}: shape {dims:?} does not match the cfg's [frame, loop, chirp, rx, sample] = [n, {}, {}, {}, {}] (or one frame without the first axis)",
                want[0], want[1], want[2], want[3]
            )));
        }
    };
    if n_frames == 0 {
        return Err(input(format!("{what}: no frame (shape {dims:?})")));
    }
    let ro = arr.readonly();
    let view = ro.as_array();
    let per = shape.len();
    let mut out = Vec::with_capacity(n_frames);
    match view.as_slice() {
        Some(all) => {
            for (f, chunk) in all.chunks_exact(per).enumerate() {
                out.push(frame(first_frame + f as u64, shape, chunk.to_vec()));
            }
        }
        None => {
            // Not C-contiguous: the logical (C) order, element by element.
            let all: Vec<Complex32> = view.iter().copied().collect();
            for (f, chunk) in all.chunks_exact(per).enumerate() {
                out.push(frame(first_frame + f as u64, shape, chunk.to_vec()));
            }
        }
    }
    Ok(out)
}

fn frame(index: u64, shape: FrameShape, data: Vec<Complex32>) -> AdcFrame {
    let mut f = AdcFrame::zeros(index, shape);
    f.data = data;
    f
}

/// A JSON value as the Python value of the same shape (objects as dicts, arrays as lists).
pub(crate) fn json<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value;
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
        Value::Number(n) => match (n.as_i64(), n.as_u64()) {
            (Some(i), _) => i.into_pyobject(py)?.into_any(),
            (None, Some(u)) => u.into_pyobject(py)?.into_any(),
            _ => n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any(),
        },
        Value::String(s) => s.into_pyobject(py)?.into_any(),
        Value::Array(a) => {
            let l = PyList::empty(py);
            for x in a {
                l.append(json(py, x)?)?;
            }
            l.into_any()
        }
        Value::Object(o) => {
            let d = PyDict::new(py);
            for (k, x) in o {
                d.set_item(k, json(py, x)?)?;
            }
            d.into_any()
        }
    })
}
