//! The many-echo (gridded NUFFT) path against the exact kernel and the f64 reference: random
//! seeded scenes of 10–10,000 echoes with range migration and 4 m/s motion.

mod common;
use common::*;
use egoradar_radar::{AdcFrame, ArrayGeometry, RadarConfig};
use egoradar_signal::{PointTarget, PointTargets, SignalSettings, Synthesis, Synthesizer};
use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// `n` scatterers at 0.3–10.5 m over ±60° azimuth, ±15° elevation, RCS 0.01–10 m², each moving
/// at up to 4 m/s in a random direction; the radar itself moves at 4 m/s.
fn scene(n: usize, seed: u64) -> PointTargets {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let targets = (0..n)
        .map(|_| {
            let r: f64 = rng.random_range(0.3..10.5);
            let az: f64 = rng.random_range(-60.0..60.0);
            let el: f64 = rng.random_range(-15.0..15.0);
            let rcs = 10f64.powf(rng.random_range(-2.0..1.0));
            let mut t = PointTarget::at_range_angles(r, az, el, rcs);
            let v = Vector3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-0.3..0.3),
            );
            t.velocity_m_s = v.normalize() * rng.random_range(0.0..4.0);
            t
        })
        .collect();
    PointTargets::new(
        ArrayGeometry::iwr1843boost(),
        Vector3::new(4.0 * 0.6, 4.0 * 0.8, 0.0),
        targets,
    )
}

fn frame_with(
    cfg: &RadarConfig,
    s: &SignalSettings,
    src: &PointTargets,
    mode: Synthesis,
    frame: u64,
) -> AdcFrame {
    let syn = Synthesizer::new(cfg, s).unwrap();
    let mut out = AdcFrame::zeros(0, syn.shape());
    syn.synthesize_frame_with(frame, src, 5, &mut out, mode)
        .unwrap();
    out
}

fn rms(x: &AdcFrame) -> f64 {
    (x.data.iter().map(|v| v.norm_sqr() as f64).sum::<f64>() / x.data.len() as f64).sqrt()
}

fn rms_diff(a: &AdcFrame, b: &AdcFrame) -> f64 {
    let s: f64 = a
        .data
        .iter()
        .zip(&b.data)
        .map(|(x, y)| (x - y).norm_sqr() as f64)
        .sum();
    (s / a.data.len() as f64).sqrt()
}

/// Loops per frame for a scene of `n` echoes (the exact kernel is the slow side of the test).
fn loops_for(n: usize) -> u32 {
    match n {
        0..=200 => 182,
        201..=2000 => 24,
        _ => 3,
    }
}

#[test]
fn fast_matches_exact_noiseless_with_hpf() {
    let s = SignalSettings {
        hpf: true,
        ..SignalSettings::noiseless()
    };
    for (i, n) in [10usize, 100, 1000, 10_000].into_iter().enumerate() {
        let cfg = paper_cfg_loops(loops_for(n));
        let src = scene(n, 100 + i as u64);
        let exact = frame_with(&cfg, &s, &src, Synthesis::Exact, 2);
        let fast = frame_with(&cfg, &s, &src, Synthesis::Fast, 2);
        let rel = rms_diff(&fast, &exact) / rms(&exact);
        eprintln!("noiseless+hpf, {n} echoes: rms(fast − exact)/rms = {rel:.3e}");
        assert!(rel <= 1e-5, "{n} echoes: {rel:.3e}");
    }
}

/// Default impairments without ADC rounding, and the same without thermal and phase noise
/// (the signal alone, for the rms the differences are measured against).
fn default_without_adc() -> (SignalSettings, SignalSettings) {
    let s = SignalSettings {
        adc: false,
        ..SignalSettings::default()
    };
    let clean = SignalSettings {
        thermal_noise: false,
        phase_noise: false,
        ..s.clone()
    };
    (s, clean)
}

