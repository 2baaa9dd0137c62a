//! Writing a simulated capture directory exactly as a DCA1000 session leaves it, plus truth:
//! `adc_data.bin`, `radar.cfg`, `truth.csv`, `truth_chirps.csv`, `imu.csv`, `meta.json`.
//!
//! Every file is written under a temporary name (`.name.partial`) and renamed into place only
//! when the whole capture succeeded, `meta.json` last: an interrupted run leaves no file that
//! looks complete.
//!
//! Synthesis and writing overlap in a bounded pipeline: the calling thread synthesises frame
//! k + 1 while one writer thread encodes frame k into `adc_data.bin` and writes its truth rows;
//! frames pass through a channel of [`PIPELINE_DEPTH`] and come back for reuse, so memory is
//! bounded (at most `PIPELINE_DEPTH + 2` frames) and the files are byte for byte those of a
//! sequential loop. An error on either side stops both; the first error in frame order is
//! returned and nothing is renamed into place.

use egoradar_radar::{AdcFrame, BinWriter, FrameShape, write_imu_csv};
use egoradar_scene::{Scene, SimWorld};
use egoradar_signal::Synthesizer;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

pub(crate) use crate::truth_csv::{TRUTH_CHIRPS_CSV_HEADER, TRUTH_CSV_HEADER};

/// Frames queued between synthesis and the writer thread of [`write_capture`]: two let a
/// frame that writes slowly (a disk hiccup) not stall synthesis, and bound memory to four
/// frames (18 MB for the paper config).
pub(crate) const PIPELINE_DEPTH: usize = 2;

/// Largest `imu.csv` or `truth.csv` a reader of a capture reads (bytes): both are read whole
/// (≈ 60 B per IMU sample), so a larger one is refused rather than loaded.
pub const MAX_SIDECAR_BYTES: u64 = 256 << 20;

