//! DCA1000 `.bin` reader and writer: exact layout, round trips, refusals and truncation.
mod common;

use common::tiny_cfg;
use egoradar_radar::{
    AdcFrame, BinError, BinLayout, BinReader, BinWriter, Complex32, FrameShape, WordGrouping,
    read_capture,
};
use proptest::prelude::*;
use std::io::Cursor;

fn frame_from(cfg: &egoradar_radar::RadarConfig, index: u64, vals: &[(i32, i32)]) -> AdcFrame {
    let mut f = AdcFrame::zeros(index, FrameShape::from(cfg));
    for (d, &(i, q)) in f.data.iter_mut().zip(vals) {
        *d = Complex32::new(i as f32, q as f32);
    }
    f
}

fn write_all(cfg: &egoradar_radar::RadarConfig, frames: &[AdcFrame]) -> Vec<u8> {
    let mut w = BinWriter::new(Vec::new(), cfg).unwrap();
    for f in frames {
        w.write_frame(f).unwrap();
    }
    w.finish().unwrap()
}

fn words(bytes: &[u8]) -> Vec<i16> {
    bytes
        .chunks(2)
        .map(|c| i16::from_le_bytes([c[0], c[1]]))
        .collect()
}

#[test]
fn complex_word_order_iq_and_qi() {
    // 1 loop, 1 chirp, RX1+RX2, 2 samples: samples s0..s3 in order (rx0 s0, rx0 s1, rx1 s0, rx1 s1).
    let vals = [(1, -1), (2, -2), (3, -3), (4, -4)];
    let iq = tiny_cfg(2, 1, 0, 0b0011, 2, 1, 1, 0);
    let f = frame_from(&iq, 0, &vals);
    // SampleSwap 0: A = I, B = Q: I0 I1 Q0 Q1 per pair.
    assert_eq!(
        words(&write_all(&iq, std::slice::from_ref(&f))),
        [1, 2, -1, -2, 3, 4, -3, -4]
    );
    let qi = tiny_cfg(2, 1, 1, 0b0011, 2, 1, 1, 0);
    // SampleSwap 1: A = Q, B = I: Q0 Q1 I0 I1 per pair.
    assert_eq!(
        words(&write_all(&qi, std::slice::from_ref(&f))),
        [-1, -2, 1, 2, -3, -4, 3, 4]
    );
    // Lanes de-interleaved (DCA1000 CLI reorder, selected explicitly): A0 B0 A1 B1.
    let mut lay = BinLayout::from_cfg(&qi).unwrap();
    lay.grouping = WordGrouping::SampleInterleaved;
    let mut w = BinWriter::with_layout(Vec::new(), lay);
    w.write_frame(&f).unwrap();
    let bytes = w.finish().unwrap();
    assert_eq!(words(&bytes), [-1, 1, -2, 2, -3, 3, -4, 4]);
    let back: Vec<_> = BinReader::with_layout(Cursor::new(bytes), lay).collect();
    assert_eq!(back, vec![Ok(f.clone())]);
    let real = tiny_cfg(2, 0, 0, 0b0011, 2, 1, 1, 0);
    let fr = frame_from(&real, 0, &[(1, 0), (2, 0), (3, 0), (4, 0)]);
    assert_eq!(words(&write_all(&real, &[fr])), [1, 2, 3, 4]);
}

#[test]
fn order_is_loops_chirps_rx_samples() {
    // 2 loops × 3 chirps × 2 RX (RX2, RX4) × 2 samples, real: the word stream is the flat index.
    let cfg = tiny_cfg(2, 0, 0, 0b1010, 2, 2, 3, 0);
    assert_eq!(cfg.rx_indices(), vec![1, 3]);
    let sh = FrameShape::from(&cfg);
    let mut f = AdcFrame::zeros(0, sh);
    for l in 0..2 {
        for c in 0..3 {
            for r in 0..2 {
                for s in 0..2 {
                    f.data[sh.index(l, c, r, s)] =
                        Complex32::new((1000 * l + 100 * c + 10 * r + s) as f32, 0.0);
                }
            }
        }
    }
    let w = words(&write_all(&cfg, &[f]));
    assert_eq!(&w[..8], &[0, 1, 10, 11, 100, 101, 110, 111]);
    assert_eq!(w[12], 1000);
}

