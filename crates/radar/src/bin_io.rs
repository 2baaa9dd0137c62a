//! DCA1000 `.bin` (`adc_data.bin`) reader and writer, streaming one [`AdcFrame`] at a time.
//!
//! Layout (docs/FORMATS.md): int16 little-endian two's complement words; per frame
//! loops → chirps (`chirpStart..=chirpEnd`) → enabled RX ascending → samples. Complex formats
//! (`adcCfg` format 1 or 2) carry two complex samples in each group of four words `A0 A1 B0 B1`,
//! with (A, B) = (I, Q) when `adcbufCfg` SampleSwap = 0 and (Q, I) when it is 1. The pairing
//! runs over the frame's flat sample stream (samples 2k and 2k+1). Real format (`adcCfg`
//! format 0): one word per sample. 12- and 14-bit words are sign-extended into int16; a word
//! outside the bit depth's range is an error, never clamped.

use crate::cfg::{AdcBits, IqOrder, RadarConfig};
use crate::frame::{AdcFrame, FrameShape};
use crate::offset_binary::{OffsetBinaryCheck, offset_binary_to_twos_complement};
use num_complex::Complex32;
use std::fs::File;
use std::io::{BufReader, ErrorKind, Read, Write};
use std::path::{Path, PathBuf};

/// Why a `.bin` cannot be read or a frame cannot be written. Reader errors carry byte offsets.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BinError {
    /// An I/O failure at a byte offset.
    #[error("{}byte offset {offset}: i/o error: {msg}", path_prefix(path))]
    Io {
        /// The file, when known.
        path: Option<PathBuf>,
        /// Byte offset of the failed read or write.
        offset: u64,
        /// The operating system's message.
        msg: String,
    },
    /// The path is a directory ([`BinReader::open`]).
    #[error(
        "{}byte offset 0: is a directory, not a .bin capture",
        path_prefix(path)
    )]
    IsDirectory {
        /// The directory.
        path: Option<PathBuf>,
    },
    /// A regular file of zero bytes: a capture that recorded nothing ([`BinReader::open`]).
    #[error(
        "{}byte offset 0: empty file: no frame ({bytes_per_frame} bytes per frame)",
        path_prefix(path)
    )]
    Empty {
        /// The file.
        path: Option<PathBuf>,
        /// Bytes per frame expected from the config.
        bytes_per_frame: u64,
    },
    /// The stream ended inside a frame.
    #[error(
        "{}byte offset {offset}: frame {frame} is truncated: {got} of {expected} bytes",
        path_prefix(path)
    )]
    Truncated {
        /// The file, when known.
        path: Option<PathBuf>,
        /// Index of the partial frame.
        frame: u64,
        /// Byte offset where the partial frame starts.
        offset: u64,
        /// Bytes present.
        got: u64,
        /// Bytes per frame.
        expected: u64,
    },
    /// The file's length is not a whole number of frames (checked up front by [`BinReader::open`]).
    #[error(
        "{}file is {len} bytes, not a whole number of {bytes_per_frame}-byte frames: {whole_frames} frames and {remainder} bytes left over starting at byte offset {offset}",
        path_prefix(path)
    )]
    SizeMismatch {
        /// The file, when known.
        path: Option<PathBuf>,
        /// File length (bytes).
        len: u64,
        /// Bytes per frame expected from the config.
        bytes_per_frame: u64,
        /// Whole frames the file holds.
        whole_frames: u64,
        /// Bytes beyond the last whole frame.
        remainder: u64,
        /// Byte offset where the leftover bytes start.
        offset: u64,
    },
    /// The file holds more frames than `frameCfg numFrames` allows.
    #[error(
        "{}file is {len} bytes = {frames} frames of {bytes_per_frame} bytes, but frameCfg numFrames is {num_frames}; the frames beyond start at byte offset {offset}",
        path_prefix(path)
    )]
    TooManyFrames {
        /// The file, when known.
        path: Option<PathBuf>,
        /// File length (bytes).
        len: u64,
        /// Bytes per frame.
        bytes_per_frame: u64,
        /// Frames in the file.
        frames: u64,
        /// Frames the config asks for.
        num_frames: u64,
        /// Byte offset of the first frame beyond `numFrames`.
        offset: u64,
    },
    /// A word is outside the range of the configured ADC bit depth.
    #[error(
        "{}byte offset {offset}: word {value} is outside the {bits}-bit range {min}..={max}",
        path_prefix(path)
    )]
    WordOutOfRange {
        /// The file, when known.
        path: Option<PathBuf>,
        /// Byte offset of the word.
        offset: u64,
        /// The word as int16.
        value: i16,
        /// ADC bits.
        bits: u32,
        /// Smallest legal value.
        min: i32,
        /// Largest legal value.
        max: i32,
    },
    /// A sample handed to the writer cannot be stored exactly.
    #[error(
        "frame {frame} loop {loop_idx} chirp {chirp} rx {rx} sample {sample}: {part} = {value} {why}"
    )]
    BadSample {
        /// `AdcFrame::index`.
        frame: u64,
        /// Loop within the frame.
        loop_idx: usize,
        /// Chirp within the loop.
        chirp: usize,
        /// Receiver slot (0-based among the enabled RX).
        rx: usize,
        /// Sample within the chirp.
        sample: usize,
        /// `"I"` or `"Q"`.
        part: &'static str,
        /// The value.
        value: f32,
        /// What is wrong ("is not an integer", "is outside the 12-bit range -2048..=2047",
        /// "must be 0 in real-only format").
        why: String,
    },
    /// A frame handed to the writer has another shape than the config's.
    #[error("frame {frame}: shape {got:?} differs from the config's {expected:?}")]
    ShapeMismatch {
        /// `AdcFrame::index`.
        frame: u64,
        /// The config's shape.
        expected: FrameShape,
        /// The frame's shape.
        got: FrameShape,
    },
    /// A complex frame with an odd number of samples cannot be packed in `A0 A1 B0 B1` groups.
    #[error(
        "a complex frame of {samples} samples cannot be packed in pairs (A0 A1 B0 B1); the sample count per frame must be even"
    )]
    OddSampleCount {
        /// Samples per frame.
        samples: usize,
    },
}

