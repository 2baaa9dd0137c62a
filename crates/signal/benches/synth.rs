//! Criterion benchmark: one paper-config frame (546 chirps × 4 RX × 256 samples) with 1 to
//! 10,000 seeded point-scatterer paths, on rayon pools of 1 and 2 threads, with the realistic
//! default settings and with `SignalSettings::noiseless()`, on the `auto` path (what a scene
//! gets), and on the `exact` and `fast` paths side by side (one thread) for the crossover.
//!
//! Run: `cargo bench -p egoradar-signal --bench synth -- --warm-up-time 1 --measurement-time 5`

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use egoradar_radar::{AdcFrame, ArrayGeometry, RadarConfig};
use egoradar_signal::{PointTarget, PointTargets, SignalSettings, Synthesis, Synthesizer};
use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::hint::black_box;

fn scene(n: usize, seed: u64) -> PointTargets {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let targets = (0..n)
        .map(|_| {
            let r: f64 = rng.random_range(1.0..10.0);
            let az: f64 = rng.random_range(-60.0..60.0);
            let el: f64 = rng.random_range(-15.0..15.0);
            let mut t = PointTarget::at_range_angles(r, az, el, rng.random_range(0.1..10.0));
            if rng.random_range(0.0..1.0) < 0.3 {
                t.velocity_m_s = Vector3::new(
                    rng.random_range(-2.0..2.0),
                    rng.random_range(-2.0..2.0),
                    0.0,
                );
            }
            t
        })
        .collect();
    PointTargets::new(
        ArrayGeometry::iwr1843boost(),
        Vector3::new(0.2, 1.0, 0.0),
        targets,
    )
}

fn bench(c: &mut Criterion) {
    let cfg = RadarConfig::from_file(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenes/radar/iwr1843_radartrack.cfg"
    ))
    .unwrap();
    for (label, settings) in [
        ("default", SignalSettings::default()),
        ("noiseless", SignalSettings::noiseless()),
    ] {
        let syn = Synthesizer::new(&cfg, &settings).unwrap();
        let mut group = c.benchmark_group(format!("frame_{label}"));
        group.sample_size(10);
        // (threads, path, echo counts)
        let runs: [(usize, Synthesis, &[usize]); 4] = [
            (1, Synthesis::Auto, &[1, 10, 100, 1000, 10_000]),
            (2, Synthesis::Auto, &[1, 10, 100, 1000, 10_000]),
            (1, Synthesis::Exact, &[1, 5, 10, 20, 100, 1000]),
            (1, Synthesis::Fast, &[1, 5, 10, 20, 100, 1000]),
        ];
        for (threads, mode, counts) in runs {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let name = format!("{threads}thr_{}", format!("{mode:?}").to_lowercase());
            for &n in counts {
                let src = scene(n, 42);
                let mut out = AdcFrame::zeros(0, syn.shape());
                group.bench_with_input(BenchmarkId::new(&name, n), &n, |b, _| {
                    b.iter(|| {
                        pool.install(|| {
                            syn.synthesize_frame_with(0, black_box(&src), 7, &mut out, mode)
                                .unwrap()
                        })
                    })
                });
            }
        }
        group.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
