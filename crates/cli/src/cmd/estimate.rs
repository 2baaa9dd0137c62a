//! `egoradar estimate DIR [--method NAME[,NAME…]|all] [--out FILE.csv] [--rerun FILE.rrd]`: run
//! speed estimators on a capture (`adc_data.bin` + `radar.cfg`, optional `imu.csv` and
//! `truth.csv`), on `--bin F --cfg F`, or straight from packets (`--pcap F`, `--raw0 F` or
//! `--udp-dir D`, with `--cfg F`). Writes one CSV row per frame and method; with `truth.csv`,
//! prints the MAE per method at the end, against the frame-mean 3-D speed. `--rerun` also
//! records every frame (the front end's view, every method's estimate or reason, truth and
//! errors when known).
//!
//! A last frame cut short (the normal end of a real capture) is skipped with one warning;
//! `--strict` makes it an error.

use super::convert::{PacketArgs, load_cfg, open_frames, warn_offset_binary};
use crate::fail::bad_input;
use anyhow::Context;
use clap::Args;
use egoradar_bench::{MAX_SIDECAR_BYTES, RunRecorder, StagedCapture, TruthRow, read_truth_csv};
use egoradar_estimator::{
    FramePipeline, MethodSettings, MotionPrior, SpeedEstimator, make_estimator_with,
};
use egoradar_radar::read_imu_csv;
use egoradar_radar::{
    AdcFrame, BinLayout, BinReader, ImuSample, OffsetBinaryCheck, PacketFrames, RadarConfig,
    offset_binary_to_twos_complement,
};
use std::collections::BTreeMap;
use std::io::{BufReader, Write};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, Sender, channel, sync_channel};
use std::thread::JoinHandle;

/// The CSV header of `estimate`'s output.
pub const HEADER: &str = "frame,method,speed_m_s,sigma_speed_m_s,vx_m_s,vy_m_s,vz_m_s,heading_rad,n_static,dspeed_dvz,status";

/// `estimate` arguments.
#[derive(Args)]
pub struct EstimateArgs {
    /// Capture directory holding `adc_data.bin` and `radar.cfg` (optional `imu.csv`, `truth.csv`).
    dir: Option<PathBuf>,
    /// The `.bin` file (instead of DIR/adc_data.bin).
    #[arg(long, conflicts_with_all = ["pcap", "raw0", "udp_dir"])]
    bin: Option<PathBuf>,
    /// Read DCA1000 packets instead of a `.bin` (with `--cfg`, or DIR/radar.cfg).
    #[command(flatten)]
    packets: PacketArgs,
    /// A last frame cut short is an error (exit 2) instead of a warning.
    #[arg(long)]
    strict: bool,
    /// The ADC words are offset binary (`u = v + 2^(bits−1)`): convert them first.
    #[arg(long)]
    offset_binary: bool,
    /// The board, when the cfg does not tell (iwr1843boost, xwr1642boost, xwr6843isk).
    #[arg(long)]
    device: Option<String>,
    /// The `.cfg` file (instead of DIR/radar.cfg).
    #[arg(long)]
    cfg: Option<PathBuf>,
    /// Methods, comma-separated, or `all`.
    #[arg(long, default_value = "all")]
    method: String,
    /// Write the CSV here instead of stdout (under `.NAME.partial`, renamed into place once
    /// every frame is done; removed on failure).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Known heading of the platform's travel (degrees from boresight toward +x).
    #[arg(long, conflicts_with = "axis_prior_deg")]
    heading_prior_deg: Option<f64>,
    /// Known axis of a non-holonomic platform's travel, forward or reversing (degrees from
    /// boresight toward +x: a UGV's body x axis in the radar frame, i.e. the mount's yaw).
    #[arg(long)]
    axis_prior_deg: Option<f64>,
    /// `radartrack` segments each frame alone, as the paper does, instead of with the temporal
    /// segmentation (static points confirmed by their drift over the last frames).
    #[arg(long)]
    paper_segmentation: bool,
    /// Seed of the randomised methods (kellner).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// A known radar velocity at the first IMU sample, `vx,vy,vz` (m/s, radar frame): `imu`
    /// then starts from it instead of the radar's first fixes (docs/PHYSICS.md §6).
    #[arg(long, value_name = "VX,VY,VZ", value_parser = parse_vec3)]
    imu_start_velocity: Option<[f64; 3]>,
    /// Also write a rerun recording (`.rrd`) of every frame: point cloud, heatmaps, each
    /// method's speed or no-estimate reason, and truth and errors when `truth.csv` is there.
    #[arg(long)]
    rerun: Option<PathBuf>,
    /// The front end's CFAR detector, shared by every method.
    #[arg(long, value_enum, default_value_t = super::Cfar::Doppler)]
    cfar: super::Cfar,
}