fn path_prefix(p: &Option<PathBuf>) -> String {
    p.as_ref()
        .map(|p| format!("{}: ", p.display()))
        .unwrap_or_default()
}

impl BinError {
    /// The byte offset in the stream the error concerns, when it concerns one.
    pub fn offset(&self) -> Option<u64> {
        match self {
            BinError::Io { offset, .. }
            | BinError::Truncated { offset, .. }
            | BinError::SizeMismatch { offset, .. }
            | BinError::TooManyFrames { offset, .. }
            | BinError::WordOutOfRange { offset, .. } => Some(*offset),
            _ => None,
        }
    }

    /// Attach the file name (reader errors).
    pub fn with_path(mut self, p: &Path) -> Self {
        match &mut self {
            BinError::Io { path, .. }
            | BinError::IsDirectory { path }
            | BinError::Empty { path, .. }
            | BinError::Truncated { path, .. }
            | BinError::SizeMismatch { path, .. }
            | BinError::TooManyFrames { path, .. }
            | BinError::WordOutOfRange { path, .. } => *path = Some(p.to_path_buf()),
            _ => {}
        }
        self
    }
}

/// How the words of complex samples are grouped in the file (docs/FORMATS.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum WordGrouping {
    /// `A0 A1 B0 B1`: two complex samples per four words, as the two LVDS lanes deliver them
    /// (docs/FORMATS.md; mmWave Studio's `adc_data.bin`). The default.
    #[default]
    LanePairs,
    /// `A0 B0 A1 B1`: one complex sample per two words, lanes de-interleaved (docs/FORMATS.md: the
    /// DCA1000 CLI with `reorderEnable`). Not chosen from the `.cfg`; select it explicitly.
    SampleInterleaved,
}

