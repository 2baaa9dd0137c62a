//! `egoradar._native`: the extension module behind `import egoradar` (python/egoradar).
//!
//! It exposes the library, not the CLI: a cfg's derived figures (`cfg::PyRadarConfig`),
//! scenes and their simulation into NumPy arrays (`scene`), the DCA1000 `.bin` reader and
//! writer (`io`), the estimators (`estimate`) and the bench with Python callables as
//! in-process methods ([`bench`]). Every call that synthesises or estimates releases the GIL and
//! runs on a rayon pool of the size asked for; every failure is a Python exception carrying the
//! CLI's own one-line message (file, line or byte offset, field).
#![warn(unreachable_pub)]

use pyo3::prelude::*;

mod array;
mod bench;
mod cfg;
mod errors;
mod estimate;
mod io;
mod scene;

/// A rayon pool of `threads` workers (`None`: one per core, as the CLI's default).
pub(crate) fn pool(threads: Option<usize>) -> PyResult<rayon::ThreadPool> {
    if threads == Some(0) {
        return Err(errors::input("threads: must be at least 1"));
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(|e| errors::failure(format!("thread pool: {e}")))
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("EgoradarError", py.get_type::<errors::EgoradarError>())?;
    m.add("InputError", py.get_type::<errors::InputError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("METHOD_NAMES", egoradar_estimator::METHOD_NAMES.to_vec())?;
    m.add_class::<cfg::PyRadarConfig>()?;
    m.add_class::<scene::PyScene>()?;
    m.add_class::<scene::PySimulation>()?;
    m.add_function(wrap_pyfunction!(cfg::load_cfg, m)?)?;
    m.add_function(wrap_pyfunction!(io::read_bin, m)?)?;
    m.add_function(wrap_pyfunction!(io::write_bin, m)?)?;
    m.add_function(wrap_pyfunction!(io::read_capture, m)?)?;
    m.add_function(wrap_pyfunction!(estimate::estimate, m)?)?;
    m.add_function(wrap_pyfunction!(bench::bench, m)?)?;
    Ok(())
}