/// Read `truth.csv` with the capture writer's reader (`egoradar_bench::truth_csv`); a
/// malformed file is bad input.
fn read_truth(path: &Path) -> anyhow::Result<BTreeMap<u64, TruthRow>> {
    let f = std::fs::File::open(path).map_err(|e| bad_input(format!("{}: {e}", path.display())))?;
    Ok(read_truth_csv(
        BufReader::new(f),
        &path.display().to_string(),
    )?)
}

fn method_list(spec: &str) -> anyhow::Result<Vec<&'static str>> {
    egoradar_estimator::parse_method_list([spec]).map_err(|e| bad_input(format!("--method: {e}")))
}

/// `v` with six decimals, never `-0.000000` (a tiny negative rounds to plain zero).
pub fn fixed6(v: f64) -> String {
    let s = format!("{v:.6}");
    match s.strip_prefix('-') {
        Some(rest) if rest.bytes().all(|b| b == b'0' || b == b'.') => rest.to_string(),
        _ => s,
    }
}

fn fmt_opt(x: Option<f64>) -> String {
    x.filter(|v| v.is_finite()).map_or(String::new(), fixed6)
}

/// Frames of a `.bin` or of reassembled packets, with their indices from 0.
enum Frames {
    Bin {
        reader: BinReader<BufReader<std::fs::File>>,
        path: PathBuf,
        checked: bool,
    },
    Packets {
        frames: Box<PacketFrames>,
        layout: BinLayout,
        path: PathBuf,
        first: Option<u64>,
        offset_binary: bool,
        strict: bool,
        checked: bool,
        cut: Option<String>,
    },
}

impl Frames {
    fn next_frame(&mut self, cfg: &RadarConfig) -> Option<anyhow::Result<AdcFrame>> {
        match self {
            Frames::Bin {
                reader,
                path,
                checked,
            } => {
                let r = reader.next()?;
                if !*checked {
                    *checked = true;
                    if let Some(c) = reader.offset_binary_check() {
                        warn_offset_binary(path, c, cfg);
                    }
                }
                Some(r.map_err(bad_input))
            }
            Frames::Packets {
                frames,
                layout,
                path,
                first,
                offset_binary,
                strict,
                checked,
                cut,
            } => {
                let mut f = match frames.next()? {
                    Ok(f) => f,
                    Err(e) => return Some(Err(bad_input(format!("{}: {e}", path.display())))),
                };
                let rel = f.index - *first.get_or_insert(f.index);
                let n = f.received_len();
                if frames.is_finished() && n < f.bytes.len() {
                    let msg = format!(
                        "{}: the last frame (frame {rel}) is cut short: {n} of {} bytes arrived",
                        path.display(),
                        f.bytes.len()
                    );
                    if *strict {
                        return Some(Err(bad_input(format!("{msg} (--strict)"))));
                    }
                    *cut = Some(msg);
                    return None;
                }
                if *offset_binary {
                    offset_binary_to_twos_complement(&mut f.bytes, cfg.adc().bits);
                } else if !*checked {
                    warn_offset_binary(path, OffsetBinaryCheck::of(&f.bytes, cfg.adc().bits), cfg);
                }
                *checked = true;
                Some(
                    layout
                        .decode(&f.bytes, rel, rel * f.bytes.len() as u64)
                        .map_err(|e| {
                            bad_input(format!("{}: reassembled stream: {e}", path.display()))
                        }),
                )
            }
        }
    }

    /// Hand a frame back for the next one's buffer (a `.bin` reader reuses it).
    fn recycle(&mut self, frame: AdcFrame) {
        if let Frames::Bin { reader, .. } = self {
            reader.recycle(frame);
        }
    }

    /// The one warning about a last frame cut short, if there was one.
    fn cut_short(&self) -> Option<String> {
        match self {
            Frames::Bin { reader, path, .. } => reader.partial_frame().map(|p| {
                format!(
                    "{}: {p}; it is skipped (--strict makes this an error)",
                    path.display()
                )
            }),
            Frames::Packets { cut, .. } => cut
                .as_ref()
                .map(|m| format!("{m}; it is skipped (--strict makes this an error)")),
        }
    }
}

