//! `egoradar estimate`: a synthetic capture directory (egoradar-signal, noise off, written with
//! the DCA1000 writer) → CSV rows per frame and method, MAE against truth.csv, and bad input
//! (one stderr line, exit 2).

use egoradar_estimator::METHOD_NAMES;
use egoradar_radar::{AdcFrame, ArrayGeometry, BinWriter, FrameShape, RadarConfig};
use egoradar_signal::{PointTarget, PointTargets, SignalSettings, Synthesizer};
use std::path::Path;
use std::process::{Command, Output};

/// Same physics as the paper's configuration, 64 loops × 128 samples.
const CFG: &str = "channelCfg 15 7 0\nadcCfg 2 1\nadcbufCfg -1 0 1 1 1\n\
profileCfg 0 77 19 6 53 0 0 75 1 128 5500 0 0 30\n\
chirpCfg 0 0 0 0 0 0 0 1\nchirpCfg 1 1 0 0 0 0 0 4\nchirpCfg 2 2 0 0 0 0 0 2\n\
frameCfg 0 2 64 0 100 1 0\n";

fn egoradar(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_egoradar"))
        .args(args)
        .output()
        .expect("run egoradar")
}

/// Write a 3-frame capture of a radar at 0.5 m/s along boresight among three static points.
fn capture(dir: &Path) -> f64 {
    capture_frames(dir, 3)
}

/// [`capture`] with `frames` frames.
fn capture_frames(dir: &Path, frames: u64) -> f64 {
    let cfg: RadarConfig = CFG.parse().unwrap();
    std::fs::write(dir.join("radar.cfg"), CFG).unwrap();
    let geo = ArrayGeometry::iwr1843boost();
    let mut v = geo.tx_m[0];
    v.y = 0.5;
    let src = PointTargets::new(
        geo.clone(),
        v,
        vec![
            PointTarget::at_range_angles(2.0, -20.0, 0.0, 1.0),
            PointTarget::at_range_angles(3.0, 5.0, 0.0, 1.0),
            PointTarget::at_range_angles(4.0, 30.0, 0.0, 1.0),
        ],
    );
    // Noise off, but the ADC rounds (a .bin holds integers) and the IF high-pass filter is on.
    let settings = SignalSettings {
        thermal_noise: false,
        phase_noise: false,
        ..SignalSettings::default()
    };
    let syn = Synthesizer::new(&cfg, &settings).unwrap();
    let f = std::fs::File::create(dir.join("adc_data.bin")).unwrap();
    let mut w = BinWriter::new(std::io::BufWriter::new(f), &cfg).unwrap();
    let mut frame = AdcFrame::zeros(0, FrameShape::from(&cfg));
    let mut truth = format!("{}\n", egoradar_bench::TRUTH_CSV_HEADER);
    for i in 0..frames {
        frame.index = i;
        syn.synthesize_frame(i, &src, 1, &mut frame).unwrap();
        w.write_frame(&frame).unwrap();
        // Constant velocity: the frame mean and the middle-chirp velocity are both 0.5 m/s.
        let t = i as f64 * 0.1;
        truth += &format!(
            "{i},{},{t},{},{},0.5,0,0.5,0,0,0,0.5,0,0,0,0,0.5,0,0.5,0,0\n",
            t + 0.016,
            t + 0.032,
            64 * 3
        );
    }
    w.finish().unwrap();
    std::fs::write(dir.join("truth.csv"), truth).unwrap();
    0.5
}

