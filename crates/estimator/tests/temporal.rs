//! The temporal segmentation (`docs/PHYSICS.md` §5): what it recovers that one frame cannot,
//! and what it refuses because no radar point can tell.

mod common;

use common::*;
use egoradar_estimator::{
    FrameInput, FrontEnd, FrontEndConfig, MethodSettings, MotionPrior, NoEstimate,
    frame_mid_time_s, make_estimator, make_estimator_with,
};
use nalgebra::Vector3;

/// A mover at `p0` (m, radar frame at t = 0) with ground velocity `v` (m/s).
fn mover(p0: [f64; 3], v: [f64; 3]) -> Target {
    Target {
        p0: Vector3::from(p0),
        v: Vector3::from(v),
        amp: 100.0,
        phase: 0.7,
    }
}

/// Run `methods` over `frames` frames of `scene`; per method the outcome of every frame.
fn run(
    scene: &Scene,
    frames: u64,
    prior: Option<MotionPrior>,
    methods: &[(&str, MethodSettings)],
) -> Vec<Vec<Result<f64, NoEstimate>>> {
    run_frames(scene, &(0..frames).collect::<Vec<_>>(), prior, methods)
}

/// [`run`] over the frame indices `frames`, in that order.
fn run_frames(
    scene: &Scene,
    frames: &[u64],
    prior: Option<MotionPrior>,
    methods: &[(&str, MethodSettings)],
) -> Vec<Vec<Result<f64, NoEstimate>>> {
    let cfg = paper_cfg();
    let mut fe = FrontEnd::new(&cfg, FrontEndConfig::default()).unwrap();
    let mut est: Vec<_> = methods
        .iter()
        .map(|(m, s)| make_estimator_with(m, 7, *s).unwrap())
        .collect();
    let mut out = vec![Vec::new(); methods.len()];
    for &f in frames {
        let frame = synth_frame(&cfg, scene, f, 0);
        let prod = fe.process(&frame).unwrap();
        let input = FrameInput::new(&frame, &cfg)
            .with_front_end(&prod)
            .with_motion_prior(prior);
        assert!((input.t_s - frame_mid_time_s(&cfg, f)).abs() < 1e-12);
        for (k, e) in est.iter_mut().enumerate() {
            out[k].push(e.estimate(&input).map(|e| e.speed_m_s));
        }
    }
    out
}

/// Two corners and two robot cars crossing at 0.4 and 0.3 m/s: four points, no three of which
/// agree on one velocity, so one frame has no redundant consistent set.
fn two_static_two_movers() -> Scene {
    Scene::moving(
        0.25,
        0.0,
        vec![
            Target::static_at(4.5, -25.0, 100.0),
            Target::static_at(5.5, 20.0, 100.0),
            mover([1.5, 3.5, 0.0], [-0.4, 0.0, 0.0]),
            mover([-1.8, 6.5, 0.0], [0.3, -0.1, 0.0]),
        ],
    )
}

#[test]
fn two_static_points_among_two_movers_are_found_once_their_drift_confirms_them() {
    let scene = two_static_two_movers();
    let plain = MethodSettings::default();
    let paper = MethodSettings {
        paper_segmentation: true,
    };
    let out = run(
        &scene,
        10,
        None,
        &[
            ("doppler-interp", plain),
            ("radartrack", plain),
            ("radartrack", paper),
        ],
    );
    let truth = truth_speed(&scene);
    for (name, rows) in [("doppler-interp", &out[0]), ("radartrack", &out[1])] {
        // The window is 0.25 s at least before a two-point set counts as redundant.
        for (f, r) in rows.iter().enumerate().skip(4) {
            let s = r
                .as_ref()
                .unwrap_or_else(|e| panic!("{name}, frame {f}: {e}"));
            assert!(
                (s - truth).abs() < 5e-3,
                "{name}, frame {f}: {s} vs {truth}"
            );
        }
        // Before that the pair is exactly determined and refused, never guessed.
        assert!(rows[0].is_err(), "{name}, frame 0: {:?}", rows[0]);
    }
    // The paper's single-frame segmentation finds no redundant set in any frame.
    for (f, r) in out[2].iter().enumerate() {
        assert!(r.is_err(), "paper segmentation, frame {f}: {r:?}");
    }
}

#[test]
fn a_gap_in_the_capture_starts_the_history_afresh() {
    // The two-static-points scene, frames 0–5, then a 3.5 s gap, then frames 40–47: the frames
    // before the gap confirm nothing after it (their displacement model does not span a gap),
    // so the exactly determined pair waits for 0.25 s of new history again.
    let scene = two_static_two_movers();
    let frames: Vec<u64> = (0..6).chain(40..48).collect();
    let out = run_frames(
        &scene,
        &frames,
        None,
        &[("doppler-interp", MethodSettings::default())],
    );
    let truth = truth_speed(&scene);
    let r: Vec<_> = frames.iter().zip(&out[0]).collect();
    assert!(r[4].1.is_ok() && r[5].1.is_ok(), "before the gap: {r:?}");
    assert!(
        r[6].1.is_err() && r[7].1.is_err(),
        "just after the gap: {r:?}"
    );
    for (f, x) in &r[10..] {
        let s = x.as_ref().unwrap_or_else(|e| panic!("frame {f}: {e}"));
        assert!((s - truth).abs() < 5e-3, "frame {f}: {s}");
    }
}