#[test]
fn writer_refuses_and_writes_nothing() {
    let cfg = tiny_cfg(0, 1, 0, 0b1111, 4, 2, 3, 0);
    let sh = FrameShape::from(&cfg);
    let cases: [(usize, Complex32, &str); 5] = [
        (
            sh.index(1, 2, 3, 1),
            Complex32::new(1.5, 0.0),
            "frame 7 loop 1 chirp 2 rx 3 sample 1: I = 1.5 is not an integer",
        ),
        (
            sh.index(0, 1, 0, 0),
            Complex32::new(0.0, 2048.0),
            "frame 7 loop 0 chirp 1 rx 0 sample 0: Q = 2048 is outside the 12-bit range -2048..=2047",
        ),
        (
            sh.index(0, 0, 0, 3),
            Complex32::new(-2049.0, 0.0),
            "frame 7 loop 0 chirp 0 rx 0 sample 3: I = -2049 is outside",
        ),
        (
            sh.index(0, 0, 2, 2),
            Complex32::new(f32::NAN, 0.0),
            "rx 2 sample 2: I = NaN is not an integer",
        ),
        (
            sh.index(0, 0, 2, 2),
            Complex32::new(f32::INFINITY, 0.0),
            "is not an integer",
        ),
    ];
    for (i, v, want) in cases {
        let mut f = AdcFrame::zeros(7, sh);
        f.data[i] = v;
        let mut w = BinWriter::new(Vec::new(), &cfg).unwrap();
        let e = w.write_frame(&f).unwrap_err();
        assert!(e.to_string().contains(want), "{e}");
        assert_eq!(w.frames_written(), 0);
        assert!(w.finish().unwrap().is_empty(), "nothing written on refusal");
    }
    // Edge values are accepted.
    let mut f = AdcFrame::zeros(0, sh);
    f.data[0] = Complex32::new(-2048.0, 2047.0);
    write_all(&cfg, &[f]);
    // Real format: a non-zero Q cannot be stored.
    let real = tiny_cfg(2, 0, 0, 1, 4, 1, 1, 0);
    let mut f = AdcFrame::zeros(0, FrameShape::from(&real));
    f.data[2] = Complex32::new(5.0, 1.0);
    let e = BinWriter::new(Vec::new(), &real)
        .unwrap()
        .write_frame(&f)
        .unwrap_err();
    assert!(
        e.to_string()
            .contains("sample 2: Q = 1 must be 0 in real-only format"),
        "{e}"
    );
    // Wrong shape.
    let f = AdcFrame::zeros(
        0,
        FrameShape {
            loops: 1,
            chirps: 1,
            rx: 1,
            samples: 3,
        },
    );
    let e = BinWriter::new(Vec::new(), &real)
        .unwrap()
        .write_frame(&f)
        .unwrap_err();
    assert!(matches!(e, BinError::ShapeMismatch { .. }), "{e}");
}

#[test]
fn reader_rejects_words_outside_bit_depth() {
    let cfg = tiny_cfg(1, 1, 0, 1, 4, 1, 1, 0); // 14-bit: -8192..=8191
    let mut bytes = write_all(&cfg, &[AdcFrame::zeros(0, FrameShape::from(&cfg))]);
    let bpf = bytes.len();
    bytes.extend_from_slice(&bytes.clone());
    bytes[bpf + 6..bpf + 8].copy_from_slice(&8192i16.to_le_bytes());
    let mut r = BinReader::new(Cursor::new(bytes), &cfg).unwrap();
    assert!(r.next().unwrap().is_ok());
    let e = r.next().unwrap().unwrap_err();
    assert_eq!(e.offset(), Some(bpf as u64 + 6));
    assert!(
        e.to_string()
            .contains("byte offset 22: word 8192 is outside the 14-bit range -8192..=8191"),
        "{e}"
    );
    assert!(r.next().is_none());
}