/// Everything needed to turn a frame into bytes and back: shape, format, word order, bit depth.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BinLayout {
    /// Cube shape.
    pub shape: FrameShape,
    /// Complex (I and Q words) or real-only (one word per sample).
    pub complex: bool,
    /// Word order of complex samples.
    pub iq_order: IqOrder,
    /// ADC bit depth (range check of every word).
    pub bits: AdcBits,
    /// Grouping of complex words.
    pub grouping: WordGrouping,
}

impl BinLayout {
    /// The layout a config implies; errors if a complex frame has an odd sample count.
    pub fn from_cfg(cfg: &RadarConfig) -> Result<Self, BinError> {
        let layout = BinLayout {
            shape: FrameShape::from(cfg),
            complex: cfg.adc.format.is_complex(),
            iq_order: cfg.iq_order(),
            bits: cfg.adc.bits,
            grouping: WordGrouping::LanePairs,
        };
        layout.check()?;
        Ok(layout)
    }

    fn check(&self) -> Result<(), BinError> {
        if self.complex
            && self.grouping == WordGrouping::LanePairs
            && !self.shape.len().is_multiple_of(2)
        {
            return Err(BinError::OddSampleCount {
                samples: self.shape.len(),
            });
        }
        Ok(())
    }

    /// Bytes of one frame: samples × (4 complex | 2 real).
    pub fn bytes_per_frame(&self) -> usize {
        self.shape.len() * if self.complex { 4 } else { 2 }
    }

    /// Decode one frame's bytes (`bytes.len()` must be [`Self::bytes_per_frame`]);
    /// `base_offset` is the stream offset of `bytes[0]`, for error messages.
    ///
    /// # Panics
    /// If `bytes` is not one frame long (every reader in this crate hands over whole frames;
    /// a stream cut short is [`BinError::Truncated`] before it gets here).
    pub fn decode(&self, bytes: &[u8], index: u64, base_offset: u64) -> Result<AdcFrame, BinError> {
        let mut frame = AdcFrame {
            index,
            shape: self.shape,
            data: Vec::new(),
        };
        self.decode_into(bytes, index, base_offset, &mut frame)?;
        Ok(frame)
    }

    /// [`Self::decode`] into `frame`, reusing its sample buffer (a reader decoding frame after
    /// frame then neither allocates nor zeroes 8 bytes per sample each time). On an error
    /// `frame`'s samples are unspecified.
    ///
    /// # Panics
    /// As [`Self::decode`].
    pub fn decode_into(
        &self,
        bytes: &[u8],
        index: u64,
        base_offset: u64,
        frame: &mut AdcFrame,
    ) -> Result<(), BinError> {
        // A hard check: a short slice would leave the reused buffer's tail from the last frame.
        assert_eq!(
            bytes.len(),
            self.bytes_per_frame(),
            "decode_into: one frame's bytes"
        );
        let (min, max) = (self.bits.min_count(), self.bits.max_count());
        let n = self.shape.len();
        frame.index = index;
        frame.shape = self.shape;
        let data = &mut frame.data;
        data.resize(n, Complex32::new(0.0, 0.0));
        // One pass: convert every word and fold the range check into a flag (no per-word
        // closure or branch); the error path below rescans in byte order for the first bad word.
        let word = |c: &[u8], i: usize| i16::from_le_bytes([c[2 * i], c[2 * i + 1]]);
        let in_range = |v: i16| ((v as i32) >= min) & ((v as i32) <= max);
        let swap = self.iq_order == IqOrder::QI;
        let sample = |a: i16, b: i16| {
            let (a, b) = (a as f32, b as f32);
            if swap {
                Complex32::new(b, a)
            } else {
                Complex32::new(a, b)
            }
        };
        let mut ok = true;
        if self.complex {
            match self.grouping {
                WordGrouping::LanePairs => {
                    for (c, d) in bytes.chunks_exact(8).zip(data.chunks_exact_mut(2)) {
                        let (a0, a1, b0, b1) = (word(c, 0), word(c, 1), word(c, 2), word(c, 3));
                        ok &= in_range(a0) & in_range(a1) & in_range(b0) & in_range(b1);
                        d[0] = sample(a0, b0);
                        d[1] = sample(a1, b1);
                    }
                }
                WordGrouping::SampleInterleaved => {
                    for (c, d) in bytes.chunks_exact(4).zip(data.iter_mut()) {
                        let (a, b) = (word(c, 0), word(c, 1));
                        ok &= in_range(a) & in_range(b);
                        *d = sample(a, b);
                    }
                }
            }
        } else {
            for (c, d) in bytes.chunks_exact(2).zip(data.iter_mut()) {
                let v = word(c, 0);
                ok &= in_range(v);
                *d = Complex32::new(v as f32, 0.0);
            }
        }
        if !ok {
            for (w, c) in bytes.chunks_exact(2).enumerate() {
                let v = i16::from_le_bytes([c[0], c[1]]);
                if !in_range(v) {
                    return Err(BinError::WordOutOfRange {
                        path: None,
                        offset: base_offset + 2 * w as u64,
                        value: v,
                        bits: self.bits.bits(),
                        min,
                        max,
                    });
                }
            }
        }
        Ok(())
    }