/// The capture read and decoded one frame ahead on a thread of its own, while the estimators
/// work on the frame before (`docs/PERFORMANCE.md`, "`estimate` end to end, Stop 20"). Frames
/// come out in order and an error in its place, after the frames before it; the reader stops
/// at the first error. A frame handed back ([`ReadAhead::recycle`]) lends its buffer to a later
/// frame, and the reader decodes only while fewer than two frames are out, so at most two
/// exist: one being estimated, one queued or being decoded.
/// On one core (the process's CPU affinity, `available_parallelism`) the frames are read in
/// line instead: there the hand-over between two threads costs more than it saves.
enum ReadAhead {
    /// One core: the frames are read in line.
    Inline(Frames, RadarConfig),
    /// A reader thread.
    Thread(Reader),
}

/// The reader thread's ends of the two channels, and its frame source once it has ended.
///
/// Dropped on an early return (an error of the estimating side), the fields go in order: both
/// channels close, so the reader's next send or wait fails and it ends, and the handle is let
/// go without waiting for it — the reader may be blocked in a read of a stream (`--bin` a FIFO
/// whose writer paused), and the command is ending with the error; the thread ends with the
/// process.
struct Reader {
    rx: Option<Receiver<anyhow::Result<AdcFrame>>>,
    back: Option<Sender<AdcFrame>>,
    handle: Option<JoinHandle<Frames>>,
    ended: Option<Frames>,
}

impl ReadAhead {
    fn start(mut frames: Frames, cfg: RadarConfig) -> anyhow::Result<Self> {
        if std::thread::available_parallelism().map_or(1, |n| n.get()) < 2 {
            return Ok(ReadAhead::Inline(frames, cfg));
        }
        let (tx, rx) = sync_channel(1);
        let (back, back_rx) = channel::<AdcFrame>();
        let handle = std::thread::Builder::new()
            .name("estimate-reader".into())
            .spawn(move || {
                // Frames sent and not yet handed back: the one queued and the one estimated.
                let mut out = 0usize;
                loop {
                    // With two out, wait for one back rather than decode into fresh memory.
                    let back = if out >= 2 {
                        back_rx.recv().ok()
                    } else {
                        back_rx.try_recv().ok()
                    };
                    if let Some(b) = back {
                        out -= 1;
                        frames.recycle(b);
                    } else if out >= 2 {
                        break; // the estimating side has stopped
                    }
                    let Some(r) = frames.next_frame(&cfg) else {
                        break;
                    };
                    let stop = r.is_err();
                    out += usize::from(r.is_ok());
                    // A closed channel: the estimating side has stopped (an error of its own).
                    if tx.send(r).is_err() || stop {
                        break;
                    }
                }
                frames
            })
            .context("starting the capture reader thread")?;
        Ok(ReadAhead::Thread(Reader {
            rx: Some(rx),
            back: Some(back),
            handle: Some(handle),
            ended: None,
        }))
    }

    /// The next frame, or `None` at the end of the capture.
    fn next_frame(&mut self) -> Option<anyhow::Result<AdcFrame>> {
        let t = match self {
            ReadAhead::Inline(frames, cfg) => return frames.next_frame(cfg),
            ReadAhead::Thread(t) => t,
        };
        match t.rx.as_ref()?.recv() {
            Ok(r) => Some(r),
            // The reader has ended: take its frame source back now, so that a panic on its
            // thread surfaces here, before anything is written as if the capture had ended.
            Err(_) => {
                if let Some(h) = t.handle.take() {
                    t.ended = Some(h.join().unwrap_or_else(|p| std::panic::resume_unwind(p)));
                }
                None
            }
        }
    }

    /// Hand a frame back for a later frame's buffer.
    fn recycle(&mut self, frame: AdcFrame) {
        match self {
            ReadAhead::Inline(frames, _) => frames.recycle(frame),
            // The reader may have finished already; the buffer is then simply dropped.
            ReadAhead::Thread(t) => {
                if let Some(b) = &t.back {
                    let _ = b.send(frame);
                }
            }
        }
    }

