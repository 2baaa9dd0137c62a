//! `egoradar convert (--pcap F | --raw0 F | --udp-dir D) --cfg C --out DIR`: reassemble DCA1000
//! packets into a capture directory — `adc_data.bin`, `radar.cfg` (the cfg, verbatim) and
//! `capture_report.json` (packets, gaps, duplicates and conflicting retransmissions, per frame).
//!
//! Streaming: at most the reorder window's frames are held. The directory is written under
//! `.DIR.partial` beside it and renamed into place only when complete; on any failure it is
//! removed, so no half-written capture directory is ever left.

use crate::fail::bad_input;
use anyhow::Context;
use clap::Args;
use egoradar_radar::{BOARDS, Board};
use egoradar_radar::{
    BinLayout, FrameStats, OffsetBinaryCheck, PacketFrames, PacketInput, PacketSource, RadarConfig,
    RawFrame, ReassemblyOptions, offset_binary_to_twos_complement,
};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Where packets come from (shared by `convert` and `estimate`).
#[derive(Args, Debug, Clone, Default)]
pub struct PacketArgs {
    /// A pcap or pcapng capture (Wireshark, tcpdump) of the DCA1000's UDP data stream.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["raw0", "udp_dir"])]
    pub pcap: Option<PathBuf>,
    /// A mmWave Studio `*_Raw_0.bin` (or `_Raw_1.bin`, … on its own) packet log.
    #[arg(long, value_name = "FILE", conflicts_with = "udp_dir")]
    pub raw0: Option<PathBuf>,
    /// A directory of UDP datagram payloads, one file each (10-byte DCA1000 header + data).
    #[arg(long, value_name = "DIR")]
    pub udp_dir: Option<PathBuf>,
    /// The DCA1000 data port in a pcap (its command port 4096 and other traffic are skipped).
    #[arg(long, default_value_t = egoradar_radar::DCA1000_DATA_PORT)]
    pub port: u16,
}

impl PacketArgs {
    /// The packet input given, if any.
    pub fn input(&self) -> Option<PacketInput> {
        if let Some(p) = &self.pcap {
            return Some(PacketInput::Pcap {
                path: p.clone(),
                port: self.port,
            });
        }
        if let Some(p) = &self.raw0 {
            return Some(PacketInput::Raw0(p.clone()));
        }
        self.udp_dir.clone().map(PacketInput::UdpDir)
    }
}

/// `convert` arguments.
#[derive(Args)]
pub struct ConvertArgs {
    #[command(flatten)]
    input: PacketArgs,
    /// The TI `.cfg` the capture was recorded with.
    #[arg(long)]
    cfg: PathBuf,
    /// The capture directory to write (must not exist, or be empty).
    #[arg(long)]
    out: PathBuf,
    /// The ADC words are offset binary (`u = v + 2^(bits−1)`): convert them to two's
    /// complement.
    #[arg(long)]
    offset_binary: bool,
    /// The board, when the cfg does not tell (iwr1843boost, xwr1642boost, xwr6843isk).
    #[arg(long)]
    device: Option<String>,
    /// Frames a packet may arrive late by and still be placed.
    #[arg(long, default_value_t = 2)]
    reorder_window: u64,
}

/// Read a cfg for the board `--device` names (or the one it tells). A cfg that names no board
/// is read for the IWR1843BOOST, egoradar's documented default (`docs/FORMATS.md`, devices),
/// without a warning line on every run.
pub fn load_cfg(path: &Path, device: Option<&str>) -> anyhow::Result<RadarConfig> {
    let board = match device {
        Some(d) => Some(Board::parse(d).ok_or_else(|| {
            let names: Vec<&str> = BOARDS.iter().map(|b| b.name()).collect();
            bad_input(format!(
                "--device: unknown board '{d}' (known: {})",
                names.join(", ")
            ))
        })?),
        None => None,
    };
    Ok(RadarConfig::from_file_for(path, board)?)
}

/// Warn once when the first frame's words look offset binary.
pub fn warn_offset_binary(what: &Path, c: OffsetBinaryCheck, cfg: &RadarConfig) {
    if c.looks_offset_binary(cfg.adc().bits) {
        eprintln!(
            "warning: {}: the ADC words look offset binary (mean |word| {:.0} read as two's complement, {:.0} read as offset binary); if the capture is offset binary, rerun with --offset-binary",
            what.display(),
            c.mean_abs_twos,
            c.mean_abs_offset
        );
    }
}

