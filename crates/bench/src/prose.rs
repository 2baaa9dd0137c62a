//! The fixed prose of `report.md`: how errors are counted, the paper cited, what each method
//! is (in particular how the `imu` baseline is initialised), and which figures were written.
//! Paper prose appears only when the run has scenes of the paper's categories.

use crate::findings::MIN_COVERAGE;
use crate::results::ResultRow;

/// The paper the bench reproduces, as cited in the report.
pub(crate) const PAPER: &str = "A. Sen, S. Chakraborty, S. Tripathy and S. Chakraborty, \
\"RadarTrack: Enhancing Ego-Vehicle Speed Estimation with Single-chip mmWave Radar\", \
arXiv:2504.14495, 2025";

/// The scene categories of the paper's experiments (`speed`, `platform`, `reflectors`).
pub(crate) const PAPER_CATEGORIES: [&str; 3] = ["speed", "platform", "reflectors"];

/// True when some row belongs to one of the paper's experiment categories.
pub(crate) fn has_paper_scenes(rows: &[ResultRow]) -> bool {
    rows.iter()
        .any(|r| PAPER_CATEGORIES.contains(&r.category.as_str()))
}

/// The paragraph under the run line: what an error is, how to read RMSE/CRB at this run's
/// bounds and SNRs (measured from `rows`), and (for the paper's scenes) the paper.
pub(crate) fn intro(paper: bool, rows: &[ResultRow]) -> String {
    let mut s = String::from(
        "Errors are |estimated speed − truth speed|, truth being the frame-mean 3-D velocity of the radar's array \
         reference point (\"What is estimated\" below), over the frames \
         with an estimate (`estimated` counts them; a method with fewer frames is not comparable on MAE alone). \
         RMSE/CRB divides the RMSE by the RMS of the per-frame Cramér–Rao bound.",
    );
    s.push_str(&bound_reading(rows));
    if paper {
        s.push_str(&format!(
            " The paper's figures are RadarTrack on real hardware ({PAPER}); ours are simulated, so they compare \
             the method, not the hardware. `docs/PHYSICS.md` lists the paper's errors we correct."
        ));
    }
    s.push_str("\n\n");
    s
}

/// How to read RMSE/CRB in this run: the median per-frame speed bound and the median detection
/// SNR over the estimated frames, and what a ratio far above 1 means (the bound holds thermal
/// noise only: `docs/CRB.md`). Empty when no row has a bound.
fn bound_reading(rows: &[ResultRow]) -> String {
    let ok: Vec<&ResultRow> = rows.iter().filter(|r| r.status.is_ok()).collect();
    let mut crb: Vec<f64> = ok
        .iter()
        .filter_map(|r| r.crb_speed_m_s)
        .filter(|c| c.is_finite() && *c > 0.0)
        .collect();
    if crb.is_empty() {
        return String::new();
    }
    let mut snr: Vec<f64> = ok
        .iter()
        .filter_map(|r| r.snr_db)
        .filter(|x| x.is_finite())
        .collect();
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let c = median(&mut crb);
    let snr_text = if snr.is_empty() {
        String::new()
    } else {
        format!(
            " at a median detection SNR of {:.0} dB (after range, Doppler and channel integration)",
            median(&mut snr)
        )
    };
    format!(
        " In this run the median per-frame bound is {:.2} µm/s{snr_text}. The bound holds thermal noise only, so a \
         ratio far above 1 says a method's error here is not noise but bias and model error (Doppler-bin \
         quantisation, interpolation bias, motion within the frame, a planar model of 3-D motion) — see the \
         \"biased\" column of the calibration section; the bound itself is tested where noise dominates (clean \
         scenes at 0–20 dB per-chirp SNR: `docs/CRB.md`).",
        c * 1e6
    )
}