    /// The frame source back, once [`Self::next_frame`] has returned `None` (for
    /// `cut_short`); before that, close the queue and wait for the reader. A panic on the reader
    /// thread is resumed.
    fn finish(self) -> Frames {
        let mut t = match self {
            ReadAhead::Inline(frames, _) => return frames,
            ReadAhead::Thread(t) => t,
        };
        if let Some(frames) = t.ended.take() {
            return frames;
        }
        t.rx = None;
        t.back = None;
        let h = t.handle.take().expect("the reader is joined once");
        h.join().unwrap_or_else(|p| std::panic::resume_unwind(p))
    }
}

/// Run `estimate`.
pub fn run(a: EstimateArgs) -> anyhow::Result<()> {
    let packet_input = a.packets.input();
    let (bin, cfg_path) = match (&a.dir, &a.bin, &a.cfg, &packet_input) {
        (_, _, Some(c), Some(_)) => (PathBuf::new(), c.clone()),
        (Some(d), _, None, Some(_)) => (PathBuf::new(), d.join("radar.cfg")),
        (None, _, None, Some(_)) => {
            return Err(bad_input(
                "--pcap, --raw0 and --udp-dir need --cfg F (or a DIR holding radar.cfg)",
            ));
        }
        (_, Some(b), Some(c), None) => (b.clone(), c.clone()),
        (Some(d), b, c, None) => (
            b.clone().unwrap_or_else(|| d.join("adc_data.bin")),
            c.clone().unwrap_or_else(|| d.join("radar.cfg")),
        ),
        _ => {
            return Err(bad_input(
                "give a capture DIR, both --bin F and --cfg F, or --pcap/--raw0/--udp-dir with --cfg F",
            ));
        }
    };
    let methods = method_list(&a.method)?;
    let cfg = load_cfg(&cfg_path, a.device.as_deref())?;
    let side = |name: &str| a.dir.as_ref().map(|d| d.join(name)).filter(|p| p.exists());
    for name in ["imu.csv", "truth.csv"] {
        if let Some(p) = side(name)
            && std::fs::metadata(&p).is_ok_and(|m| m.len() > MAX_SIDECAR_BYTES)
        {
            return Err(bad_input(format!(
                "{}: larger than {MAX_SIDECAR_BYTES} bytes, the most a capture's {name} may hold",
                p.display()
            )));
        }
    }
    let imu: Vec<ImuSample> = match side("imu.csv") {
        Some(p) => {
            let f =
                std::fs::File::open(&p).map_err(|e| bad_input(format!("{}: {e}", p.display())))?;
            read_imu_csv(BufReader::new(f))
                .map_err(|e| bad_input(format!("{}: {e}", p.display())))?
        }
        None => Vec::new(),
    };
    let truth = side("truth.csv").map(|p| read_truth(&p)).transpose()?;
    let frames = match &packet_input {
        Some(input) => Frames::Packets {
            frames: Box::new(open_frames(input, &cfg, 2)?),
            layout: BinLayout::from_cfg(&cfg).map_err(bad_input)?,
            path: input.path().to_path_buf(),
            first: None,
            offset_binary: a.offset_binary,
            strict: a.strict,
            checked: false,
            cut: None,
        },
        None => {
            let r = if a.strict {
                BinReader::open_strict(&bin, &cfg)
            } else {
                BinReader::open(&bin, &cfg)
            };
            Frames::Bin {
                reader: r.map_err(bad_input)?.offset_binary(a.offset_binary),
                path: bin.clone(),
                checked: a.offset_binary,
            }
        }
    };
    let ests: Vec<Box<dyn SpeedEstimator>> = methods
        .iter()
        .map(|m| match (*m, a.imu_start_velocity) {
            ("imu", Some(v)) => Box::new(egoradar_estimator::ImuIntegration::with_known_start(v))
                as Box<dyn SpeedEstimator>,
            _ => make_estimator_with(
                m,
                a.seed,
                MethodSettings {
                    paper_segmentation: a.paper_segmentation,
                },
            )
            .expect("names come from METHOD_NAMES"),
        })
        .collect();
    let mut pipeline = FramePipeline::new(&cfg, a.cfar.front_end(), ests)
        .map_err(|e| bad_input(format!("{}: {e}", cfg_path.display())))?;
    // Created after every input has been checked: bad input up front leaves no recording. It is
    // written under a staging name: finished, it is moved into place; dropped on an error path,
    // it is removed.
    let mut recorder = match &a.rerun {
        Some(p) => {
            if p.extension().is_none_or(|e| e != "rrd") {
                return Err(bad_input(format!(
                    "--rerun: '{}' must end in .rrd",
                    p.display()
                )));
            }
            Some(RunRecorder::create(p, None).map_err(|e| bad_input(format!("--rerun: {e}")))?)
        }
        None => None,
    };
    // `--out` is written under a temporary name and renamed into place only when every frame
    // is done; on any error the guard removes it, so no file at `--out` looks complete.
    // A destination that exists and is not a regular file (a device, a FIFO) is written as is.
    let special = |p: &Path| std::fs::metadata(p).is_ok_and(|m| !m.is_file());
    let mut partial = match a.out.as_deref().filter(|p| !special(p)) {
        Some(p) => {
            let name = p.file_name().map(|n| n.to_string_lossy().into_owned());
            let name =
                name.ok_or_else(|| bad_input(format!("--out {}: no file name", p.display())))?;
            let dir = p.parent().filter(|d| !d.as_os_str().is_empty());
            Some((StagedCapture::new(dir.unwrap_or(Path::new("."))), name))
        }
        None => None,
    };
    let mut out_w: Box<dyn Write> = match (&mut partial, &a.out) {
        // A failure names the file asked for, not its hidden temporary name.
        (Some((st, name)), Some(p)) => Box::new(st.create(name).map_err(|e| match e {
            egoradar_bench::CaptureError::Io { source, .. } => {
                anyhow::anyhow!("--out {}: {source}", p.display())
            }
            other => anyhow::Error::new(other),
        })?),
        (Some(_), None) => unreachable!("staged only with --out"),
        (None, Some(p)) => Box::new(std::io::BufWriter::new(
            std::fs::OpenOptions::new()
                .write(true)
                .open(p)
                .with_context(|| format!("opening {}", p.display()))?,
        )),
        (None, None) => Box::new(std::io::BufWriter::new(std::io::stdout().lock())),
    };
    // Write errors name their destination; on stdout a closed pipe ends quietly.
    let dest = a.out.as_ref().map(|p| p.display().to_string());
    let werr = |e: std::io::Error| match &dest {
        Some(p) => anyhow::anyhow!("writing {p}: {e}"),
        None => crate::out::stdout_error(e),
    };
    // The header goes out with the first frame, so that a capture refused at its first frame
    // leaves stdout empty.
    let mut frames_read = 0u64;
    for (flag, x) in [
        ("--heading-prior-deg", a.heading_prior_deg),
        ("--axis-prior-deg", a.axis_prior_deg),
    ] {
        if let Some(x) = x
            && !x.is_finite()
        {
            return Err(bad_input(format!("{flag}: {x} is not a finite angle")));
        }
    }
    let prior = match (a.heading_prior_deg, a.axis_prior_deg) {
        (Some(h), _) => Some(MotionPrior::Heading(h.to_radians())),
        (None, Some(x)) => Some(MotionPrior::Axis(x.to_radians())),
        (None, None) => None,
    };
    // (sum of |error|, frames with an estimate and truth, frames)
    let mut err: Vec<(f64, usize, usize)> = vec![(0.0, 0, 0); methods.len()];
    // The frames read, against truth.csv's rows at the end.
    let mut seen = std::collections::BTreeSet::new();
    let mut frames = ReadAhead::start(frames, cfg.clone())?;
    while let Some(frame) = frames.next_frame() {
        let frame = frame?;
        seen.insert(frame.index);
        if frames_read == 0 {
            writeln!(out_w, "{HEADER}").map_err(werr)?;
        }
        frames_read += 1;
        let out = pipeline.run(&frame, &cfg, &imu, prior);
        let mut recorded = Vec::new();
        for (mi, m) in out.methods.iter().enumerate() {
            if recorder.is_some() {
                recorded.push((m.method.to_string(), m.result.clone()));
            }
            err[mi].2 += 1;
            match &m.result {
                Ok(e) => {
                    let v = e.velocity;
                    writeln!(
                        out_w,
                        "{},{},{},{:.3e},{},{},{},{},{},{},ok",
                        frame.index,
                        m.method,
                        fixed6(e.speed_m_s),
                        e.sigma_speed_m_s,
                        fmt_opt(v.map(|v| v.x_m_s)),
                        fmt_opt(v.map(|v| v.y_m_s)),
                        fmt_opt(v.and_then(|v| v.z_m_s)),
                        fmt_opt(e.heading_rad),
                        e.n_static,
                        fmt_opt(v.and_then(|v| v.speed_vz_gradient())),
                    )
                    .map_err(werr)?;
                    if let Some(t) = truth.as_ref().and_then(|t| t.get(&frame.index)) {
                        err[mi].0 += (e.speed_m_s - t.speed_m_s).abs();
                        err[mi].1 += 1;
                    }
                }
                Err(reason) => {
                    let s = reason.to_string().replace(['"', ','], ";");
                    writeln!(out_w, "{},{},,,,,,,,,{s}", frame.index, m.method).map_err(werr)?;
                }
            }
        }
        if let Some(rec) = recorder.as_mut() {
            let truth_speed = truth
                .as_ref()
                .and_then(|t| t.get(&frame.index))
                .map(|t| t.speed_m_s);
            rec.log_capture_frame(
                &cfg,
                frame.index,
                out.t_s,
                truth_speed,
                out.product.as_ref().ok(),
                &recorded,
            )
            .with_context(|| format!("--rerun: frame {}", frame.index))?;
        }
        frames.recycle(frame);
    }
    if frames_read == 0 {
        // A .bin's size says why (shorter than one frame); a packet log's would not.
        let size = match &packet_input {
            None => std::fs::metadata(&bin).map(|m| m.len()).ok(),
            Some(_) => None,
        };
        return Err(bad_input(format!(
            "{}: byte offset 0: no frame to estimate ({} bytes per frame{})",
            bin.display(),
            cfg.bytes_per_frame(),
            size.map_or(String::new(), |s| format!(", the file holds {s}"))
        )));
    }
    out_w.flush().map_err(werr)?;
    drop(out_w);
    let frames = frames.finish();
    if let Some(w) = frames.cut_short() {
        eprintln!("warning: {w}");
    }
    // The recording first: if it cannot be finished, the staged CSV is dropped too.
    if let Some(rec) = recorder {
        rec.finish().context("--rerun: finishing the recording")?;
    }
    if let Some((st, _)) = partial {
        st.commit()?;
    }
    if let Some(t) = &truth {
        // Frames truth.csv has no row for: the MAE leaves them out.
        let untrue: Vec<u64> = seen
            .iter()
            .copied()
            .filter(|f| !t.contains_key(f))
            .collect();
        if let Some(first) = untrue.first() {
            crate::note!(
                "warning: truth.csv has no row for {} of the {frames_read} frames (first: frame {first}); the MAE leaves them out",
                untrue.len()
            );
        }
        let extra = t.keys().filter(|k| !seen.contains(k)).count();
        if extra > 0 {
            crate::note!(
                "warning: truth.csv has {extra} rows for frames the capture does not hold"
            );
        }
        let mut text = String::new();
        for (m, (sum, n, total)) in methods.iter().zip(&err) {
            if *n > 0 {
                text.push_str(&format!(
                    "MAE {m}: {:.6} m/s over {n}/{total} frames\n",
                    sum / *n as f64
                ));
            } else if untrue.len() == *total {
                text.push_str(&format!("MAE {m}: no frame has truth\n"));
            } else {
                text.push_str(&format!(
                    "MAE {m}: no estimate on the {} frames with truth\n",
                    total - untrue.len()
                ));
            }
        }
        if a.out.is_some() {
            crate::out::print(&text)?;
        } else {
            crate::note!("{}", text.trim_end());
        }
    }
    Ok(())
}

/// `vx,vy,vz` (three finite numbers, m/s).
fn parse_vec3(s: &str) -> Result<[f64; 3], String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|t| t.trim().parse::<f64>().ok().filter(|x| x.is_finite()))
        .collect::<Option<Vec<f64>>>()
        .ok_or_else(|| format!("'{s}': expected three finite numbers vx,vy,vz"))?;
    match v.as_slice() {
        [x, y, z] => Ok([*x, *y, *z]),
        _ => Err(format!(
            "'{s}': expected three numbers vx,vy,vz, got {}",
            v.len()
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::fixed6;

    #[test]
    fn no_negative_zero() {
        assert_eq!(fixed6(-0.0), "0.000000");
        assert_eq!(fixed6(-1e-9), "0.000000");
        assert_eq!(fixed6(-4.9e-7), "0.000000");
        assert_eq!(fixed6(-5.1e-7), "-0.000001");
        assert_eq!(fixed6(0.25), "0.250000");
        assert_eq!(fixed6(-1.5), "-1.500000");
    }
}
