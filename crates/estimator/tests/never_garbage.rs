//! Property: every method's `estimate()` on arbitrary finite frames (random point scenes plus
//! noise, or raw random samples) never panics, never returns NaN, never says "ok" past v_max
//! or without a redundant point (dof ≥ 1); and the shared fit on arbitrary point sets likewise.

mod common;

use common::*;
use egoradar_estimator::{
    FitOptions, FrameInput, METHOD_NAMES, PointSigma, VelocityModel, fit_velocity, make_estimator,
};
use nalgebra::Vector3;
use proptest::prelude::*;

fn target() -> impl Strategy<Value = Target> {
    (
        0.4f64..8.0,
        -80f64..80.0,
        -30f64..30.0,
        -2f64..2.0,
        -2f64..2.0,
        1.0f64..300.0,
    )
        .prop_map(|(r, az, el, vx, vy, amp)| {
            let (a, e) = (az.to_radians(), el.to_radians());
            Target {
                p0: Vector3::new(r * a.sin() * e.cos(), r * a.cos() * e.cos(), r * e.sin()),
                v: Vector3::new(vx, vy, 0.0),
                amp,
                phase: r,
            }
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn methods_never_panic_nan_or_garbage(
        targets in prop::collection::vec(target(), 0..7),
        speed in 0.0f64..6.0,
        heading in -60f64..60.0,
        noise in prop_oneof![Just(0.0), 0.01f64..1e4],
        prior in prop_oneof![Just(None), (-1.0f64..1.0).prop_map(Some)],
        seed in 0u64..1000,
    ) {
        let cfg = small_cfg();
        let mut scene = Scene::moving(speed, heading, targets);
        scene.noise_power = noise;
        let frame = synth_frame(&cfg, &scene, 0, seed);
        let v_max = cfg.effective_wavelength_m() / (4.0 * cfg.loop_period_s());
        for m in METHOD_NAMES {
            let mut est = make_estimator(m, seed).unwrap();
            let input = FrameInput::new(&frame, &cfg).with_heading_prior(prior);
            if let Ok(e) = est.estimate(&input) {
                prop_assert!(e.speed_m_s.is_finite() && e.speed_m_s >= 0.0, "{}: {:?}", m, e);
                prop_assert!(e.sigma_speed_m_s.is_finite() && e.sigma_speed_m_s >= 0.0, "{}", m);
                let vel = e.velocity.expect("every method gives a velocity");
                let all = vel.vector_m_s().into_iter().chain(vel.covariance_m2_s2.into_iter().flatten());
                prop_assert!(all.into_iter().all(f64::is_finite), "{}: {:?}", m, vel);
                if *m != "imu" {
                    prop_assert!(e.speed_m_s <= v_max, "{}: {} > v_max {}", m, e.speed_m_s, v_max);
                    let used = prior.filter(|_| est.uses_motion_prior());
                    let unknowns = e.velocity_model(used).unknowns();
                    prop_assert!(e.n_static > unknowns, "{}: {} points for {} unknowns", m, e.n_static, unknowns);
                }
            }
        }
    }

    #[test]
    fn fit_never_panics_and_ok_has_dof(
        pts in prop::collection::vec(
            (-1.5f64..1.5, -0.6f64..0.6, -5.0f64..5.0, 1e-9f64..1.0, 0.0f64..0.1, prop_oneof![Just(f64::INFINITY), 0.0f64..0.1]),
            0..8),
        model in prop_oneof![Just(VelocityModel::Planar), Just(VelocityModel::Full), (-3.0f64..3.0).prop_map(VelocityModel::KnownHeading)],
        weighted in any::<bool>(),
    ) {
        let p: Vec<PointSigma> = pts.iter().map(|&(az, el, vr, s, sux, suz)| PointSigma {
            direction: [az.sin() * el.cos(), az.cos() * el.cos(), el.sin()],
            radial_velocity_m_s: vr,
            sigma_vr_m_s: s,
            sigma_ux: sux,
            sigma_uz: suz,
        }).collect();
        let opts = FitOptions { weighted, huber_k: weighted.then_some(1.345), ..FitOptions::default() };
        if let Ok(f) = fit_velocity(&p, model, &opts) {
            prop_assert!(f.dof >= 1 && p.len() > model.unknowns() && p.len() >= f.dof + model.unknowns());
            prop_assert!(f.velocity_m_s.iter().chain(f.param_cov.iter()).all(|x| x.is_finite()));
            let v = f.velocity();
            prop_assert!(v.sigma_speed_m_s().is_finite());
        }
    }
}