    /// Encode one frame into `out` (cleared first). Refuses non-integer or out-of-range
    /// samples, and a non-zero Q in real-only format; nothing is clamped.
    pub fn encode(&self, frame: &AdcFrame, out: &mut Vec<u8>) -> Result<(), BinError> {
        if frame.shape != self.shape || frame.data.len() != self.shape.len() {
            return Err(BinError::ShapeMismatch {
                frame: frame.index,
                expected: self.shape,
                got: frame.shape,
            });
        }
        out.clear();
        out.reserve(self.bytes_per_frame());
        let (min, max) = (self.bits.min_count(), self.bits.max_count());
        let bad = |i: usize, part: &'static str, value: f32, why: String| {
            let sh = &self.shape;
            BinError::BadSample {
                frame: frame.index,
                loop_idx: i / (sh.chirps * sh.rx * sh.samples),
                chirp: i / (sh.rx * sh.samples) % sh.chirps,
                rx: i / sh.samples % sh.rx,
                sample: i % sh.samples,
                part,
                value,
                why,
            }
        };
        let to_word = |i: usize, part: &'static str, v: f32| -> Result<[u8; 2], BinError> {
            if !v.is_finite() || v.fract() != 0.0 {
                return Err(bad(i, part, v, "is not an integer".into()));
            }
            if v < min as f32 || v > max as f32 {
                return Err(bad(
                    i,
                    part,
                    v,
                    format!(
                        "is outside the {}-bit range {min}..={max}",
                        self.bits.bits()
                    ),
                ));
            }
            Ok((v as i16).to_le_bytes())
        };
        let d = &frame.data;
        // Fast pass: every word by a float→int conversion and a round-trip check folded into a
        // flag (no per-word closure, no libm `trunc`); only a frame that fails is rescanned
        // sample by sample to name its first bad value.
        let (lo, hi) = (min, max);
        let mut ok = true;
        if self.complex {
            out.resize(self.bytes_per_frame(), 0);
            let swap = self.iq_order == IqOrder::QI;
            let ab = |v: &Complex32, ok: &mut bool| {
                let (i, oi) = word_of(v.re, lo, hi);
                let (q, oq) = word_of(v.im, lo, hi);
                *ok &= oi & oq;
                if swap { (q, i) } else { (i, q) }
            };
            match self.grouping {
                WordGrouping::LanePairs => {
                    for (o, s) in out.chunks_exact_mut(8).zip(d.chunks_exact(2)) {
                        let (a0, b0) = ab(&s[0], &mut ok);
                        let (a1, b1) = ab(&s[1], &mut ok);
                        o[0..2].copy_from_slice(&a0.to_le_bytes());
                        o[2..4].copy_from_slice(&a1.to_le_bytes());
                        o[4..6].copy_from_slice(&b0.to_le_bytes());
                        o[6..8].copy_from_slice(&b1.to_le_bytes());
                    }
                }
                WordGrouping::SampleInterleaved => {
                    for (o, s) in out.chunks_exact_mut(4).zip(d.iter()) {
                        let (a, b) = ab(s, &mut ok);
                        o[0..2].copy_from_slice(&a.to_le_bytes());
                        o[2..4].copy_from_slice(&b.to_le_bytes());
                    }
                }
            }
        } else {
            out.resize(self.bytes_per_frame(), 0);
            for (o, s) in out.chunks_exact_mut(2).zip(d.iter()) {
                let (i, oi) = word_of(s.re, lo, hi);
                ok &= oi & (s.im == 0.0);
                o.copy_from_slice(&i.to_le_bytes());
            }
        }
        if ok {
            return Ok(());
        }
        // Error path, in sample order: I then Q (complex); Q ≠ 0 then I (real).
        if self.complex {
            for (k, v) in d.iter().enumerate() {
                to_word(k, "I", v.re)?;
                to_word(k, "Q", v.im)?;
            }
        } else {
            for (i, s) in d.iter().enumerate() {
                if s.im != 0.0 {
                    return Err(bad(i, "Q", s.im, "must be 0 in real-only format".into()));
                }
                to_word(i, "I", s.re)?;
            }
        }
        unreachable!("a sample failed the fast check but passes the exact one")
    }
}

