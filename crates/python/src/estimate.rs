//! `egoradar.estimate`: the CLI's `estimate` loop (one shared front end per frame, every method
//! in order with its state carried from frame to frame) on frames held in NumPy.

use crate::array::frames_of;
use crate::cfg::PyRadarConfig;
use crate::errors::input;
use egoradar_estimator::{
    Estimate, FramePipeline, FrontEndConfig, METHOD_NAMES, MethodSettings, MotionPrior, NoEstimate,
    SpeedEstimator, make_estimator_with,
};
use egoradar_radar::{AdcFrame, FrameShape, ImuSample, RadarConfig};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};

/// The front end's detector by its CLI name (`--cfar ca|os|caso|doppler`).
pub(crate) fn front_end(cfar: &str) -> PyResult<FrontEndConfig> {
    use egoradar_estimator::CfarParams;
    let p = CfarParams::named(cfar).ok_or_else(|| {
        input(format!(
            "cfar: unknown '{cfar}' (known: {})",
            CfarParams::NAMES.join(", ")
        ))
    })?;
    Ok(FrontEndConfig {
        cfar: p,
        ..FrontEndConfig::default()
    })
}

/// `"all"`, one name, or a list of names, checked against the registry (duplicates dropped).
pub(crate) fn method_names(methods: &Bound<'_, PyAny>) -> PyResult<Vec<&'static str>> {
    let asked: Vec<String> = if let Ok(s) = methods.cast::<PyString>() {
        vec![s.to_string()]
    } else {
        methods
            .extract::<Vec<String>>()
            .map_err(|_| input("methods: expected \"all\", a name, or a list of names"))?
    };
    egoradar_estimator::parse_method_list(asked.iter().map(String::as_str))
        .map_err(|e| input(format!("methods: {e}")))
}

/// IMU samples from `{column: array}` (the `imu` of a simulation or a capture), checked as
/// `imu.csv` is: every value finite, times increasing.
fn imu_of(imu: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<ImuSample>> {
    let Some(d) = imu.filter(|d| !d.is_none()) else {
        return Ok(Vec::new());
    };
    let col = |name: &str| -> PyResult<Vec<f64>> {
        d.get_item(name)
            .map_err(|_| input(format!("imu: no column '{name}'")))?
            .extract::<Vec<f64>>()
            .map_err(|_| input(format!("imu: column '{name}' is not a sequence of numbers")))
    };
    let names = egoradar_radar::IMU_CSV_HEADER.split(',');
    let cols: Vec<Vec<f64>> = names.clone().map(col).collect::<PyResult<_>>()?;
    let n = cols[0].len();
    let mut out = Vec::with_capacity(n);
    for (k, name) in names.enumerate() {
        if cols[k].len() != n {
            return Err(input(format!(
                "imu: column '{name}' has {} values, 't_s' has {n}",
                cols[k].len()
            )));
        }
        if let Some(i) = cols[k].iter().position(|v| !v.is_finite()) {
            return Err(input(format!(
                "imu: sample {i}: {name}: {} is not finite",
                cols[k][i]
            )));
        }
    }
    for i in 0..n {
        if i > 0 && !(cols[0][i] > cols[0][i - 1]) {
            return Err(input(format!(
                "imu: sample {i}: t_s: {} does not increase (previous {})",
                cols[0][i],
                cols[0][i - 1]
            )));
        }
        out.push(ImuSample {
            t_s: cols[0][i],
            accel_m_s2: [cols[1][i], cols[2][i], cols[3][i]],
            gyro_rad_s: [cols[4][i], cols[5][i], cols[6][i]],
        });
    }
    Ok(out)
}

/// One method's outcome on one frame.
struct Outcome {
    frame: u64,
    method: &'static str,
    result: Result<Estimate, NoEstimate>,
}

/// The CLI's per-frame loop (`egoradar estimate`), through the shared frame pipeline.
fn run(
    cfg: &RadarConfig,
    frames: &[AdcFrame],
    pipeline: &mut FramePipeline,
    imu: &[ImuSample],
    prior: Option<MotionPrior>,
) -> Vec<Outcome> {
    let mut out = Vec::new();
    for frame in frames {
        for m in pipeline.run(frame, cfg, imu, prior).methods {
            out.push(Outcome {
                frame: frame.index,
                method: m.method,
                result: m.result,
            });
        }
    }
    out
}

fn outcome_dict<'py>(py: Python<'py>, o: &Outcome) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("frame", o.frame)?;
    d.set_item("method", o.method)?;
    match &o.result {
        Ok(e) => {
            d.set_item("status", "ok")?;
            d.set_item("speed_m_s", e.speed_m_s)?;
            d.set_item("sigma_speed_m_s", e.sigma_speed_m_s)?;
            match e.velocity {
                Some(v) => {
                    d.set_item("velocity_m_s", (v.x_m_s, v.y_m_s, v.z_m_s))?;
                    let rows = PyList::empty(py);
                    for r in v.covariance_m2_s2 {
                        rows.append(r.to_vec())?;
                    }
                    d.set_item("covariance_m2_s2", rows)?;
                    d.set_item("vz_gradient", v.vz_gradient.map(|g| (g[0], g[1], g[2])))?;
                }
                None => {
                    d.set_item("velocity_m_s", py.None())?;
                    d.set_item("covariance_m2_s2", py.None())?;
                    d.set_item("vz_gradient", py.None())?;
                }
            }
            d.set_item("heading_rad", e.heading_rad)?;
            d.set_item("n_static", e.n_static)?;
        }
        Err(reason) => {
            d.set_item("status", reason.to_string())?;
            for k in [
                "speed_m_s",
                "sigma_speed_m_s",
                "velocity_m_s",
                "covariance_m2_s2",
                "vz_gradient",
                "heading_rad",
                "n_static",
            ] {
                d.set_item(k, py.None())?;
            }
        }
    }
    Ok(d)
}

