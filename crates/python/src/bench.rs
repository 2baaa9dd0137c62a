//! `egoradar.bench`: the CLI's bench run (the same suite check, run and outputs), with Python
//! callables as in-process methods beside the built-in ones.

use crate::cfg::PyRadarConfig;
use crate::errors::{failure, input};
use egoradar_bench::StagedDir;
use egoradar_bench::write_outputs;
use egoradar_bench::{
    ExternalEstimate, ExternalOptions, ExternalSpecError, check_added_name,
    run_suite_with_externals,
};
use egoradar_bench::{InProcess, InProcessMethod, RunOptions, detector_name};
use egoradar_bench::{RunPlan, SuiteRun, check_suite};
use egoradar_bench::{SuiteEntry, embedded_suite, folder_suite};
use egoradar_estimator::METHOD_NAMES;
use egoradar_radar::{AdcFrame, RadarConfig};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::PathBuf;
use std::sync::Arc;

/// A Python callable `f(adc_frame, cfg) -> dict | None` as a bench method.
struct PyMethod {
    name: String,
    func: Py<PyAny>,
}

/// A finite number ≥ 0 under `key`, if the key is there and not `None`.
fn non_negative(d: &Bound<'_, PyDict>, key: &str) -> Result<Option<f64>, String> {
    match d.get_item(key).map_err(|e| e.to_string())? {
        None => Ok(None),
        Some(v) if v.is_none() => Ok(None),
        Some(v) => match v.extract::<f64>() {
            Ok(x) if x.is_finite() && x >= 0.0 => Ok(Some(x)),
            _ => Err(format!("'{key}' = {v} is not a finite number ≥ 0")),
        },
    }
}

/// The external contract's fields out of the callable's answer (`docs/FORMATS.md`,
/// "External estimators"): `speed_m_s` (finite, ≥ 0), optional `velocity_m_s` (three finite
/// numbers, radar frame) and `sigma_speed_m_s` (finite, ≥ 0).
fn parse_answer(v: &Bound<'_, PyAny>) -> Result<Option<ExternalEstimate>, String> {
    if v.is_none() {
        return Ok(None);
    }
    let d = v.cast::<PyDict>().map_err(|_| {
        format!(
            "returned {}, expected a dict with 'speed_m_s' or None",
            v.get_type()
                .name()
                .map_or_else(|_| "an object".into(), |n| n.to_string())
        )
    })?;
    let speed = non_negative(d, "speed_m_s")?.ok_or("no 'speed_m_s' in the returned dict")?;
    let sigma = non_negative(d, "sigma_speed_m_s")?;
    let velocity = match d.get_item("velocity_m_s").map_err(|e| e.to_string())? {
        None => None,
        Some(x) if x.is_none() => None,
        Some(x) => match x.extract::<Vec<f64>>() {
            Ok(v) if v.len() == 3 && v.iter().all(|c| c.is_finite()) => Some([v[0], v[1], v[2]]),
            _ => return Err(format!("'velocity_m_s' = {x} is not three finite numbers")),
        },
    };
    Ok(Some(ExternalEstimate {
        speed_m_s: speed,
        velocity_m_s: velocity,
        sigma_speed_m_s: sigma,
    }))
}

impl InProcessMethod for PyMethod {
    fn name(&self) -> &str {
        &self.name
    }

    fn estimate(
        &self,
        frame: &AdcFrame,
        cfg: &RadarConfig,
    ) -> Result<Option<ExternalEstimate>, String> {
        Python::attach(|py| {
            let s = frame.shape;
            let arr = crate::array::complex_array(
                py,
                frame.data.clone(),
                &[s.loops, s.chirps, s.rx, s.samples],
            )
            .map_err(|e| e.to_string())?;
            let cfg =
                Py::new(py, PyRadarConfig { inner: cfg.clone() }).map_err(|e| e.to_string())?;
            match self.func.bind(py).call1((arr, cfg)) {
                Ok(v) => parse_answer(&v),
                Err(e) => {
                    let kind = e
                        .get_type(py)
                        .name()
                        .map_or_else(|_| "Exception".into(), |n| n.to_string());
                    let msg = e.value(py).to_string();
                    // One line: the status of the frame in results.csv.
                    Err(format!("{kind}: {}", msg.replace(['\n', '\r'], " ")))
                }
            }
        })
    }
}