#[test]
fn estimate_writes_rows_and_mae() {
    let tmp = tempfile::tempdir().unwrap();
    let truth = capture(tmp.path());
    let out_csv = tmp.path().join("est.csv");
    let out = egoradar(&[
        "estimate",
        tmp.path().to_str().unwrap(),
        "--method",
        "radartrack,doppler-lsq,doppler-argmax",
        "--out",
        out_csv.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&out_csv).unwrap();
    // Written under a temporary name and renamed: nothing of it is left beside the result.
    assert!(!tmp.path().join(".est.csv.partial").exists());
    // An --out in a missing folder names that path, not the hidden temporary one.
    let o = egoradar(&[
        "estimate",
        tmp.path().to_str().unwrap(),
        "--method",
        "doppler-argmax",
        "--out",
        "/nonexistent/x.csv",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains("/nonexistent/x.csv") && !err.contains(".partial"),
        "{err}"
    );
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "frame,method,speed_m_s,sigma_speed_m_s,vx_m_s,vy_m_s,vz_m_s,heading_rad,n_static,dspeed_dvz,status"
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 9);
    for r in &rows {
        assert_eq!(r.len(), 11, "{r:?}");
        assert_eq!(r[10], "ok", "{r:?}");
        let sigma: f64 = r[3].parse().unwrap();
        assert!(sigma.is_finite() && sigma > 0.0, "{r:?}");
        let s: f64 = r[2].parse().unwrap();
        let tol = if r[1] == "doppler-argmax" { 0.15 } else { 5e-3 };
        assert!((s - truth).abs() < tol, "{r:?}");
    }
    let stdout = String::from_utf8(out.stdout).unwrap();
    for m in ["radartrack", "doppler-lsq", "doppler-argmax"] {
        let line = stdout
            .lines()
            .find(|l| l.starts_with(&format!("MAE {m}:")))
            .unwrap_or_else(|| panic!("{stdout}"));
        assert!(line.contains("over 3/3 frames"), "{line}");
    }
    // All methods to stdout: imu and radar-inertial have no imu.csv and say so, with empty
    // numeric fields.
    let out = egoradar(&["estimate", tmp.path().to_str().unwrap()]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(text.lines().count(), 1 + 3 * METHOD_NAMES.len());
    for m in ["imu", "radar-inertial"] {
        let line = text
            .lines()
            .find(|l| l.contains(&format!(",{m},")))
            .unwrap();
        assert!(
            line.contains(&format!(",{m},,,,,,,,,no imu data")),
            "{line}"
        );
    }
    // The paper's single-frame segmentation for radartrack: on this clean scene (three static
    // points, no mover) it finds the same static set (the n_static column), and the same speed
    // within 0.1 mm/s in every frame — not the same bytes: the paper's pipeline keeps the
    // segmentation's heading, the default takes it from the static points' Doppler fit.
    let paper = egoradar(&[
        "estimate",
        tmp.path().to_str().unwrap(),
        "--method",
        "radartrack",
        "--paper-segmentation",
    ]);
    assert!(
        paper.status.success(),
        "{}",
        String::from_utf8_lossy(&paper.stderr)
    );
    let rt = |t: &str| -> Vec<(f64, String)> {
        t.lines()
            .filter(|l| l.contains(",radartrack,"))
            .map(|l| {
                let f: Vec<&str> = l.split(',').collect();
                (f[2].parse::<f64>().unwrap(), f[8].to_string())
            })
            .collect()
    };
    let paper_text = String::from_utf8(paper.stdout).unwrap();
    let (paper_rows, rows) = (rt(&paper_text), rt(&text));
    assert_eq!(paper_rows.len(), 3);
    assert_eq!(rows.len(), 3);
    for ((sp, np), (s, n)) in paper_rows.iter().zip(&rows) {
        assert_eq!(np, n, "{paper_text}");
        assert!((sp - s).abs() < 1e-4, "{sp} vs {s}: {paper_text}");
    }
    // The OS-CFAR detector finds the same clean scene's points: same speeds within 1 mm/s.
    let os = egoradar(&[
        "estimate",
        tmp.path().to_str().unwrap(),
        "--method",
        "doppler-lsq",
        "--cfar",
        "os",
    ]);
    assert!(
        os.status.success(),
        "{}",
        String::from_utf8_lossy(&os.stderr)
    );
    let os_text = String::from_utf8(os.stdout).unwrap();
    let speeds = |t: &str| -> Vec<f64> {
        t.lines()
            .filter(|l| l.contains(",doppler-lsq,"))
            .map(|l| l.split(',').nth(2).unwrap().parse().unwrap())
            .collect()
    };
    let (a, b) = (speeds(&text), speeds(&os_text));
    assert_eq!(b.len(), 3);
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() < 1e-3, "default {x} vs OS {y}");
    }
}

#[test]
fn estimate_bad_input_is_one_line_exit_2() {
    let tmp = tempfile::tempdir().unwrap();
    capture(tmp.path());
    let d = tmp.path().to_str().unwrap();
    let check = |out: Output, needle: &str| {
        assert_eq!(
            out.status.code(),
            Some(2),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(err.contains(needle), "{err}");
        assert!(out.stdout.is_empty());
    };
    check(
        egoradar(&["estimate", d, "--method", "nope"]),
        "unknown method 'nope'",
    );
    check(
        egoradar(&["estimate", d, "--method", "phase-lsq"]),
        "renamed to 'doppler-lsq'",
    );
    check(
        egoradar(&["estimate", d, "--axis-prior-deg", "NaN"]),
        "--axis-prior-deg: NaN is not a finite angle",
    );
    check(egoradar(&["estimate", "/nonexistent/capture"]), "radar.cfg");
    // A truncated .bin under --strict names the file (without it: a warning, convert.rs).
    let bin = tmp.path().join("adc_data.bin");
    let bytes = std::fs::read(&bin).unwrap();
    std::fs::write(&bin, &bytes[..bytes.len() - 6]).unwrap();
    check(egoradar(&["estimate", d, "--strict"]), "adc_data.bin");
}

/// The capture is read one frame ahead on a second thread (`ReadAhead` in the CLI, on a
/// machine with two cores or more): rows come in frame order, and a write error while the
/// reader waits for a buffer back ends the command instead of hanging it (this part only
/// catches a hang: the error itself was there before). A cut frame's error in its place:
/// `convert.rs`, `estimate_strict_packets_fail_at_the_cut_frame_after_the_frames_before_it`.
#[test]
fn estimate_reads_ahead_in_order_and_stops_cleanly() {
    let tmp = tempfile::tempdir().unwrap();
    capture_frames(tmp.path(), 16);
    let d = tmp.path().to_str().unwrap();
    let out = egoradar(&["estimate", d, "--method", "doppler-interp,kellner"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let csv = String::from_utf8(out.stdout).unwrap();
    let frames: Vec<u64> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    let want: Vec<u64> = (0..16u64).flat_map(|f| [f, f]).collect();
    assert_eq!(frames, want);

    // /dev/full takes writes until the buffer is flushed, then fails with ENOSPC: 16 frames of
    // every method are ≈ 12 kB of rows, past the 8 kB output buffer, so the error comes while
    // frames are still being read.
    if Path::new("/dev/full").exists() {
        let mut child = Command::new(env!("CARGO_BIN_EXE_egoradar"))
            .args(["estimate", d, "--method", "all", "--out", "/dev/full"])
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        let t0 = std::time::Instant::now();
        let status = loop {
            if let Some(s) = child.try_wait().unwrap() {
                break s;
            }
            if t0.elapsed() > std::time::Duration::from_secs(120) {
                child.kill().unwrap();
                panic!("estimate --out /dev/full did not end within 120 s");
            }
            std::thread::sleep(std::time::Duration::from_millis(50));
        };
        let mut err = String::new();
        std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut err).unwrap();
        assert!(!status.success());
        assert!(err.contains("/dev/full"), "{err}");
    }
}