/// `v` as a word if it is an integer in `lo..=hi`: a float→int conversion (no libm `trunc`),
/// exact for |v| < 2²⁴; NaN saturates to 0 and ±∞ to the i32 limits, and both fail the round
/// trip `i as f32 == v`.
#[inline(always)]
fn word_of(v: f32, lo: i32, hi: i32) -> (i16, bool) {
    let i = v as i32;
    ((i as i16), (i as f32 == v) & (i >= lo) & (i <= hi))
}

/// A last frame cut short: the normal end of a capture that was stopped mid-frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PartialFrame {
    /// Index the frame would have had.
    pub frame: u64,
    /// Byte offset where it starts.
    pub offset: u64,
    /// Bytes present.
    pub got: u64,
    /// Bytes per frame.
    pub expected: u64,
}

impl std::fmt::Display for PartialFrame {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "the last frame (frame {}, at byte offset {}) is cut short: {} of {} bytes",
            self.frame, self.offset, self.got, self.expected
        )
    }
}

/// Streaming `.bin` reader: an iterator of frames with memory bounded by one frame.
///
/// After the first error the iterator ends. A stream that ends inside a frame yields every
/// whole frame and then ends; [`BinReader::partial_frame`] says where the cut-off frame starts
/// and how long it is. In strict mode ([`BinReader::strict`]) that frame is an error instead,
/// [`BinError::Truncated`].
pub struct BinReader<R: Read> {
    r: R,
    layout: BinLayout,
    path: Option<PathBuf>,
    buf: Vec<u8>,
    next_index: u64,
    offset: u64,
    done: bool,
    strict: bool,
    offset_binary: bool,
    partial: Option<PartialFrame>,
    check: Option<OffsetBinaryCheck>,
    /// The sample buffer of a frame handed back ([`BinReader::recycle`]), which the next
    /// frame reuses (empty: none).
    spare: Vec<Complex32>,
}

impl<R: Read> BinReader<R> {
    /// Hand a frame this reader gave out back to it: the next frame is decoded into its
    /// buffer instead of a new one (`egoradar estimate` reads a capture this way).
    pub fn recycle(&mut self, frame: AdcFrame) {
        self.spare = frame.data;
    }

    /// Read frames of `cfg`'s layout from any byte stream (no up-front length check).
    pub fn new(r: R, cfg: &RadarConfig) -> Result<Self, BinError> {
        Ok(Self::with_layout(r, BinLayout::from_cfg(cfg)?))
    }

    /// Read frames of an explicit layout.
    pub fn with_layout(r: R, layout: BinLayout) -> Self {
        BinReader {
            r,
            layout,
            path: None,
            buf: vec![0; layout.bytes_per_frame()],
            next_index: 0,
            offset: 0,
            done: false,
            strict: false,
            offset_binary: false,
            partial: None,
            check: None,
            spare: Vec::new(),
        }
    }

    /// The layout frames are decoded with.
    pub fn layout(&self) -> &BinLayout {
        &self.layout
    }