/// The Python estimators' names and callables, checked as externals' names are: unique, of
/// `[A-Za-z0-9._-]`, at most 32 characters, not a built-in method's.
fn py_methods(estimators: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<InProcess>> {
    let Some(d) = estimators else {
        return Ok(Vec::new());
    };
    let mut out: Vec<InProcess> = Vec::new();
    for (k, v) in d.iter() {
        let name: String = k
            .extract()
            .map_err(|_| input(format!("python_estimators: key {k} is not a string")))?;
        match check_added_name(&name) {
            Ok(()) => {}
            Err(ExternalSpecError::BuiltIn(_)) => {
                return Err(input(format!(
                    "python_estimators: '{name}' is a built-in method's name"
                )));
            }
            Err(_) => {
                return Err(input(format!(
                    "python_estimators: '{name}': a name is 1–32 characters of A–Z, a–z, 0–9, '-', '_', '.'"
                )));
            }
        }
        if !v.is_callable() {
            return Err(input(format!(
                "python_estimators: '{name}' is not callable"
            )));
        }
        out.push(InProcess(Arc::new(PyMethod {
            name,
            func: v.unbind(),
        })));
    }
    Ok(out)
}

/// Run a bench suite — the embedded paper suite (`suite=None`) or a folder of scene files —
/// with the built-in `methods` (`"all"`, a name or a list) and `python_estimators` (`{name:
/// f(adc_frame, cfg) -> {"speed_m_s": …, "velocity_m_s": (vx, vy, vz), "sigma_speed_m_s": …}
/// | None}`), each called in-process on every frame (complex64 `[loop, chirp, rx, sample]`)
/// beside the built-ins; an exception in one is that frame's status, and the run goes on.
/// Scenes are checked first, as `egoradar bench` checks them: a bad one raises `InputError`
/// before anything runs. With `out`, the report folder is written (as the CLI's, staged and
/// moved into place). Returns `{"rows": [row dict, …], "scenes": [...], "failures": [(scene,
/// reason), …], "out": path | None}`; rows are `results.json`'s. The GIL is released while
/// the scenes run on `threads` workers (default: one per core); each callable takes it back.
#[pyfunction]
#[pyo3(signature = (suite=None, methods=None, python_estimators=None, frames=None, seed=None, out=None, threads=None, cfar="doppler", realism=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn bench<'py>(
    py: Python<'py>,
    suite: Option<PathBuf>,
    methods: Option<&Bound<'py, PyAny>>,
    python_estimators: Option<&Bound<'py, PyDict>>,
    frames: Option<u64>,
    seed: Option<u64>,
    out: Option<PathBuf>,
    threads: Option<usize>,
    cfar: &str,
    realism: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    let builtins: Vec<String> = match methods {
        Some(m) if !m.is_none() => crate::estimate::method_names(m)?,
        _ => METHOD_NAMES.to_vec(),
    }
    .into_iter()
    .map(String::from)
    .collect();
    let in_process = py_methods(python_estimators)?;
    if frames == Some(0) {
        return Err(input("frames: must be at least 1"));
    }
    let (mut entries, suite_name): (Vec<SuiteEntry>, String) = match &suite {
        Some(d) => (folder_suite(d).map_err(input)?, d.display().to_string()),
        None => (embedded_suite(), "embedded paper suite".into()),
    };
    // As the CLI's `--realism`: the embedded paper suite runs in the lab world unless named.
    let named = realism
        .map(|s| {
            egoradar_scene::RealismProfile::parse(s)
                .ok_or_else(|| input(format!("realism: unknown {s:?} (known: ideal, lab)")))
        })
        .transpose()?;
    let realism = egoradar_bench::suite_realism(named, suite.is_none());
    for e in &mut entries {
        e.realism = realism;
    }
    let fe = crate::estimate::front_end(cfar)?;
    let pool = crate::pool(threads)?;
    let check = py
        .detach(|| pool.install(|| check_suite(&entries, seed)))
        .map_err(|f| input(f.msg()))?;
    let mut all_methods = builtins.clone();
    all_methods.extend(in_process.iter().map(|m| m.0.name().to_string()));
    let plan = RunPlan {
        suite: suite_name,
        seed,
        max_frames: frames,
        methods: all_methods,
        detector: detector_name(&fe.cfar),
        shard: None,
        prior: None,
        segmentation: None,
        realism: realism.map(|p| egoradar_scene::Realism::of_profile(p).describe()),
    };
    let opts = RunOptions {
        methods: builtins,
        seed,
        max_frames: frames,
        front_end: fe,
        in_process,
        ..Default::default()
    };
    let no_externals = ExternalOptions {
        externals: Vec::new(),
        timeout_s: egoradar_bench::EXTERNAL_DEFAULT_TIMEOUT_S,
    };
    let results = py.detach(|| {
        pool.install(|| run_suite_with_externals(&entries, &opts, &no_externals, &|_| {}))
    });
    let SuiteRun { mut rows, meta, .. } = check.finish(&plan, &entries, results);
    if let Some(dir) = &out {
        py.detach(|| -> Result<(), String> {
            let stage = StagedDir::new(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
            write_outputs(stage.path(), &mut rows, &meta)
                .map_err(|e| format!("{}: {e}", dir.display()))?;
            stage
                .commit()
                .map_err(|e| format!("{}: {e}", dir.display()))
        })
        .map_err(failure)?;
    }
    let d = PyDict::new(py);
    let json_rows = serde_json::to_value(&rows).map_err(failure)?;
    d.set_item("rows", crate::array::json(py, &json_rows)?)?;
    d.set_item("scenes", meta.scenes.clone())?;
    let fl = PyList::empty(py);
    for (s, m) in &meta.failures {
        fl.append((s.clone(), m.clone()))?;
    }
    d.set_item("failures", fl)?;
    d.set_item("out", out.map(|p| p.display().to_string()))?;
    Ok(d)
}
