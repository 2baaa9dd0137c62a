//! `phase-track` on the paper's sub-Doppler run (`speed_ugv_0p015`: a UGV at 15 mm/s, 0.3 of a
//! Doppler bin, the ideal world): its velocity over a 2 s window must be at most half as far
//! from the truth as `doppler-interp`'s over the same window, and each tracked point's
//! line-of-sight displacement within 0.1 % (+ 0.1 mm) of the geometry's.

mod common;

use egoradar_estimator::Estimate;
use egoradar_radar::{AdcFrame, FrameShape};

#[test]
fn phase_track_beats_doppler_interp_twice_over_2_s_and_its_odometry_holds() {
    let common::SceneRig {
        seed,
        world,
        cfg,
        synth,
        mut pipe,
    } = common::rig("speed_ugv_0p015", &["phase-track", "doppler-interp"]);
    let frames = world.num_frames();
    let mut frame = AdcFrame::zeros(0, FrameShape::from(&cfg));
    let mut pt: Vec<Option<Estimate>> = Vec::new();
    let mut di: Vec<Option<f64>> = Vec::new();
    for f in 0..frames {
        frame.index = f;
        synth.synthesize_frame(f, &world, seed, &mut frame).unwrap();
        let out = pipe.run(&frame, &cfg, &[], None);
        pt.push(out.methods[0].result.clone().ok());
        di.push(out.methods[1].result.as_ref().ok().map(|e| e.speed_m_s));
    }
    let statics: Vec<_> = world
        .scatterer_states(0.0)
        .into_iter()
        .filter(|s| s.is_static)
        .collect();
    let range_to = |t: f64, q: &nalgebra::Vector3<f64>| (q - world.truth_at(t).position_m).norm();

    // Over 2 s (20 frame periods): phase-track's window mean against the truth's mean velocity
    // between the window's ends; doppler-interp's mean of its 20 frames against the mean of
    // their frame-mean truths.
    let (mut err_pt, mut err_di) = (Vec::new(), Vec::new());
    for (k, e) in pt.iter().enumerate().skip(20) {
        let Some(e) = e else { continue };
        let l = e.diagnostics.los_tracks.first().unwrap();
        let (t1, t0) = (l.at_s, l.at_s - 2.0);
        let truth_pt = (world.truth_at(t1).position_m - world.truth_at(t0).position_m).norm() / 2.0;
        err_pt.push((e.speed_m_s - truth_pt).abs());
        let win: Vec<usize> = (k - 19..=k).filter(|&j| di[j].is_some()).collect();
        assert_eq!(win.len(), 20, "doppler-interp misses frames");
        let mean_di = win.iter().map(|&j| di[j].unwrap()).sum::<f64>() / 20.0;
        let truth_di = win
            .iter()
            .map(|&j| world.frame_velocity(j as u64).speed_m_s())
            .sum::<f64>()
            / 20.0;
        err_di.push((mean_di - truth_di).abs());
    }
    assert!(err_pt.len() >= 8, "{} windows", err_pt.len());
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (m_pt, m_di) = (mean(&err_pt), mean(&err_di));
    eprintln!(
        "2 s window: phase-track {:.2} µm/s, doppler-interp {:.2} µm/s",
        m_pt * 1e6,
        m_di * 1e6
    );
    assert!(
        m_pt <= 0.5 * m_di,
        "phase-track {m_pt} m/s, doppler-interp {m_di} m/s"
    );

    // Odometry: every track of the last frame, against the range change to its scatterer.
    let last = pt
        .last()
        .unwrap()
        .as_ref()
        .expect("the last frame estimates");
    assert!(!last.diagnostics.los_tracks.is_empty());
    for l in &last.diagnostics.los_tracks {
        let q = statics
            .iter()
            .map(|s| s.position_m)
            .min_by(|a, b| {
                (range_to(l.at_s, a) - l.range_m)
                    .abs()
                    .total_cmp(&(range_to(l.at_s, b) - l.range_m).abs())
            })
            .unwrap();
        let truth = range_to(l.at_s, &q) - range_to(l.since_s, &q);
        eprintln!(
            "track {} over {:.1} s: {:.4} mm, truth {:.4} mm",
            l.id,
            l.at_s - l.since_s,
            l.displacement_m * 1e3,
            truth * 1e3
        );
        assert!(
            (l.displacement_m - truth).abs() <= 1e-3 * truth.abs() + 1e-4,
            "{l:?}: truth {truth} m"
        );
    }
}