    /// Strict mode: a last frame cut short is an error ([`BinError::Truncated`]).
    pub fn strict(mut self, on: bool) -> Self {
        self.strict = on;
        self
    }

    /// Read the words as offset binary (`u = v + 2^(bits−1)`), converting them to two's
    /// complement before decoding.
    pub fn offset_binary(mut self, on: bool) -> Self {
        self.offset_binary = on;
        self
    }

    /// The last frame cut short, once the reader has reached it (known at once for a file
    /// opened with [`BinReader::open`]).
    pub fn partial_frame(&self) -> Option<PartialFrame> {
        self.partial
    }

    /// Mean word magnitudes of the first frame read both ways (`None` before it is read, or
    /// when reading as offset binary).
    pub fn offset_binary_check(&self) -> Option<OffsetBinaryCheck> {
        self.check
    }

    fn fill(&mut self) -> Result<usize, BinError> {
        let mut got = 0;
        while got < self.buf.len() {
            match self.r.read(&mut self.buf[got..]) {
                Ok(0) => break,
                Ok(k) => got += k,
                Err(e) if e.kind() == ErrorKind::Interrupted => {}
                Err(e) => {
                    return Err(BinError::Io {
                        path: None,
                        offset: self.offset + got as u64,
                        msg: e.to_string(),
                    });
                }
            }
        }
        Ok(got)
    }

    fn next_frame(&mut self) -> Option<Result<AdcFrame, BinError>> {
        if self.done || self.buf.is_empty() {
            return None;
        }
        let got = match self.fill() {
            Ok(g) => g,
            Err(e) => {
                self.done = true;
                return Some(Err(e));
            }
        };
        if got == 0 {
            self.done = true;
            return None;
        }
        if got < self.buf.len() {
            self.done = true;
            let p = PartialFrame {
                frame: self.next_index,
                offset: self.offset,
                got: got as u64,
                expected: self.buf.len() as u64,
            };
            self.partial = Some(p);
            if !self.strict {
                return None;
            }
            return Some(Err(BinError::Truncated {
                path: None,
                frame: p.frame,
                offset: p.offset,
                got: p.got,
                expected: p.expected,
            }));
        }
        if self.offset_binary {
            offset_binary_to_twos_complement(&mut self.buf, self.layout.bits);
        } else if self.check.is_none() {
            self.check = Some(OffsetBinaryCheck::of(&self.buf, self.layout.bits));
        }
        let mut frame = AdcFrame {
            index: self.next_index,
            shape: self.layout.shape,
            data: std::mem::take(&mut self.spare),
        };
        let r = self
            .layout
            .decode_into(&self.buf, self.next_index, self.offset, &mut frame)
            .map(|()| frame);
        if r.is_err() {
            self.done = true;
        }
        self.next_index += 1;
        self.offset += got as u64;
        Some(r)
    }
}

impl BinReader<BufReader<File>> {
    /// Open a capture file, checking up front that it holds no more whole frames than
    /// `frameCfg numFrames` (when that is not 0). A last frame cut short is not an error: it is
    /// skipped and reported by [`BinReader::partial_frame`] (see [`BinReader::open_strict`]).
    pub fn open(path: impl AsRef<Path>, cfg: &RadarConfig) -> Result<Self, BinError> {
        Self::open_with(path, cfg, false)
    }

    /// Open a capture file whose length must be a whole number of frames
    /// ([`BinError::SizeMismatch`] otherwise), with the checks of [`BinReader::open`].
    pub fn open_strict(path: impl AsRef<Path>, cfg: &RadarConfig) -> Result<Self, BinError> {
        Self::open_with(path, cfg, true)
    }