/// A directory written under `.NAME.partial` and renamed into place; removed when dropped
/// uncommitted.
struct StagedDir {
    tmp: PathBuf,
    out: PathBuf,
    done: bool,
}

impl StagedDir {
    fn new(out: &Path) -> anyhow::Result<Self> {
        if out.exists() {
            let empty = std::fs::read_dir(out)
                .map(|mut d| d.next().is_none())
                .unwrap_or(false);
            if !empty {
                return Err(bad_input(format!(
                    "--out {}: exists and is not an empty directory; choose a new one",
                    out.display()
                )));
            }
        }
        let name = out
            .file_name()
            .ok_or_else(|| bad_input(format!("--out {}: no directory name", out.display())))?
            .to_string_lossy()
            .into_owned();
        let parent = out.parent().filter(|p| !p.as_os_str().is_empty());
        let parent = parent.unwrap_or(Path::new("."));
        std::fs::create_dir_all(parent)
            .with_context(|| format!("creating {}", parent.display()))?;
        let tmp = parent.join(format!(".{name}.partial"));
        if tmp.exists() {
            std::fs::remove_dir_all(&tmp).with_context(|| format!("removing {}", tmp.display()))?;
        }
        std::fs::create_dir(&tmp).with_context(|| format!("creating {}", tmp.display()))?;
        Ok(StagedDir {
            tmp,
            out: out.to_path_buf(),
            done: false,
        })
    }

    fn commit(mut self) -> anyhow::Result<()> {
        if self.out.exists() {
            std::fs::remove_dir(&self.out)
                .with_context(|| format!("replacing the empty {}", self.out.display()))?;
        }
        std::fs::rename(&self.tmp, &self.out)
            .with_context(|| format!("renaming into {}", self.out.display()))?;
        self.done = true;
        Ok(())
    }
}

impl Drop for StagedDir {
    fn drop(&mut self) {
        if !self.done {
            let _ = std::fs::remove_dir_all(&self.tmp);
        }
    }
}

/// Open the packet input, with errors naming it.
pub fn open_frames(
    input: &PacketInput,
    cfg: &RadarConfig,
    reorder_window: u64,
) -> anyhow::Result<PacketFrames> {
    let src = PacketSource::open(input).map_err(|e| {
        // Some of the reader's errors name the file already.
        let (p, m) = (input.path().display().to_string(), e.to_string());
        bad_input(if m.starts_with(&p) {
            m
        } else {
            format!("{p}: {m}")
        })
    })?;
    let opts = ReassemblyOptions {
        reorder_window_frames: reorder_window,
        ..ReassemblyOptions::default()
    };
    Ok(PacketFrames::new(src, cfg.bytes_per_frame(), opts))
}

