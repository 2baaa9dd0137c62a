//! The IF high-pass in synthesised data: a tone at the corner of two equal one-pole sections
//! comes out −3.01 dB per section.

mod common;
use common::*;
use egoradar_signal::IfHighPass;
use egoradar_signal::{PointTarget, SignalSettings};
use nalgebra::Vector3;

fn tail_amplitude(x: &[egoradar_radar::Complex32]) -> f64 {
    let t = &x[64..];
    t.iter().map(|v| v.norm() as f64).sum::<f64>() / t.len() as f64
}

#[test]
fn tone_at_the_corner_is_minus_3_db_per_section() {
    // hpfCornerFreq1 = 2 (350 kHz), hpfCornerFreq2 = 0 (350 kHz): profileCfg arguments 11
    // and 12; one loop for a small frame.
    let cfg = cfg_with(&paper_cfg_loops(1), "profileCfg", &[(11, "2"), (12, "0")]);
    assert_eq!(
        (
            cfg.profiles()[0].hpf_corner1_code,
            cfg.profiles()[0].hpf_corner2_code
        ),
        (2, 0)
    );
    let fc = 350e3;
    // Beat frequency S·2R/c = fc ⇒ R = fc·c/(2S).
    let r = fc * egoradar_radar::SPEED_OF_LIGHT_M_S / (2.0 * cfg.slope_hz_per_s());
    let tg = vec![PointTarget::at_range_angles(r, 0.0, 0.0, 1.0)];
    let off = frame(
        &cfg,
        &SignalSettings::noiseless(),
        Vector3::zeros(),
        tg.clone(),
        1,
    );
    let on_s = SignalSettings {
        hpf: true,
        ..SignalSettings::noiseless()
    };
    let on = frame(&cfg, &on_s, Vector3::zeros(), tg, 1);
    let db =
        20.0 * (tail_amplitude(on.chirp(0, 0, 0)) / tail_amplitude(off.chirp(0, 0, 0))).log10();
    eprintln!("two 350 kHz sections at 350 kHz: {db:.4} dB");
    assert!((db + 2.0 * 3.0103).abs() < 0.02, "{db}");
}

#[test]
fn paper_profile_attenuation_matches_filter_response() {
    let cfg = paper_cfg_loops(1);
    let h = IfHighPass::new(175e3, 350e3, cfg.sample_rate_hz());
    for r in [0.5, 1.0, 2.0] {
        let fb = cfg.slope_hz_per_s() * 2.0 * r / egoradar_radar::SPEED_OF_LIGHT_M_S;
        let tg = vec![PointTarget::at_range_angles(r, 0.0, 0.0, 1.0)];
        let off = frame(
            &cfg,
            &SignalSettings::noiseless(),
            Vector3::zeros(),
            tg.clone(),
            1,
        );
        let on_s = SignalSettings {
            hpf: true,
            ..SignalSettings::noiseless()
        };
        let on = frame(&cfg, &on_s, Vector3::zeros(), tg, 1);
        let ratio = tail_amplitude(on.chirp(0, 0, 0)) / tail_amplitude(off.chirp(0, 0, 0));
        let expect = h.magnitude(fb, cfg.sample_rate_hz());
        assert!(
            (ratio / expect - 1.0).abs() < 2e-3,
            "R {r}: {ratio} vs {expect}"
        );
    }
}