    fn open_with(
        path: impl AsRef<Path>,
        cfg: &RadarConfig,
        strict: bool,
    ) -> Result<Self, BinError> {
        let path = path.as_ref();
        let layout = BinLayout::from_cfg(cfg)?;
        let io = |e: std::io::Error| BinError::Io {
            path: Some(path.to_path_buf()),
            offset: 0,
            msg: e.to_string(),
        };
        let f = File::open(path).map_err(io)?;
        let meta = f.metadata().map_err(io)?;
        let len = meta.len();
        let bpf = layout.bytes_per_frame() as u64;
        // A directory opens on Unix but is no capture; an empty regular file has no frame
        // (devices and FIFOs report length 0 and are read as streams).
        if meta.is_dir() {
            return Err(BinError::IsDirectory {
                path: Some(path.to_path_buf()),
            });
        }
        if meta.is_file() && len == 0 {
            return Err(BinError::Empty {
                path: Some(path.to_path_buf()),
                bytes_per_frame: bpf,
            });
        }
        let mut partial = None;
        if let Some(whole) = len.checked_div(bpf) {
            let rem = len % bpf;
            if rem != 0 && !strict {
                partial = Some(PartialFrame {
                    frame: whole,
                    offset: whole * bpf,
                    got: rem,
                    expected: bpf,
                });
            } else if rem != 0 {
                return Err(BinError::SizeMismatch {
                    path: Some(path.to_path_buf()),
                    len,
                    bytes_per_frame: bpf,
                    whole_frames: whole,
                    remainder: rem,
                    offset: whole * bpf,
                });
            }
            let nf = cfg.frame.num_frames as u64;
            if nf != 0 && whole > nf {
                return Err(BinError::TooManyFrames {
                    path: Some(path.to_path_buf()),
                    len,
                    bytes_per_frame: bpf,
                    frames: whole,
                    num_frames: nf,
                    offset: nf * bpf,
                });
            }
        }
        let mut r = BinReader::with_layout(BufReader::new(f), layout).strict(strict);
        r.path = Some(path.to_path_buf());
        r.partial = partial;
        Ok(r)
    }
}

impl<R: Read> Iterator for BinReader<R> {
    type Item = Result<AdcFrame, BinError>;
    fn next(&mut self) -> Option<Self::Item> {
        let r = self.next_frame()?;
        Some(match (&self.path, r) {
            (Some(p), Err(e)) => Err(e.with_path(p)),
            (_, r) => r,
        })
    }
}

/// Read a whole capture file into memory; its length must be a whole number of frames (see
/// [`BinReader::open_strict`] for the checks).
pub fn read_capture(path: impl AsRef<Path>, cfg: &RadarConfig) -> Result<Vec<AdcFrame>, BinError> {
    BinReader::open_strict(path, cfg)?.collect()
}

/// Streaming `.bin` writer: frames are checked completely before any of their bytes is written.
pub struct BinWriter<W: Write> {
    w: W,
    layout: BinLayout,
    buf: Vec<u8>,
    offset: u64,
    frames: u64,
}

impl<W: Write> BinWriter<W> {
    /// Write frames of `cfg`'s layout.
    pub fn new(w: W, cfg: &RadarConfig) -> Result<Self, BinError> {
        Ok(Self::with_layout(w, BinLayout::from_cfg(cfg)?))
    }

    /// Write frames of an explicit layout.
    pub fn with_layout(w: W, layout: BinLayout) -> Self {
        BinWriter {
            w,
            layout,
            buf: Vec::new(),
            offset: 0,
            frames: 0,
        }
    }

    /// Append one frame. On a [`BinError::BadSample`] or [`BinError::ShapeMismatch`] nothing
    /// of this frame has been written.
    pub fn write_frame(&mut self, frame: &AdcFrame) -> Result<(), BinError> {
        self.layout.encode(frame, &mut self.buf)?;
        self.w.write_all(&self.buf).map_err(|e| BinError::Io {
            path: None,
            offset: self.offset,
            msg: e.to_string(),
        })?;
        self.offset += self.buf.len() as u64;
        self.frames += 1;
        Ok(())
    }

    /// Frames written so far.
    pub fn frames_written(&self) -> u64 {
        self.frames
    }

    /// Flush and return the inner writer.
    pub fn finish(mut self) -> Result<W, BinError> {
        self.w.flush().map_err(|e| BinError::Io {
            path: None,
            offset: self.offset,
            msg: e.to_string(),
        })?;
        Ok(self.w)
    }
}