#[test]
fn one_static_point_along_an_axis_prior_is_confirmed_and_crossing_movers_are_not() {
    // stress_movers_outnumber's shape: one corner, three movers crossing the view. Along the
    // UGV's axis one static point fixes the speed; the history makes it redundant.
    let scene = Scene::moving(
        0.25,
        0.0,
        vec![
            Target::static_at(5.0, 4.0, 100.0),
            mover([1.5, 3.5, 0.0], [-0.35, 0.02, 0.0]),
            mover([-1.5, 6.0, 0.0], [0.3, 0.05, 0.0]),
            mover([-1.2, 4.5, 0.0], [0.9, -0.2, 0.0]),
        ],
    );
    let out = run(
        &scene,
        10,
        Some(MotionPrior::Axis(0.0)),
        &[("doppler-interp", MethodSettings::default())],
    );
    let truth = truth_speed(&scene);
    let mut ok = 0;
    for (f, r) in out[0].iter().enumerate() {
        match r {
            Ok(s) => {
                assert!((s - truth).abs() < 5e-3, "frame {f}: {s} vs {truth}");
                ok += 1;
            }
            Err(e) => assert!(f < 4, "frame {f}: {e}"),
        }
    }
    assert!(ok >= 6, "{ok} of 10 frames");
}

#[test]
fn a_mover_on_the_axis_against_one_static_point_is_ambiguous_not_guessed() {
    // refl_1static_1dynamic's shape: a car coming head-on along the radar's line of travel is,
    // in the radar frame, a static point at another ego speed — and stays one frame after
    // frame. Against a single corner no point can say which is the world.
    let scene = Scene::moving(
        0.25,
        0.0,
        vec![
            Target::static_at(5.0, -6.0, 100.0),
            mover([0.6, 6.0, 0.0], [0.0, -0.3, 0.0]),
        ],
    );
    let out = run(
        &scene,
        10,
        Some(MotionPrior::Axis(0.0)),
        &[("doppler-interp", MethodSettings::default())],
    );
    for (f, r) in out[0].iter().enumerate() {
        assert!(r.is_err(), "frame {f}: {r:?}");
    }
    assert!(
        out[0]
            .iter()
            .skip(4)
            .all(|r| matches!(r, Err(NoEstimate::Ambiguous { .. }))),
        "{:?}",
        out[0]
    );
    // And the factory without settings is the temporal segmentation too.
    let _ = make_estimator("radartrack", 1).unwrap();
}

/// An extended static object: two scatterers of similar strength at one range, `width_m` apart
/// across the line of sight at azimuth `az_deg` — one range–Doppler cell, whose detected
/// azimuth hops between the two as their path difference turns their relative phase.
fn glinting_object(range_m: f64, az_deg: f64, width_m: f64, amp: f64) -> [Target; 2] {
    let half = (0.5 * width_m / range_m).to_degrees();
    let mut a = Target::static_at(range_m, az_deg - half, amp);
    let mut b = Target::static_at(range_m, az_deg + half, 0.8 * amp);
    a.phase = 0.1;
    b.phase = 2.0;
    [a, b]
}

#[test]
fn glinting_static_objects_keep_the_track_where_the_confirmation_cannot_follow_them() {
    // Three pieces of furniture 0.5 m wide (a chair's seat, a cabinet's face) at 4–6 m, and a
    // car driving away beyond them, far off the static Doppler line. Each object's detection hops across it by
    // up to its width between frames — beyond the confirmation's position gate at these SNRs,
    // so few frames confirm three objects. The winning hypothesis continues the last frame's
    // velocity and no other group of points agrees on another, so the track goes on.
    let mut targets: Vec<Target> = [(4.2, -28.0), (5.0, 12.0), (5.8, 35.0)]
        .iter()
        .flat_map(|&(r, az)| glinting_object(r, az, 0.5, 100.0))
        .collect();
    targets.push(mover([0.5, 7.5, 0.0], [0.6, 0.5, 0.0]));
    let scene = Scene::moving(0.3, 0.0, targets);
    let out = run(
        &scene,
        20,
        None,
        &[
            ("doppler-argmax", MethodSettings::default()),
            ("radartrack", MethodSettings::default()),
        ],
    );
    let truth = truth_speed(&scene);
    // doppler-argmax is quantised to the Doppler bin (0.04 m/s here): within half a bin.
    for (rows, name, tol) in [
        (&out[0], "doppler-argmax", 0.02),
        (&out[1], "radartrack", 5e-3),
    ] {
        let mut ok = 0;
        for (f, r) in rows.iter().enumerate() {
            if let Ok(s) = r {
                assert!((s - truth).abs() < tol, "{name}, frame {f}: {s} vs {truth}");
                ok += 1;
            }
        }
        assert!(ok >= 18, "{name}: {ok} of 20 frames: {rows:?}");
    }
}