#[test]
fn truncated_stream_yields_whole_frames_then_warns_or_errs_when_strict() {
    let cfg = tiny_cfg(2, 1, 1, 0b0101, 8, 2, 2, 0);
    let sh = FrameShape::from(&cfg);
    let frames: Vec<AdcFrame> = (0..3)
        .map(|k| {
            let vals: Vec<(i32, i32)> = (0..sh.len() as i32).map(|i| (i + 100 * k, -i)).collect();
            frame_from(&cfg, k as u64, &vals)
        })
        .collect();
    let mut bytes = write_all(&cfg, &frames);
    let bpf = cfg.bytes_per_frame();
    assert_eq!(bytes.len(), 3 * bpf);
    bytes.truncate(2 * bpf + 10);
    // Lenient (the default): every whole frame, then the end; the cut-off frame is reported.
    let mut r = BinReader::new(Cursor::new(&bytes), &cfg).unwrap();
    let lenient: Vec<AdcFrame> = r.by_ref().map(|f| f.unwrap()).collect();
    assert_eq!(lenient, frames[..2]);
    let p = r.partial_frame().unwrap();
    assert_eq!(
        (p.frame, p.offset, p.got, p.expected),
        (2, 2 * bpf as u64, 10, bpf as u64)
    );
    assert_eq!(
        p.to_string(),
        format!(
            "the last frame (frame 2, at byte offset {}) is cut short: 10 of {bpf} bytes",
            2 * bpf
        )
    );
    // Strict: the same frames, then the error.
    let got: Vec<_> = BinReader::new(Cursor::new(&bytes), &cfg)
        .unwrap()
        .strict(true)
        .collect();
    assert_eq!(got.len(), 3);
    assert_eq!(got[0].as_ref().unwrap(), &frames[0]);
    assert_eq!(got[1].as_ref().unwrap(), &frames[1]);
    let e = got[2].as_ref().unwrap_err();
    assert_eq!(e.offset(), Some(2 * bpf as u64));
    assert_eq!(
        e.to_string(),
        format!(
            "byte offset {}: frame 2 is truncated: 10 of {bpf} bytes",
            2 * bpf
        )
    );
}

#[test]
fn a_recycled_frame_buffer_gives_the_same_frames() {
    // `estimate` hands each frame back for the next one's buffer; the frames must be those of
    // a reader that allocates each anew, whatever the handed-back frame held (here another
    // capture's frame of another shape, and one of the same shape with other samples).
    let cfg = tiny_cfg(2, 1, 1, 0b0101, 8, 2, 2, 0);
    let sh = FrameShape::from(&cfg);
    let frames: Vec<AdcFrame> = (0..3)
        .map(|k| {
            let vals: Vec<(i32, i32)> = (0..sh.len() as i32)
                .map(|i| (i - 7 * k, 3 * i + k))
                .collect();
            frame_from(&cfg, k as u64, &vals)
        })
        .collect();
    let bytes = write_all(&cfg, &frames);
    let mut r = BinReader::new(Cursor::new(&bytes), &cfg).unwrap();
    let other = tiny_cfg(1, 1, 1, 0b0001, 4, 1, 1, 0);
    r.recycle(frame_from(&other, 9, &[(5, 5); 64]));
    let mut got = Vec::new();
    while let Some(f) = r.next() {
        let f = f.unwrap();
        got.push(f.clone());
        let mut garbage = f;
        garbage
            .data
            .iter_mut()
            .for_each(|d| *d = Complex32::new(1234.0, -1234.0));
        r.recycle(garbage);
    }
    assert_eq!(got, frames);
}

#[test]
fn open_checks_the_size_up_front() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = tiny_cfg(2, 1, 0, 0b1111, 4, 1, 3, 2);
    let bpf = cfg.bytes_per_frame();
    assert_eq!(bpf, 3 * 4 * 4 * 4);
    let frames: Vec<AdcFrame> = (0..2)
        .map(|k| AdcFrame::zeros(k, FrameShape::from(&cfg)))
        .collect();
    let bytes = write_all(&cfg, &frames);
    let p = dir.path().join("adc_data.bin");
    std::fs::write(&p, &bytes).unwrap();
    assert_eq!(read_capture(&p, &cfg).unwrap(), frames);

    std::fs::write(&p, &bytes[..bpf + 7]).unwrap();
    // Lenient open: the whole frame, and the cut-off one known before reading.
    let r = BinReader::open(&p, &cfg).unwrap();
    let part = r.partial_frame().unwrap();
    assert_eq!((part.frame, part.offset, part.got), (1, bpf as u64, 7));
    assert_eq!(r.map(|f| f.unwrap()).collect::<Vec<_>>(), frames[..1]);
    let e = BinReader::open_strict(&p, &cfg).err().unwrap();
    let msg = e.to_string();
    assert!(msg.starts_with(&p.display().to_string()), "{msg}");
    assert!(msg.contains(&format!("file is {} bytes, not a whole number of {bpf}-byte frames: 1 frames and 7 bytes left over starting at byte offset {bpf}", bpf + 7)), "{msg}");
    // The streaming reader on the same file yields the whole frame, then the truncation.
    let got: Vec<_> = BinReader::new(std::fs::File::open(&p).unwrap(), &cfg)
        .unwrap()
        .strict(true)
        .collect();
    assert!(got[0].is_ok() && got[1].as_ref().unwrap_err().offset() == Some(bpf as u64));

    let mut three = bytes.clone();
    three.extend_from_slice(&bytes[..bpf]);
    std::fs::write(&p, &three).unwrap();
    let e = read_capture(&p, &cfg).unwrap_err();
    assert!(
        e.to_string()
            .contains("3 frames of 192 bytes, but frameCfg numFrames is 2"),
        "{e}"
    );
    assert_eq!(e.offset(), Some(2 * bpf as u64));

    let e = read_capture(dir.path().join("none.bin"), &cfg).unwrap_err();
    assert!(e.to_string().contains("none.bin"), "{e}");
}

