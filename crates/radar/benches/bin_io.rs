//! Criterion benchmark: `.bin` encode and decode of one paper-config frame (546 chirps × 4 RX ×
//! 256 complex samples, 2.2 MB), the per-frame cost `simulate` pays after synthesis and
//! `estimate` before its front end.
//!
//! Run: `cargo bench -p egoradar-radar --bench bin_io -- --warm-up-time 1 --measurement-time 3`

use criterion::{Criterion, criterion_group, criterion_main};
use egoradar_radar::{AdcFrame, BinLayout, Complex32, FrameShape, RadarConfig};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let cfg = RadarConfig::from_file(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenes/radar/iwr1843_radartrack.cfg"
    ))
    .unwrap();
    let layout = BinLayout::from_cfg(&cfg).unwrap();
    let mut frame = AdcFrame::zeros(0, FrameShape::from(&cfg));
    // Integer counts of a few hundred, as a synthesised frame holds (a seeded LCG, no rand).
    let mut x: u32 = 12345;
    for s in frame.data.iter_mut() {
        let mut next = || {
            x = x.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            ((x >> 16) as i32 % 1200 - 600) as f32
        };
        *s = Complex32::new(next(), next());
    }
    let mut bytes = Vec::new();
    layout.encode(&frame, &mut bytes).unwrap();
    c.bench_function("encode_paper_frame", |b| {
        b.iter(|| layout.encode(black_box(&frame), &mut bytes).unwrap())
    });
    c.bench_function("decode_paper_frame", |b| {
        b.iter(|| layout.decode(black_box(&bytes), 0, 0).unwrap())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
