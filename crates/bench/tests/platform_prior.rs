//! `--prior platform`: what a UGV's user knows (its wheel axis at the mount's yaw) and nothing
//! for other platforms; with it a scene of two static corners and a crossing car, which has no
//! redundant point for a planar fit, is estimated — and a reversing UGV is not refused.

use egoradar_bench::{RunOptions, embedded_suite, load_scene, platform_prior, run_scene};
use egoradar_estimator::{CfarParams, FrontEndConfig, MotionPrior};

fn entry(name: &str) -> egoradar_bench::SuiteEntry {
    embedded_suite()
        .into_iter()
        .find(|e| e.name == name)
        .unwrap()
}

#[test]
fn a_ugv_gets_its_mount_axis_and_other_platforms_nothing() {
    let oblique = load_scene(&entry("platform_ugv_oblique_30deg")).unwrap();
    match platform_prior(&oblique) {
        Some(MotionPrior::Axis(a)) => assert!((a - 30f64.to_radians()).abs() < 1e-12),
        other => panic!("{other:?}"),
    }
    for s in ["platform_uav_0p21", "platform_handheld_0p35"] {
        assert_eq!(platform_prior(&load_scene(&entry(s)).unwrap()), None, "{s}");
    }
}

/// (frames, frames estimated, MAE m/s) of `method` on embedded scene `name`, with the
/// cell-averaging detector (`--cfar ca`), with which a frame of `refl_2static_1dynamic` holds
/// two static points. (With the default detector the paper's single-frame segmentation finds
/// 3–5 "static" points per frame there and estimates 29 of 30 frames at 55 mm/s MAE, up to
/// 75 mm/s off: measured, `egoradar bench --paper-segmentation`; the temporal one uses 2.)
fn run(name: &str, method: &str, prior: bool) -> (usize, usize, f64) {
    run_with(name, method, prior, false)
}

fn run_with(name: &str, method: &str, prior: bool, paper: bool) -> (usize, usize, f64) {
    let opts = RunOptions {
        methods: vec![method.into()],
        platform_prior: prior,
        paper_segmentation: paper,
        front_end: FrontEndConfig {
            cfar: CfarParams::named("ca").unwrap(),
            ..FrontEndConfig::default()
        },
        ..Default::default()
    };
    let r = run_scene(&entry(name), &opts, &|_| {}).unwrap();
    let errs: Vec<f64> = r
        .rows
        .iter()
        .filter_map(|r| r.estimand_abs_error_m_s())
        .collect();
    let mae = errs.iter().sum::<f64>() / errs.len().max(1) as f64;
    (r.rows.len(), errs.len(), mae)
}

#[test]
fn the_axis_prior_estimates_two_static_points_among_a_mover_and_a_reversing_ugv() {
    // Without the prior, one frame of two static points is underdetermined (2 for 2
    // unknowns): the paper's single-frame segmentation estimates (almost) nothing; the
    // temporal one waits until their drift confirms them (0.25 s), then estimates.
    let (n, k, _) = run_with("refl_2static_1dynamic", "radartrack", false, true);
    assert!(k <= 1, "{k}/{n}");
    let (n, k, mae) = run("refl_2static_1dynamic", "doppler-interp", false);
    assert!(
        k + 3 >= n && k < n && mae < 5e-3,
        "{k}/{n} frames, MAE {mae}"
    );
    // With it the pair is redundant from the first frame.
    let (n, k, mae) = run("refl_2static_1dynamic", "doppler-interp", true);
    assert!(k == n && mae < 5e-3, "{k}/{n} frames, MAE {mae}");
    // Reversing along the axis is motion, not a contradiction of the prior.
    let (n, k, mae) = run("stress_reverse", "doppler-lsq", true);
    assert!(k == n && mae < 5e-3, "{k}/{n} frames, MAE {mae}");
}

/// A method that ignores priors (`kellner`, REVE) gives the same rows with `--prior platform`
/// as without, its Cramér–Rao bound included: the bound is that of the model it estimated
/// under, not the prior's. A method that uses the prior (`doppler-lsq`) gets the prior's
/// bound, one unknown fewer, so a tighter one.
#[test]
fn a_method_that_ignores_the_prior_keeps_its_own_bound() {
    let rows = |method: &str, prior: bool| {
        let opts = RunOptions {
            methods: vec![method.into()],
            platform_prior: prior,
            max_frames: Some(6),
            ..Default::default()
        };
        run_scene(&entry("refl_3static"), &opts, &|_| {})
            .unwrap()
            .rows
    };
    let (without, with) = (rows("kellner", false), rows("kellner", true));
    assert_eq!(without, with);
    assert!(with.iter().filter(|r| r.crb_speed_m_s.is_some()).count() >= 4);
    let (without, with) = (rows("doppler-lsq", false), rows("doppler-lsq", true));
    let tighter = without
        .iter()
        .zip(&with)
        .filter(|(a, b)| matches!((a.crb_speed_m_s, b.crb_speed_m_s), (Some(x), Some(y)) if y < x))
        .count();
    assert!(tighter >= 4, "{tighter} of {} frames", with.len());
}