#[test]
fn odd_complex_sample_count_is_refused() {
    // Refused by the cfg's validation already, naming the line and field (`config show`
    // and `estimate` alike).
    let text = common::tiny_cfg_text(2, 1, 0, 1, 3, 1, 1, 0);
    let e = text.parse::<egoradar_radar::RadarConfig>().unwrap_err();
    assert_eq!(e.field, "numAdcSamples", "{e}");
    assert!(e.line > 0 && e.to_string().contains("lane pairs"), "{e}");
    // Real format has no pairing: fine.
    let cfg = tiny_cfg(2, 0, 0, 1, 3, 1, 1, 0);
    BinLayout::from_cfg(&cfg).unwrap();
}

fn layout_params() -> impl Strategy<Value = (u8, u8, u8, u8, u32, u32, u16)> {
    (0u8..3, 0u8..3, 0u8..2, 1u8..16, 1u32..6, 1u32..3, 1u16..4)
        .prop_map(|(b, f, s, rx, n, l, c)| (b, f, s, rx, 2 * n, l, c))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    /// Random frames → .bin → frames, bit-exact, for each bit depth, real/complex and I/Q order.
    #[test]
    fn round_trip((bits, fmt, swap, rx, n, loops, chirps) in layout_params(), seed in any::<u64>(), nframes in 1usize..4, interleaved in any::<bool>()) {
        let cfg = tiny_cfg(bits, fmt, swap, rx, n, loops, chirps, 0);
        let mut layout = BinLayout::from_cfg(&cfg).unwrap();
        if interleaved { layout.grouping = WordGrouping::SampleInterleaved; }
        let sh = FrameShape::from(&cfg);
        let (min, max) = (cfg.adc().bits.min_count() as i64, cfg.adc().bits.max_count() as i64);
        let span = (max - min + 1) as u64;
        let mut x = seed;
        let mut next = || { x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407); (min + ((x >> 16) % span) as i64) as f32 };
        let frames: Vec<AdcFrame> = (0..nframes as u64).map(|k| {
            let mut f = AdcFrame::zeros(k, sh);
            for d in f.data.iter_mut() {
                let re = next();
                let im = if fmt == 0 { 0.0 } else { next() };
                *d = Complex32::new(re, im);
            }
            // The extremes of the range appear in every frame.
            f.data[0].re = min as f32;
            f.data[sh.len() - 1].re = max as f32;
            f
        }).collect();
        let mut w = BinWriter::with_layout(Vec::new(), layout);
        for f in &frames { w.write_frame(f).unwrap(); }
        let bytes = w.finish().unwrap();
        prop_assert_eq!(bytes.len(), nframes * cfg.bytes_per_frame());
        let back: Result<Vec<AdcFrame>, BinError> = BinReader::with_layout(Cursor::new(bytes), layout).collect();
        let back = back.unwrap();
        prop_assert_eq!(back.len(), frames.len());
        for (a, b) in back.iter().zip(&frames) {
            prop_assert_eq!(a.index, b.index);
            prop_assert!(a.data.iter().zip(&b.data).all(|(p, q)| p.re.to_bits() == q.re.to_bits() && p.im.to_bits() == q.im.to_bits()));
        }
    }

    /// Arbitrary bytes never panic the reader; every error carries an offset inside the input.
    #[test]
    fn reader_never_panics(bytes in proptest::collection::vec(any::<u8>(), 0..600), (bits, fmt, swap, rx, n, loops, chirps) in layout_params()) {
        let cfg = tiny_cfg(bits, fmt, swap, rx, n, loops, chirps, 0);
        let len = bytes.len() as u64;
        let mut frames = 0u64;
        for r in BinReader::new(Cursor::new(bytes), &cfg).unwrap() {
            match r {
                Ok(f) => { prop_assert_eq!(f.index, frames); frames += 1; }
                Err(e) => {
                    let off = e.offset();
                    prop_assert!(off.is_some_and(|o| o < len), "{}", e);
                }
            }
        }
        prop_assert!(frames * cfg.bytes_per_frame() as u64 <= len);
    }
}