/// Run `convert`.
pub fn run(a: ConvertArgs) -> anyhow::Result<()> {
    let input = a
        .input
        .input()
        .ok_or_else(|| bad_input("give one of --pcap FILE, --raw0 FILE or --udp-dir DIR"))?;
    let cfg = load_cfg(&a.cfg, a.device.as_deref())?;
    let cfg_text = std::fs::read(&a.cfg).with_context(|| format!("reading {}", a.cfg.display()))?;
    let layout = BinLayout::from_cfg(&cfg).map_err(bad_input)?;
    let bpf = layout.bytes_per_frame();
    let mut frames = open_frames(&input, &cfg, a.reorder_window)?;
    let staged = StagedDir::new(&a.out)?;
    let bin_path = staged.tmp.join("adc_data.bin");
    let mut bin = std::io::BufWriter::new(
        std::fs::File::create(&bin_path)
            .with_context(|| format!("creating {}", bin_path.display()))?,
    );
    let in_path = input.path().to_path_buf();
    let mut per_frame: Vec<FrameStats> = Vec::new();
    let mut first_index: Option<u64> = None;
    let mut held: Option<RawFrame> = None;
    let mut last_cut: Option<(u64, usize)> = None;
    let mut checked = false;
    let mut written_bytes = 0u64;
    let mut write_frame = |mut f: RawFrame, last: bool| -> anyhow::Result<()> {
        let rel = f.index - *first_index.get_or_insert(f.index);
        if a.offset_binary {
            offset_binary_to_twos_complement(&mut f.bytes, cfg.adc().bits);
        } else if !checked {
            warn_offset_binary(
                &in_path,
                OffsetBinaryCheck::of(&f.bytes, cfg.adc().bits),
                &cfg,
            );
        }
        checked = true;
        // Decoding checks every word against the bit depth (a wrong cfg shows here).
        layout
            .decode(&f.bytes, rel, rel * bpf as u64)
            .map_err(|e| bad_input(format!("{}: reassembled stream: {e}", in_path.display())))?;
        let n = if last {
            f.received_len()
        } else {
            f.bytes.len()
        };
        if n < f.bytes.len() {
            last_cut = Some((rel, n));
        }
        bin.write_all(&f.bytes[..n])?;
        written_bytes += n as u64;
        per_frame.push(f.stats.clone());
        Ok(())
    };
    for f in frames.by_ref() {
        let f = f.map_err(|e| bad_input(format!("{}: {e}", in_path.display())))?;
        if let Some(prev) = held.replace(f) {
            write_frame(prev, false)?;
        }
    }
    if let Some(f) = held.take() {
        write_frame(f, true)?;
    }
    let f = bin.into_inner().map_err(|e| e.into_error())?;
    f.sync_all()?;
    std::fs::write(staged.tmp.join("radar.cfg"), &cfg_text)?;
    let rep = frames.report().clone();
    // Nothing to convert is bad input, not an empty capture: nothing is written.
    if rep.packets == 0 || written_bytes == 0 {
        let source = frames.source().stats_json();
        return Err(bad_input(format!(
            "{}: no DCA1000 data {} in the input (the reader saw: {})",
            in_path.display(),
            if rep.packets == 0 { "packets" } else { "bytes" },
            serde_json::to_string(&source)?
        )));
    }
    let mut notes: Vec<String> = Vec::new();
    if let (Some(first), Some(origin)) = (rep.first_byte_count, rep.origin_byte)
        && origin > 0
    {
        notes.push(format!(
            "the capture starts mid-stream: first packet at byte count {first}; the origin is aligned down to frame {} (byte {origin}); the {} frames before it are absent, not zero-filled",
            origin / bpf as u64,
            origin / bpf as u64
        ));
    }
    if rep.head_bytes > 0 {
        notes.push(format!(
            "the capture began {} bytes into its first frame: those bytes were sent before it started; they are zero-filled and counted as head_bytes, not as missing_bytes",
            rep.head_bytes
        ));
    }
    if let Some((rel, n)) = last_cut {
        notes.push(format!(
            "the capture ends inside frame {rel}: {n} of {bpf} bytes written; readers warn about it and skip it"
        ));
    }
    let missing: u64 = per_frame.iter().map(|s| s.missing_bytes).sum();
    let frames_written = per_frame.len() as u64 - u64::from(last_cut.is_some());
    let report = serde_json::json!({
        "input": { "kind": input.kind(), "path": input.path().display().to_string(), "port": match &input { PacketInput::Pcap { port, .. } => Some(*port), _ => None } },
        "cfg": a.cfg.display().to_string(),
        "device": { "board": cfg.board().label(), "family": cfg.device().family.name(), "evidence": cfg.device().evidence.to_string() },
        "bytes_per_frame": bpf,
        "whole_frames": frames_written,
        "adc_data_bytes": written_bytes,
        "first_frame_index": first_index,
        "origin_byte": rep.origin_byte,
        "first_byte_count": rep.first_byte_count,
        "head_bytes": rep.head_bytes,
        "last_frame_cut_short": last_cut.map(|(rel, n)| serde_json::json!({"frame": rel, "bytes": n})),
        "offset_binary_converted": a.offset_binary,
        "packets": rep.packets,
        "payload_bytes": rep.payload_bytes,
        "duplicate_packets": rep.duplicate_packets,
        "duplicate_bytes": rep.duplicate_bytes,
        "conflicting_packets": rep.conflicting_packets,
        "conflict_bytes": rep.conflict_bytes,
        "conflicts": rep.conflicts,
        "late_bytes": rep.late_bytes,
        "before_origin_bytes": rep.before_origin_bytes,
        "frames_with_gaps": rep.frame_gaps.len(),
        "missing_bytes": missing,
        "source": frames.source().stats_json(),
        "notes": notes,
        "frames": per_frame,
    });
    let mut txt = serde_json::to_string_pretty(&report)?;
    txt.push('\n');
    std::fs::write(staged.tmp.join("capture_report.json"), txt)?;
    staged.commit()?;
    for n in &notes {
        eprintln!("note: {n}");
    }
    println!(
        "wrote {}: {frames_written} frames from {} packets ({} with gaps, {} duplicate, {} conflicting)",
        a.out.display(),
        rep.packets,
        rep.frame_gaps.len(),
        rep.duplicate_packets,
        rep.conflicting_packets
    );
    Ok(())
}