/// Estimate the ego speed of every frame of `adc` (complex64 `[frame, loop, chirp, rx,
/// sample]`, or one frame) with each method, as `egoradar estimate` does on a capture: one
/// list entry per frame and method, `{"frame", "method", "status", "speed_m_s",
/// "sigma_speed_m_s", "velocity_m_s": (vx, vy, vz | None) | None, "covariance_m2_s2": 3×3 |
/// None, "vz_gradient": (dvx, dvy, dvz) per m/s of an unestimated v_z | None, "heading_rad",
/// "n_static"}`; `status` is `"ok"` or the reason there is no estimate.
/// Frames are numbered from `first_frame` (their times follow from it); `paper_segmentation`
/// gives `radartrack` the paper's single-frame segmentation. The GIL is released.
#[pyfunction]
#[pyo3(signature = (adc, cfg, methods=None, imu=None, heading_prior_deg=None, seed=0, cfar="doppler", first_frame=0, threads=None, axis_prior_deg=None, paper_segmentation=false))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn estimate<'py>(
    py: Python<'py>,
    adc: &Bound<'py, PyAny>,
    cfg: &PyRadarConfig,
    methods: Option<&Bound<'py, PyAny>>,
    imu: Option<&Bound<'py, PyAny>>,
    heading_prior_deg: Option<f64>,
    seed: u64,
    cfar: &str,
    first_frame: u64,
    threads: Option<usize>,
    axis_prior_deg: Option<f64>,
    paper_segmentation: bool,
) -> PyResult<Bound<'py, PyList>> {
    let c = &cfg.inner;
    let names = match methods {
        Some(m) if !m.is_none() => method_names(m)?,
        _ => METHOD_NAMES.to_vec(),
    };
    for (name, x) in [
        ("heading_prior_deg", heading_prior_deg),
        ("axis_prior_deg", axis_prior_deg),
    ] {
        if let Some(h) = x
            && !h.is_finite()
        {
            return Err(input(format!("{name}: {h} is not finite")));
        }
    }
    let prior = match (heading_prior_deg, axis_prior_deg) {
        (Some(_), Some(_)) => {
            return Err(input(
                "heading_prior_deg and axis_prior_deg: give one of them".to_string(),
            ));
        }
        (Some(h), None) => Some(MotionPrior::Heading(h.to_radians())),
        (None, Some(a)) => Some(MotionPrior::Axis(a.to_radians())),
        (None, None) => None,
    };
    let imu = imu_of(imu)?;
    let frames = frames_of(adc, FrameShape::from(c), first_frame, "adc")?;
    let ests: Vec<Box<dyn SpeedEstimator>> = names
        .iter()
        .map(|m| make_estimator_with(m, seed, MethodSettings { paper_segmentation }).map_err(input))
        .collect::<PyResult<_>>()?;
    let mut pipeline =
        FramePipeline::new(c, front_end(cfar)?, ests).map_err(|e| input(format!("cfg: {e}")))?;
    let pool = crate::pool(threads)?;
    let outcomes = py.detach(|| pool.install(|| run(c, &frames, &mut pipeline, &imu, prior)));
    let list = PyList::empty(py);
    for o in &outcomes {
        list.append(outcome_dict(py, o)?)?;
    }
    Ok(list)
}