/// The encoder written the straightforward way (one sample at a time, libm `fract`, the words
/// in layout order), the oracle of `BinLayout::encode`'s one-pass version: `Ok(bytes)`, or the
/// first refused value in sample order as `(sample index, part)`.
fn reference_encode(layout: &BinLayout, f: &AdcFrame) -> Result<Vec<u8>, (usize, &'static str)> {
    let (min, max) = (layout.bits.min_count(), layout.bits.max_count());
    let word = |k: usize, part: &'static str, v: f32| -> Result<i16, (usize, &'static str)> {
        if v.is_finite() && v.fract() == 0.0 && v >= min as f32 && v <= max as f32 {
            Ok(v as i16)
        } else {
            Err((k, part))
        }
    };
    let swap = layout.iq_order == egoradar_radar::IqOrder::QI;
    let mut words: Vec<i16> = Vec::new();
    if layout.complex {
        let mut ab = Vec::new();
        for (k, s) in f.data.iter().enumerate() {
            let (i, q) = (word(k, "I", s.re)?, word(k, "Q", s.im)?);
            ab.push(if swap { (q, i) } else { (i, q) });
        }
        match layout.grouping {
            WordGrouping::LanePairs => {
                for p in ab.chunks(2) {
                    words.extend([p[0].0, p[1].0, p[0].1, p[1].1]);
                }
            }
            WordGrouping::SampleInterleaved => {
                for p in ab {
                    words.extend([p.0, p.1]);
                }
            }
        }
    } else {
        for (k, s) in f.data.iter().enumerate() {
            if s.im != 0.0 {
                return Err((k, "Q"));
            }
            words.push(word(k, "I", s.re)?);
        }
    }
    Ok(words.iter().flat_map(|w| w.to_le_bytes()).collect())
}

/// The decoder written the straightforward way: samples, or the byte offset of the first word
/// outside the bit depth.
fn reference_decode(layout: &BinLayout, bytes: &[u8]) -> Result<Vec<Complex32>, u64> {
    let (min, max) = (layout.bits.min_count(), layout.bits.max_count());
    let w: Vec<i16> = words(bytes);
    if let Some(k) = w.iter().position(|&v| (v as i32) < min || (v as i32) > max) {
        return Err(2 * k as u64);
    }
    let f = |a: i16| a as f32;
    let swap = layout.iq_order == egoradar_radar::IqOrder::QI;
    let iq = |a: i16, b: i16| {
        if swap {
            Complex32::new(f(b), f(a))
        } else {
            Complex32::new(f(a), f(b))
        }
    };
    Ok(if !layout.complex {
        w.iter().map(|&v| Complex32::new(f(v), 0.0)).collect()
    } else if layout.grouping == WordGrouping::LanePairs {
        w.chunks(4)
            .flat_map(|c| [iq(c[0], c[2]), iq(c[1], c[3])])
            .collect()
    } else {
        w.chunks(2).map(|c| iq(c[0], c[1])).collect()
    })
}