/// One line per method run: what it is. `imu` says how it is initialised.
pub(crate) fn methods_section(methods: &[String]) -> String {
    let mut out = String::from("## Methods\n\n");
    for m in methods {
        let what = match m.as_str() {
            "radartrack" => {
                "the paper's phase method (segmentation, heading, phase unwrapping, kinematic quartic, mode) with its published errors corrected; 3-D where the static points' elevations observe v_z (from their Doppler), planar otherwise"
            }
            "doppler-lsq" => {
                "ours: per static point the ML slow-time frequency after beamforming the 12 virtual channels, then a robust least-squares velocity fit"
            }
            "doppler-argmax" => {
                "the paper's Doppler baseline done right: integer Doppler bin × the effective-wavelength bin width, cos θ corrected"
            }
            "doppler-interp" => "sub-bin Doppler (Quinn's second estimator) with the same fit",
            "kellner" => {
                "RANSAC + least squares of the radial velocities of static points (Kellner et al. 2013, REVE defaults), seeded"
            }
            "imu" => {
                "strap-down integration of the co-located IMU, initialised in motion as a user would: over the first 0.5 s (≥ 3 fixes) \
                      the velocity fixes of `doppler-lsq` (else `doppler-interp`, else `kellner`) give the initial velocity and, by least squares against the \
                      gyro-rotated specific-force integral, the gravity direction — no rest needed. After that window it never uses the \
                      radar again, so its error is inertial drift (tilt g·δ·t, accelerometer bias b·t, gyro bias ½·g·b·t²); frames in the \
                      window have no estimate (status `imu aligning`), which lowers its coverage"
            }
            "radar-inertial" => {
                "a Kalman filter over the IMU (every sample: gyro-rotated velocity, gravity in body axes, accelerometer bias, \
                      height) updated with each frame's `doppler-lsq` (else `doppler-interp`, else `kellner`; taken planar) velocity as the frame mean it is; \
                      v_z, which a planar fix does not see, comes from the IMU and a height-hold prior (the frame-mean height since the \
                      start is 0 ± 0.1 m), and a frame without a fix is the prediction. It starts once 0.2 s of IMU record and a fix are \
                      in (status `imu aligning` before)"
            }
            "phase-track" => {
                "each static point's carrier phase tracked from frame to frame (bridged across the gap between frames by the \
                      predicted phase, only where its σ is below π/8), so its line-of-sight displacement is known to micrometres; \
                      the estimate is the mean velocity over the last 2 s (not the frame mean: on a vibrating platform it differs \
                      from it by the vibration), from each track's displacement over that window; a track whose phase jumps or \
                      cannot be bridged loses lock (status `phase lock`) and a new one starts"
            }
            _ => "an external estimator (run on the truthless capture)",
        };
        out.push_str(&format!("- `{m}`: {what}.\n"));
    }
    if methods.iter().any(|m| {
        [
            "radartrack",
            "doppler-argmax",
            "doppler-interp",
            "doppler-lsq",
        ]
        .contains(&m.as_str())
    }) {
        out.push_str(
            "\nStatic points: `radartrack`, `doppler-argmax`, `doppler-interp` and `doppler-lsq` label them with the temporal \
             segmentation — hypotheses from every minimal subset, inliers counted once per object, and a static point confirmed \
             only where its position in the frames of the last 0.5 s moved as the ego motion predicts (docs/PHYSICS.md §5). \
             Exactly as many confirmed objects as unknowns is accepted, the history being the redundant check; where glint \
             leaves too few confirmed, a track continues only within the last accepted velocity's gate and with no rival \
             group. Two disjoint groups with the same support, or in the first 0.25 s two overlapping ones, are reported \
             `ambiguous`, never guessed. With `--paper-segmentation` (stated above when \
             used) `radartrack` segments each frame alone, as the paper does.\n",
        );
    }
    out.push_str(&format!(
        "\nFindings: a method *wins* a group only when it estimates ≥ {:.0} % of the group's frames and its MAE lead over every \
         other such method lies beyond the 95 % confidence interval of the paired MAE difference (percentile bootstrap over the \
         frames both estimated, 2000 resamples, seeded); otherwise the finding says *tie* or *no method covers this group*, with \
         the numbers.\n\n",
        100.0 * MIN_COVERAGE
    ));
    out
}

/// The figures section, listing the files that were written (names relative to the folder).
pub(crate) fn figures_section(bars: &[&str], scenes: usize) -> String {
    let mut out = String::from("## Figures\n\n");
    out.push_str("- `error_boxplot.svg|png`: |error| per method over the frames it estimated (box: quartiles, line: median, whiskers: 5th–95th percentile).\n");
    for b in bars {
        out.push_str(&format!(
            "- `{b}.svg|png`: MAE by group (pale bars: < {:.0} % of frames estimated).\n",
            100.0 * MIN_COVERAGE
        ));
    }
    if scenes > 0 {
        out.push_str("- `timeseries_<scene>.svg|png`: estimate vs truth per scene (gaps: frames without an estimate).\n");
    }
    out
}
