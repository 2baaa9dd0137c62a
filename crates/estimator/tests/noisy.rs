//! Noisy closed loop: `doppler-lsq` against the Cramér–Rao bound at 20 dB per-chirp SNR.
//!
//! Smaller configuration with the paper's physics (64 loops, 128 samples; see
//! `common::small_cfg`) so 200 frames run in about a second. Per-chirp SNR is the matched-filter
//! SNR of one chirp on one channel, `ρ = N·A²/σ²`; the bound uses that true ρ, all 12 channels
//! coherent, N = 64 loops, the true directions at the frame's middle and their direction-cosine
//! bounds (2-D velocity unknown). That is the full-data bound (rectangular matched filter at the
//! exact range): the front end's Hann range window costs 1.76 dB of it, so RMSE/CRB ≥ 1.22 here
//! (`docs/CRB.md`, "What it bounds").

mod common;

use common::*;
use egoradar_estimator::{ArrayLayout, FrameInput, frame_mid_time_s, make_estimator};
use egoradar_estimator::{
    PointSigma, VelocityModel, direction_cosine_crb, radial_velocity_crb_m_s, speed_crb_m_s,
};

#[test]
fn doppler_lsq_rmse_within_twice_the_crb_at_20_db() {
    let cfg = small_cfg();
    let amp = 50.0;
    let targets = vec![
        Target::static_at(2.0, -20.0, amp),
        Target::static_at(3.0, 0.0, amp),
        Target::static_at(4.0, 25.0, amp),
    ];
    let mut scene = Scene::moving(0.2, 0.0, targets.clone());
    scene.noise_power = 0.0;
    let clean = synth_frame(&cfg, &scene, 0, 0);
    let noise = noise_for_chirp_snr(&cfg, amp, 20.0);
    let truth = truth_speed(&scene);
    // The bound.
    let t_mid = frame_mid_time_s(&cfg, 0);
    let pr = scene.radar_p0 + scene.radar_v * t_mid;
    let sig = radial_velocity_crb_m_s(
        100.0,
        cfg.num_loops(),
        12,
        cfg.effective_wavelength_m(),
        cfg.loop_period_s(),
    );
    let layout = ArrayLayout::new(&cfg, &egoradar_radar::ArrayGeometry::iwr1843boost());
    let (sux, suz) = direction_cosine_crb(100.0, cfg.num_loops(), &layout);
    let pts: Vec<PointSigma> = targets
        .iter()
        .map(|t| {
            let u = (t.p0 - pr).normalize();
            PointSigma {
                direction: [u.x, u.y, u.z],
                radial_velocity_m_s: 0.0,
                sigma_vr_m_s: sig,
                sigma_ux: sux,
                sigma_uz: suz,
            }
        })
        .collect();
    let v = [scene.radar_v.x, scene.radar_v.y, scene.radar_v.z];
    let crb = speed_crb_m_s(&pts, v, VelocityModel::Planar).unwrap();
    let mut est = make_estimator("doppler-lsq", 1).unwrap();
    let mut se = 0.0;
    let n = 200;
    for seed in 0..n {
        let mut f = clean.clone();
        add_noise(&mut f, noise, 1000 + seed);
        let e = est
            .estimate(&FrameInput::new(&f, &cfg))
            .unwrap_or_else(|e| panic!("frame {seed}: {e}"));
        se += (e.speed_m_s - truth).powi(2);
    }
    let rmse = (se / n as f64).sqrt();
    let ratio = rmse / crb;
    eprintln!("doppler-lsq 20 dB: RMSE {rmse:.3e} m/s, CRB {crb:.3e} m/s, ratio {ratio:.2}");
    assert!(
        ratio <= 2.0,
        "RMSE/CRB = {ratio:.2} (RMSE {rmse:.3e}, CRB {crb:.3e})"
    );
    // Below 1 would mean a wrong bound (the window loss puts the floor near 1.22).
    assert!(ratio >= 1.0, "RMSE/CRB = {ratio:.2} is implausibly low");
}