/// A sample value for the encoder oracle test: mostly integers in (and at the ends of) the
/// bit depth's range, sometimes one the encoder must refuse.
fn test_value(x: &mut u64, min: i32, max: i32, bad: bool) -> f32 {
    *x = x
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    let r = *x >> 16;
    let span = (max - min + 1) as u64;
    if bad {
        let bads = [
            f32::NAN,
            -f32::NAN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            (max + 1) as f32,
            (min - 1) as f32,
            0.5,
            -0.5,
            min as f32 - 0.5,
            max as f32 + 0.5,
            1e10,
            -1e10,
            f32::MAX,
            1e-40,
            40000.0,
            -32769.0,
        ];
        return bads[(r % bads.len() as u64) as usize];
    }
    match r % 8 {
        0 => min as f32,
        1 => max as f32,
        2 => -0.0,
        _ => (min + ((r >> 4) % span) as i32) as f32,
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// `BinLayout::encode` and `decode` give exactly what the straightforward versions give, on
    /// random frames of every layout: the same bytes (integers up to ±full scale, −0.0), the
    /// same first refused sample (NaN, ±∞, one past either end of the range, fractions, huge
    /// and subnormal values, a non-zero Q in real-only format), the same samples back and the
    /// same offset of the first word beyond the bit depth.
    #[test]
    fn encode_and_decode_match_the_straightforward_versions(
        (bits, fmt, swap, rx, n, loops, chirps) in layout_params(),
        seed in any::<u64>(),
        n_bad in 0usize..4,
        interleaved in any::<bool>(),
    ) {
        let cfg = tiny_cfg(bits, fmt, swap, rx, n, loops, chirps, 0);
        let mut layout = BinLayout::from_cfg(&cfg).unwrap();
        if interleaved { layout.grouping = WordGrouping::SampleInterleaved; }
        let sh = FrameShape::from(&cfg);
        let (min, max) = (layout.bits.min_count(), layout.bits.max_count());
        let mut x = seed;
        let mut f = AdcFrame::zeros(3, sh);
        for d in f.data.iter_mut() {
            let re = test_value(&mut x, min, max, false);
            let im = if fmt == 0 { 0.0 } else { test_value(&mut x, min, max, false) };
            *d = Complex32::new(re, im);
        }
        for _ in 0..n_bad {
            x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let k = ((x >> 16) % sh.len() as u64) as usize;
            let v = test_value(&mut x, min, max, true);
            match (fmt, x & (1 << 40) != 0) {
                (0, true) => f.data[k].im = 1.0, // a non-zero Q in real-only format
                (_, false) => f.data[k].re = v,
                (_, true) => f.data[k].im = v,
            }
        }
        let mut got = vec![0xAA; 5];
        let res = layout.encode(&f, &mut got);
        match (res, reference_encode(&layout, &f)) {
            (Ok(()), Ok(want)) => {
                prop_assert_eq!(&got, &want);
                // Decoding gives the frame back (−0.0 as +0.0), as the reference decoder does.
                let back = layout.decode(&got, 3, 0).unwrap();
                let want_back = reference_decode(&layout, &got).unwrap();
                prop_assert!(back.data.iter().zip(&want_back).all(|(p, q)| p.re.to_bits() == q.re.to_bits() && p.im.to_bits() == q.im.to_bits()));
                prop_assert!(back.data.iter().zip(&f.data).all(|(p, q)| p.re == q.re && p.im == q.im));
            }
            (Err(BinError::BadSample { frame, loop_idx, chirp, rx, sample, part, .. }), Err((k, want_part))) => {
                prop_assert_eq!(frame, 3);
                prop_assert_eq!(((loop_idx * sh.chirps + chirp) * sh.rx + rx) * sh.samples + sample, k);
                prop_assert_eq!(part, want_part);
            }
            (a, b) => prop_assert!(false, "encode {:?}, reference {:?}", a, b),
        }
        // Decoding random words (some beyond a narrower bit depth) agrees with the reference.
        let mut bytes = vec![0u8; layout.bytes_per_frame()];
        for b in bytes.iter_mut() {
            x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            *b = (x >> 33) as u8;
        }
        if n_bad == 0 && bits < 2 {
            // A valid frame of a narrow bit depth: sign-extend every word into range.
            let sh_bits = 16 - layout.bits.bits();
            for c in bytes.chunks_exact_mut(2) {
                let v = (i16::from_le_bytes([c[0], c[1]]) << sh_bits) >> sh_bits;
                c.copy_from_slice(&v.to_le_bytes());
            }
        }
        match (layout.decode(&bytes, 0, 100), reference_decode(&layout, &bytes)) {
            (Ok(a), Ok(b)) => prop_assert!(a.data.iter().zip(&b).all(|(p, q)| p.re.to_bits() == q.re.to_bits() && p.im.to_bits() == q.im.to_bits())),
            (Err(BinError::WordOutOfRange { offset, .. }), Err(want)) => prop_assert_eq!(offset, 100 + want),
            (a, b) => prop_assert!(false, "decode {:?}, reference {:?}", a.map(|f| f.data.len()), b.map(|v| v.len())),
        }
    }
}