#[test]
fn fast_matches_exact_at_default_settings() {
    // Default impairments (thermal + LO phase noise, HPF) without ADC rounding, so that the two
    // frames differ only by the synthesis path (same seed, same noise draws).
    let (s, clean) = default_without_adc();
    // 10,000 echoes: see `fast_matches_the_f64_reference` (the exact kernel's own second-order
    // phase-noise expansion errs by 1.5e-5 of the rms there, more than the fast path).
    for (i, n) in [10usize, 100, 1000].into_iter().enumerate() {
        let cfg = paper_cfg_loops(loops_for(n));
        let src = scene(n, 200 + i as u64);
        let exact = frame_with(&cfg, &s, &src, Synthesis::Exact, 1);
        let fast = frame_with(&cfg, &s, &src, Synthesis::Fast, 1);
        let signal = frame_with(&cfg, &clean, &src, Synthesis::Exact, 1);
        let syn = Synthesizer::new(&cfg, &s).unwrap();
        let noise_rms = syn.noise_power_counts2().sqrt();
        let d = rms_diff(&fast, &exact);
        let rel = d / rms(&signal);
        let below_noise_db = 20.0 * (noise_rms / d).log10();
        eprintln!(
            "default, {n} echoes: rms(fast − exact) = {d:.3e} counts = {rel:.3e} of the signal rms, \
             {below_noise_db:.1} dB below thermal noise"
        );
        assert!(rel <= 1e-5, "{n} echoes: {rel:.3e}");
        assert!(below_noise_db >= 30.0, "{n} echoes: {below_noise_db:.1} dB");
    }
}

#[test]
fn fast_matches_the_f64_reference() {
    // Default impairments without ADC rounding; the f64 reference evaluates e^{jτω_n} exactly
    // per sample, so this also measures the exact kernel's own error (its phase noise is a
    // second-order expansion) beside the fast path's.
    let (s, clean) = default_without_adc();
    for (i, n) in [10usize, 100, 10_000].into_iter().enumerate() {
        let cfg = paper_cfg_loops(if n > 1000 { 3 } else { 4 });
        let src = scene(n, 300 + i as u64);
        let syn = Synthesizer::new(&cfg, &s).unwrap();
        let mut reference = AdcFrame::zeros(0, syn.shape());
        syn.synthesize_frame_reference(0, &src, 9, &mut reference)
            .unwrap();
        let mut fast = AdcFrame::zeros(0, syn.shape());
        syn.synthesize_frame_with(0, &src, 9, &mut fast, Synthesis::Fast)
            .unwrap();
        let mut exact = AdcFrame::zeros(0, syn.shape());
        syn.synthesize_frame_with(0, &src, 9, &mut exact, Synthesis::Exact)
            .unwrap();
        let signal = frame_with(&cfg, &clean, &src, Synthesis::Exact, 0);
        let d = rms_diff(&fast, &reference);
        let rel = d / rms(&signal);
        let rel_exact = rms_diff(&exact, &reference) / rms(&signal);
        let below_noise_db = 20.0 * (syn.noise_power_counts2().sqrt() / d).log10();
        eprintln!(
            "default, {n} echoes: rms(fast − reference)/rms = {rel:.3e} ({below_noise_db:.1} dB \
             below thermal noise); rms(exact − reference)/rms = {rel_exact:.3e}"
        );
        assert!(rel <= 1e-5, "{n} echoes: {rel:.3e}");
        assert!(below_noise_db >= 30.0, "{n} echoes: {below_noise_db:.1} dB");
    }
}

#[test]
fn fast_path_is_used_and_is_deterministic_across_threads() {
    let cfg = paper_cfg_loops(8);
    let src = scene(300, 7);
    let s = SignalSettings::default();
    let syn = Synthesizer::new(&cfg, &s).unwrap();
    let run = |threads: usize, mode: Synthesis| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut out = AdcFrame::zeros(0, syn.shape());
        let st = pool.install(|| {
            syn.synthesize_frame_with(3, &src, 77, &mut out, mode)
                .unwrap()
        });
        (out, st)
    };
    for mode in [Synthesis::Fast, Synthesis::Exact, Synthesis::Auto] {
        let (a, sa) = run(1, mode);
        let (b, _) = run(2, mode);
        assert!(
            a.data
                .iter()
                .zip(&b.data)
                .all(|(x, y)| x.re.to_bits() == y.re.to_bits() && x.im.to_bits() == y.im.to_bits()),
            "{mode:?}: 1 and 2 threads differ"
        );
        let chirps = (cfg.chirps_per_loop() * cfg.frame().num_loops as usize) as u64;
        match mode {
            Synthesis::Exact => assert_eq!(sa.gridded_chirps, 0),
            _ => assert_eq!(sa.gridded_chirps, chirps, "{mode:?}"),
        }
    }
}
