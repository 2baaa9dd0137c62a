//! Thermal-noise calibration and ADC clipping.

mod common;
use common::*;
use egoradar_radar::{AdcFrame, ArrayGeometry};
use egoradar_signal::{PointTarget, PointTargets, SignalSettings, Synthesizer};
use nalgebra::Vector3;

#[test]
fn empty_scene_noise_power_is_kt0_nf_fs_times_gain() {
    let cfg = paper_cfg_loops(16);
    let geo = ArrayGeometry::iwr1843boost();
    let syn = Synthesizer::new(&cfg, &SignalSettings::default()).unwrap();
    let src = PointTargets::new(geo, Vector3::zeros(), vec![]);
    let mut out = AdcFrame::zeros(0, syn.shape());
    let st = syn.synthesize_frame(0, &src, 99, &mut out).unwrap();
    let n = out.data.len() as f64;
    let (mut pi, mut pq, mut mi, mut mq) = (0.0, 0.0, 0.0, 0.0);
    for s in &out.data {
        pi += (s.re as f64).powi(2);
        pq += (s.im as f64).powi(2);
        mi += s.re as f64;
        mq += s.im as f64;
    }
    let measured = (pi + pq) / n;
    // k·T0·NF·fs·G_rx in counts², computed independently of the crate:
    // kT0 = 1.380649e-23·290 W/Hz, NF 15 dB, fs 5.5 MHz, rxGain 30 dB, full scale +10 dBm ↔ 2^15.
    let p_n_w = 1.380649e-23 * 290.0 * 10f64.powf(1.5) * 5.5e6;
    let expect = p_n_w * 1e3 / 1e-2 * 32768f64.powi(2);
    assert!((syn.noise_power_counts2() / expect - 1.0).abs() < 1e-9);
    let db = 10.0 * (measured / expect).log10();
    eprintln!("noise: measured {measured:.3} counts², expected {expect:.3} ({db:+.3} dB)");
    assert!(db.abs() < 0.5, "{db} dB");
    // Rounding adds 1/12 count² per component (+0.01 dB here), and both components share it.
    assert!((pi / pq - 1.0).abs() < 0.05);
    assert!((mi / n).abs() < 0.2 && (mq / n).abs() < 0.2);
    assert_eq!(st.clipped_samples, 0);
    assert!((st.noise_power_counts2 - expect).abs() / expect < 1e-9);
}

#[test]
fn huge_echo_clips_at_full_scale_and_is_counted() {
    let cfg = paper_cfg_loops(2);
    let geo = ArrayGeometry::iwr1843boost();
    let near = vec![PointTarget::at_range_angles(0.3, 0.0, 0.0, 1e4)];
    let syn = Synthesizer::new(&cfg, &SignalSettings::default()).unwrap();
    let src = PointTargets::new(geo.clone(), Vector3::zeros(), near);
    let mut out = AdcFrame::zeros(0, syn.shape());
    let st = syn.synthesize_frame(0, &src, 1, &mut out).unwrap();
    let (lo, hi) = (
        cfg.adc().bits.min_count() as f32,
        cfg.adc().bits.max_count() as f32,
    );
    assert!(
        out.data
            .iter()
            .all(|s| s.re >= lo && s.re <= hi && s.im >= lo && s.im <= hi)
    );
    let at_rail = out
        .data
        .iter()
        .filter(|s| s.re == hi || s.re == lo || s.im == hi || s.im == lo)
        .count() as u64;
    assert_eq!(st.clipped_samples, at_rail);
    assert!(
        st.clipped_samples as f64 > 0.9 * out.data.len() as f64,
        "{st:?}"
    );
    // Without the ADC the same samples are counted but left unclipped.
    let syn2 = Synthesizer::new(&cfg, &SignalSettings::noiseless()).unwrap();
    let st2 = syn2.synthesize_frame(0, &src, 1, &mut out).unwrap();
    assert!(st2.clipped_samples > 0);
    assert!(out.data.iter().any(|s| s.re > hi || s.re < lo));
}

#[test]
fn realistic_corner_is_well_below_full_scale() {
    let cfg = paper_cfg_loops(2);
    let f = frame(
        &cfg,
        &SignalSettings::default(),
        Vector3::zeros(),
        vec![PointTarget::at_range_angles(3.0, 0.0, 0.0, 10.0)],
        4,
    );
    let peak = f.data.iter().map(|s| s.norm()).fold(0.0f32, f32::max);
    // ≈ 433 counts of beat tone plus noise: a few % of the 32767-count full scale.
    assert!(peak > 300.0 && peak < 0.05 * 32767.0, "{peak}");
}