/// Why a capture could not be written.
#[derive(Debug, thiserror::Error)]
pub enum CaptureError {
    /// File system error on a named file.
    #[error("{path}: {source}")]
    Io {
        /// File.
        path: String,
        /// Cause.
        #[source]
        source: std::io::Error,
    },
    /// Synthesis failed.
    #[error("frame {frame}: {source}")]
    Signal {
        /// Frame index.
        frame: u64,
        /// Cause.
        #[source]
        source: egoradar_signal::SignalError,
    },
    /// The `.bin` writer refused a frame.
    #[error("adc_data.bin: {0}")]
    Bin(#[from] egoradar_radar::BinError),
    /// The scene cannot produce a DCA1000 capture.
    #[error("{0}")]
    Unsupported(String),
}

/// What a finished capture holds (also written as `meta.json`).
#[derive(Debug, Clone, serde::Serialize)]
pub struct CaptureMeta {
    /// `egoradar` version that wrote it.
    pub tool_version: String,
    /// Scene name.
    pub scene: String,
    /// FNV-1a 64 of the scene text and the radar cfg text, hex.
    pub scene_hash: String,
    /// Seed of every random process.
    pub seed: u64,
    /// Frames written.
    pub frames: u64,
    /// Bytes per frame in `adc_data.bin`.
    pub bytes_per_frame: usize,
    /// Complex samples clipped by the ADC, over the whole capture.
    pub clipped_samples: u64,
    /// Per-sample SNR of the strongest echo (dB): minimum, median and maximum over the frames
    /// whose SNR is finite; `null` when none is (thermal noise off makes it +∞, a frame without
    /// echoes −∞, neither of which JSON can hold).
    pub strongest_echo_snr_db: Option<[f64; 3]>,
    /// Frames with no echo at all (SNR −∞, left out of `strongest_echo_snr_db`).
    pub frames_without_echo: u64,
    /// Thermal-noise power per complex sample (counts²).
    pub noise_power_counts2: f64,
    /// Most echoes in one chirp.
    pub max_echoes_per_chirp: usize,
    /// The realism groups the world was built with (`Realism::describe`); absent for the
    /// `ideal` world.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub realism: Option<String>,
}

/// FNV-1a, 64 bit, over bytes (a stable content hash; not cryptographic).
pub(crate) fn fnv1a64(parts: &[&[u8]]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for p in parts {
        for &b in *p {
            h ^= b as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
        h ^= 0xff;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Files of one folder written under temporary names (`.NAME.partial`), renamed into place by
/// [`Staged::commit`] and removed when dropped uncommitted: an interrupted writer leaves no
/// file that looks complete.
/// Every staged file is also registered with the interrupt cleanup (`cleanup.rs`), so an interruption (SIGINT,
/// SIGTERM) removes it too.
pub struct Staged {
    dir: PathBuf,
    names: Vec<String>,
    /// Files of this writer's set that a commit removes when this run did not write them.
    owned: Vec<String>,
    _regs: Vec<crate::cleanup::Registration>,
    created_dir: Option<crate::cleanup::Registration>,
    committed: bool,
}

impl Staged {
    /// Nothing staged yet in `dir`.
    pub fn new(dir: &Path) -> Self {
        Staged {
            dir: dir.to_path_buf(),
            names: Vec::new(),
            owned: Vec::new(),
            _regs: Vec::new(),
            created_dir: None,
            committed: false,
        }
    }

    /// Nothing staged yet in `dir`, which is created (with its parents) if needed; a directory
    /// made here is removed again if the files are not committed (and on interruption).
    pub fn in_new_dir(dir: &Path) -> Result<Self, CaptureError> {
        let reg = crate::cleanup::created_dir(dir, || match std::fs::create_dir(dir) {
            Ok(()) => Ok(true),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists && dir.is_dir() => Ok(false),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                std::fs::create_dir_all(dir).map(|()| true)
            }
            Err(e) => Err(e),
        })
        .map_err(io_err(dir))?;
        let mut st = Staged::new(dir);
        st.created_dir = reg;
        Ok(st)
    }
    /// The temporary path of `name`.
    pub fn tmp(&self, name: &str) -> PathBuf {
        self.dir.join(format!(".{name}.partial"))
    }
    /// Create `name` under its temporary path.
    pub fn create(&mut self, name: &str) -> Result<BufWriter<File>, CaptureError> {
        let p = self.tmp(name);
        let (f, reg) = crate::cleanup::staged_file(&p, || File::create(&p)).map_err(|source| {
            CaptureError::Io {
                path: p.display().to_string(),
                source,
            }
        })?;
        self.names.push(name.to_string());
        self._regs.push(reg);
        Ok(BufWriter::new(f))
    }
    /// `name` belongs to this writer's set of files although this run may not write it (an
    /// optional output): a commit without it removes a previous run's `name` from the folder,
    /// so a folder never mixes two runs.
    pub fn owns(&mut self, name: &str) {
        self.owned.push(name.to_string());
    }
    /// Rename every staged file into place (and remove the owned files not written).
    pub fn commit(mut self) -> Result<(), CaptureError> {
        for name in self.owned.iter().filter(|n| !self.names.contains(n)) {
            let p = self.dir.join(name);
            match std::fs::remove_file(&p) {
                Ok(()) => {}
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                Err(source) => {
                    return Err(CaptureError::Io {
                        path: p.display().to_string(),
                        source,
                    });
                }
            }
        }
        for name in &self.names {
            let (from, to) = (self.tmp(name), self.dir.join(name));
            std::fs::rename(&from, &to).map_err(|source| CaptureError::Io {
                path: to.display().to_string(),
                source,
            })?;
        }
        self.committed = true;
        Ok(())
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if !self.committed {
            for name in &self.names {
                let _ = std::fs::remove_file(self.tmp(name));
            }
            if self.created_dir.is_some() {
                // Only if empty: anything else in it is not ours.
                let _ = std::fs::remove_dir(&self.dir);
            }
        }
    }
}

fn io_err(path: &Path) -> impl Fn(std::io::Error) -> CaptureError + '_ {
    move |source| CaptureError::Io {
        path: path.display().to_string(),
        source,
    }
}

fn finish(w: BufWriter<File>, path: &Path) -> Result<(), CaptureError> {
    let f = w.into_inner().map_err(|e| CaptureError::Io {
        path: path.display().to_string(),
        source: e.into_error(),
    })?;
    f.sync_all().map_err(io_err(path))
}

/// Simulate `frames` frames of `world` and write the capture directory `dir` (created if
/// needed, and removed again when the capture fails and it was made here). `on_frame(frame,
/// total)` is called on the calling thread after each frame is written, with the frame, in
/// frame order. Synthesis of the next frames overlaps the writing (module docs).
pub fn write_capture(
    scene: &Scene,
    world: &SimWorld,
    dir: &Path,
    frames: u64,
    seed: u64,
    on_frame: &mut dyn FnMut(&AdcFrame, u64),
) -> Result<CaptureMeta, CaptureError> {
    let cfg = world.radar_config();
    if !scene.spec.signal.adc {
        return Err(CaptureError::Unsupported(format!(
            "{}: [signal] adc = false gives non-integer samples; a DCA1000 .bin needs the ADC on",
            scene.name
        )));
    }
    let synth = Synthesizer::new(cfg, &scene.signal_settings())
        .map_err(|source| CaptureError::Signal { frame: 0, source })?;
    let mut st = Staged::in_new_dir(dir)?;
    // Written only in a world with motion-capture truth.
    st.owns("truth_mocap.csv");
    let cfg_text = cfg.to_cfg_string();
    let mut cfg_w = st.create("radar.cfg")?;
    let p_cfg = st.tmp("radar.cfg");
    cfg_w
        .write_all(cfg_text.as_bytes())
        .map_err(io_err(&p_cfg))?;
    finish(cfg_w, &p_cfg)?;

    let p_bin = st.tmp("adc_data.bin");
    let bin = BinWriter::new(st.create("adc_data.bin")?, cfg)?;
    let p_truth = st.tmp("truth.csv");
    let mut truth = st.create("truth.csv")?;
    writeln!(truth, "{TRUTH_CSV_HEADER}").map_err(io_err(&p_truth))?;
    let p_chirps = st.tmp("truth_chirps.csv");
    let mut chirps = st.create("truth_chirps.csv")?;
    writeln!(chirps, "{TRUTH_CHIRPS_CSV_HEADER}").map_err(io_err(&p_chirps))?;

    let shape = FrameShape::from(cfg);
    let mut clipped = 0u64;
    let mut snrs = Vec::with_capacity(frames as usize);
    let mut max_echoes = 0usize;
    let mut noise = 0.0;
    // The bounded pipeline (module docs): this thread synthesises frame k + 1 while a writer
    // thread encodes and writes frame k with its truth rows. Frames go to the writer through a
    // channel of `PIPELINE_DEPTH` and come back (written) for `on_frame` and reuse, so at most
    // `PIPELINE_DEPTH + 2` frames exist. The bytes are those of the sequential loop: one writer,
    // frames in order.
    let (pt, pc) = (&p_truth, &p_chirps);
    let (bin, truth, chirps) = std::thread::scope(|sc| {
        let (to_writer, written_rx) = std::sync::mpsc::sync_channel::<AdcFrame>(PIPELINE_DEPTH);
        let (back_tx, back) = std::sync::mpsc::channel::<AdcFrame>();
        let writer = sc.spawn(move || -> Result<_, CaptureError> {
            let (mut bin, mut truth, mut chirps) = (bin, truth, chirps);
            for frame in written_rx {
                let f = frame.index;
                bin.write_frame(&frame)?;
                crate::truth_csv::write_frame_row(&mut truth, &world.frame_truth(f))
                    .map_err(io_err(pt))?;
                for l in 0..shape.loops {
                    for c in 0..shape.chirps {
                        crate::truth_csv::write_chirp_row(
                            &mut chirps,
                            f,
                            l,
                            c,
                            &world.chirp_truth(f, l, c),
                        )
                        .map_err(io_err(pc))?;
                    }
                }
                // The synthesis side may have stopped (its own error): nothing to hand back to.
                let _ = back_tx.send(frame);
            }
            Ok((bin, truth, chirps))
        });
        let mut made = 0usize;
        let mut spare: Vec<AdcFrame> = Vec::new();
        let mut synth_err = None;
        for f in 0..frames {
            // Frames written so far, in order: report them, keep their buffers.
            while let Ok(done) = back.try_recv() {
                on_frame(&done, frames);
                spare.push(done);
            }
            let mut frame = match spare.pop() {
                Some(fr) => fr,
                None if made < PIPELINE_DEPTH + 2 => {
                    made += 1;
                    AdcFrame::zeros(f, shape)
                }
                None => match back.recv() {
                    Ok(done) => {
                        on_frame(&done, frames);
                        done
                    }
                    Err(_) => break, // the writer stopped on an error
                },
            };
            frame.index = f;
            match synth.synthesize_frame(f, world, seed, &mut frame) {
                Ok(stats) => {
                    clipped += stats.clipped_samples;
                    snrs.push(stats.strongest_echo_snr_db);
                    max_echoes = max_echoes.max(stats.max_echoes_per_chirp);
                    noise = stats.noise_power_counts2;
                }
                Err(source) => {
                    synth_err = Some(CaptureError::Signal { frame: f, source });
                    break;
                }
            }
            if to_writer.send(frame).is_err() {
                break; // the writer stopped on an error
            }
        }
        drop(to_writer);
        // The writer finishes what it was given (every frame before a synthesis error, as the
        // sequential loop wrote them), then hangs up.
        while let Ok(done) = back.recv() {
            on_frame(&done, frames);
        }
        let written = match writer.join() {
            Ok(r) => r,
            Err(panic) => std::panic::resume_unwind(panic),
        };
        // An error of the writer is of an earlier frame than a synthesis error.
        match (written, synth_err) {
            (Err(e), _) | (Ok(_), Some(e)) => Err(e),
            (Ok(w), None) => Ok(w),
        }
    })?;
    finish(bin.finish()?, &p_bin)?;
    finish(truth, &p_truth)?;
    finish(chirps, &p_chirps)?;

    let t_end = cfg.frame_period_s() * frames as f64;
    let samples = world.imu_samples(0.0, t_end);
    let p_imu = st.tmp("imu.csv");
    let mut imu_w = st.create("imu.csv")?;
    write_imu_csv(&mut imu_w, &samples).map_err(io_err(&p_imu))?;
    finish(imu_w, &p_imu)?;
    // The motion-capture channel, when the realism has one: its record over the frames.
    let mocap: Vec<_> = world
        .mocap_samples()
        .into_iter()
        .filter(|s| s.t_s < t_end)
        .collect();
    if !mocap.is_empty() {
        let p_m = st.tmp("truth_mocap.csv");
        let mut w = st.create("truth_mocap.csv")?;
        writeln!(w, "{}", crate::truth_csv::TRUTH_MOCAP_CSV_HEADER).map_err(io_err(&p_m))?;
        for s in &mocap {
            crate::truth_csv::write_mocap_row(&mut w, s).map_err(io_err(&p_m))?;
        }
        finish(w, &p_m)?;
    }

    let frames_without_echo = snrs.iter().filter(|s| **s == f64::NEG_INFINITY).count() as u64;
    let mut sorted: Vec<f64> = snrs.iter().copied().filter(|s| s.is_finite()).collect();
    sorted.sort_by(f64::total_cmp);
    let pick = |q: f64| crate::metrics::percentile_sorted(&sorted, q);
    let meta = CaptureMeta {
        tool_version: env!("CARGO_PKG_VERSION").to_string(),
        scene: scene.name.clone(),
        scene_hash: format!(
            "{:016x}",
            fnv1a64(&[scene.source_text().as_bytes(), cfg_text.as_bytes()])
        ),
        seed,
        frames,
        bytes_per_frame: cfg.bytes_per_frame(),
        clipped_samples: clipped,
        strongest_echo_snr_db: match (pick(0.0), pick(0.5), pick(1.0)) {
            (Some(lo), Some(mid), Some(hi)) => Some([lo, mid, hi]),
            _ => None,
        },
        frames_without_echo,
        noise_power_counts2: noise,
        max_echoes_per_chirp: max_echoes,
        realism: (!scene.realism.is_ideal()).then(|| scene.realism.describe()),
    };
    let p_meta = st.tmp("meta.json");
    let mut meta_w = st.create("meta.json")?;
    serde_json::to_writer_pretty(&mut meta_w, &meta).map_err(|e| CaptureError::Io {
        path: p_meta.display().to_string(),
        source: e.into(),
    })?;
    finish(meta_w, &p_meta)?;
    st.commit()?;
    Ok(meta)
}
