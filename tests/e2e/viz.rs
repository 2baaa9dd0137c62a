//! `egoradar view` and `egoradar estimate --rerun` write rerun recordings that the official
//! checker accepts, with the expected entities and exactly the `frame` and `sim_time` timelines;
//! a probe reads the logged values back (truth, estimates and errors of a capture; the platform
//! and radar poses and the multipath rays of a scene).
//!
//! The checker (`tools/check_rrd.py`, PyPI `rerun-sdk==0.36.3`) runs when
//! `EGORADAR_RRD_CHECKER` names a Python that has it; `.ci/run` installs it and sets
//! `EGORADAR_RRD_REQUIRED=1`, so in CI a missing checker is a failure, not a skip.

use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn view_writes_a_verified_recording() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("refl.rrd");
    let o = Command::new(env!("CARGO_BIN_EXE_egoradar"))
        .args([
            "view",
            "scenes/paper/refl_2static_1dynamic.toml",
            "--frames",
            "4",
            "--out",
        ])
        .arg(&out)
        .current_dir(repo())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let meta = std::fs::metadata(&out).unwrap();
    assert!(
        meta.len() > 10_000,
        "recording is only {} bytes",
        meta.len()
    );
    // A 3 s scene (30 frames) must stay under 50 MB; 4 frames here give the per-frame size.
    assert!(
        meta.len() * 30 / 4 < 50_000_000,
        "{} bytes for 4 frames",
        meta.len()
    );
    let Ok(py) = std::env::var("EGORADAR_RRD_CHECKER") else {
        assert!(
            std::env::var("EGORADAR_RRD_REQUIRED").is_err(),
            "EGORADAR_RRD_REQUIRED is set but EGORADAR_RRD_CHECKER is not"
        );
        eprintln!("EGORADAR_RRD_CHECKER not set: skipped the rerun checker");
        return;
    };
    let mut cmd = Command::new(py);
    cmd.arg(repo().join("tools/check_rrd.py")).arg(&out);
    for e in [
        "world/floor",
        "world/reflectors",
        "world/scatterers",
        "world/radar",
        "world/radar/path",
        "world/radar/points",
        "radar/points",
        "radar/range_doppler",
        "radar/range_azimuth",
        "series/speed/truth",
        "series/speed/radartrack",
        "series/speed/doppler-lsq",
        "series/snr_db",
    ] {
        cmd.args(["--expect-entity", e]);
    }
    cmd.args([
        "--expect-timeline",
        "frame",
        "--expect-timeline",
        "sim_time",
        "--forbid-timeline",
        "log_time",
    ]);
    let c = cmd.output().unwrap();
    let text = String::from_utf8_lossy(&c.stdout);
    assert!(
        c.status.success(),
        "checker: {text}{}",
        String::from_utf8_lossy(&c.stderr)
    );
    assert!(text.starts_with("ok "), "checker said: {text}");
}

/// The checker's Python, or `None` (skip) when it is not configured and not required.
fn checker_python() -> Option<String> {
    match std::env::var("EGORADAR_RRD_CHECKER") {
        Ok(py) => Some(py),
        Err(_) => {
            assert!(
                std::env::var("EGORADAR_RRD_REQUIRED").is_err(),
                "EGORADAR_RRD_REQUIRED is set but EGORADAR_RRD_CHECKER is not"
            );
            eprintln!("EGORADAR_RRD_CHECKER not set: skipped the rerun checker");
            None
        }
    }
}

/// `tools/check_rrd.py FILE` with the entities, both timelines and no `log_time`.
fn check(py: &str, file: &Path, entities: &[String]) {
    let mut cmd = Command::new(py);
    cmd.arg(repo().join("tools/check_rrd.py")).arg(file);
    for e in entities {
        cmd.args(["--expect-entity", e]);
    }
    cmd.args([
        "--expect-timeline",
        "frame",
        "--expect-timeline",
        "sim_time",
        "--forbid-timeline",
        "log_time",
    ]);
    let c = cmd.output().unwrap();
    let text = String::from_utf8_lossy(&c.stdout);
    assert!(
        c.status.success(),
        "checker: {text}{}",
        String::from_utf8_lossy(&c.stderr)
    );
    assert!(text.starts_with("ok "), "checker said: {text}");
}

/// Reads the per-frame (non-static) rows of some entities with `rerun.experimental.RrdReader`:
/// `{entity: [{column: value, …, "frame": n}, …]}`.
const PROBE: &str = r#"
import json, sys
import rerun.experimental as rrx
want = set(sys.argv[2:])
out = {}
for c in rrx.RrdReader(sys.argv[1]).stream():
    e = str(c.entity_path).strip("/")
    if e not in want or c.is_static:
        continue
    b = c.to_record_batch()
    cols = {n: b.column(n).to_pylist() for n in b.schema.names
            if not n.startswith("rerun.controls") and n != "sim_time"}
    for i in range(b.num_rows):
        out.setdefault(e, []).append({n: v[i] for n, v in cols.items()})
print(json.dumps(out))
"#;

fn probe(py: &str, file: &Path, entities: &[&str]) -> serde_json::Value {
    let o = Command::new(py)
        .args(["-c", PROBE])
        .arg(file)
        .args(entities)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

/// The rows of `entity` sorted by frame, each with its `column` (one rerun batch: a list).
fn by_frame<'a>(
    v: &'a serde_json::Value,
    entity: &str,
    column: &str,
) -> Vec<(u64, &'a serde_json::Value)> {
    let rows = v[entity]
        .as_array()
        .unwrap_or_else(|| panic!("no rows of {entity}"));
    let mut out: Vec<(u64, &serde_json::Value)> = rows
        .iter()
        .filter(|r| !r[column].is_null())
        .map(|r| (r["frame"].as_u64().unwrap(), &r[column]))
        .collect();
    out.sort_by_key(|r| r.0);
    out
}

fn scalar(v: &serde_json::Value) -> f64 {
    v[0].as_f64().unwrap()
}

fn egoradar(args: &[&str], dir: &Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_egoradar"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

/// `frame → column value` of a CSV with a header.
fn csv_column(text: &str, column: &str, filter: Option<(&str, &str)>) -> Vec<(u64, f64)> {
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let at = |n: &str| head.iter().position(|h| *h == n).unwrap();
    lines
        .map(|l| l.split(',').collect::<Vec<_>>())
        .filter(|c| filter.is_none_or(|(k, v)| c[at(k)] == v))
        // A frame without an estimate has an empty value (and no scalar in the recording).
        .filter(|c| !c[at(column)].is_empty())
        .map(|c| (c[0].parse().unwrap(), c[at(column)].parse().unwrap()))
        .collect()
}

#[test]
fn estimate_rerun_records_every_method_truth_and_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let cap = tmp.path().join("cap");
    let o = egoradar(
        &[
            "simulate",
            "scenes/paper/speed_ugv_0p20.toml",
            "--frames",
            "3",
            "--out",
            cap.to_str().unwrap(),
        ],
        &repo(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rrd = tmp.path().join("est.rrd");
    let csv = tmp.path().join("est.csv");
    let o = egoradar(
        &[
            "estimate",
            cap.to_str().unwrap(),
            "--out",
            csv.to_str().unwrap(),
            "--rerun",
            rrd.to_str().unwrap(),
        ],
        tmp.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let size = std::fs::metadata(&rrd).unwrap().len();
    assert!(size > 10_000, "recording is only {size} bytes");

    // Bad input is refused before anything is written: no recording, exit 2.
    let bad = tmp.path().join("bad.rrd");
    let o = egoradar(
        &[
            "estimate",
            cap.to_str().unwrap(),
            "--method",
            "nope",
            "--rerun",
            bad.to_str().unwrap(),
        ],
        tmp.path(),
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(!bad.exists(), "a recording was left by bad input");
    let o = egoradar(
        &["estimate", cap.to_str().unwrap(), "--rerun", "x.txt"],
        tmp.path(),
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("must end in .rrd"));
    // A failure after recording started (the CSV cannot be written) leaves no recording, nor
    // its staged file: a failed command writes nothing.
    let failed = tmp.path().join("failed.rrd");
    if Path::new("/dev/full").exists() {
        let o = egoradar(
            &[
                "estimate",
                cap.to_str().unwrap(),
                "--out",
                "/dev/full",
                "--rerun",
                failed.to_str().unwrap(),
            ],
            tmp.path(),
        );
        assert_eq!(
            o.status.code(),
            Some(1),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(!failed.exists());
        let staged: Vec<_> = std::fs::read_dir(tmp.path())
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().contains(".partial"))
            .collect();
        assert!(staged.is_empty(), "{staged:?}");
    }

    let Some(py) = checker_python() else {
        return;
    };
    let methods = egoradar_estimator::METHOD_NAMES;
    let mut entities: Vec<String> = [
        "radar/points",
        "radar/range_doppler",
        "radar/range_azimuth",
        "series/speed/truth",
        "series/snr_db",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for m in methods {
        for s in ["speed", "error", "n_static"] {
            entities.push(format!("series/{s}/{m}"));
        }
    }
    check(&py, &rrd, &entities);

    // The values: truth from truth.csv, each method's speed from the CSV, error = their
    // difference; a point cloud every frame; no world (a capture has none).
    let mut want: Vec<String> = vec![
        "series/speed/truth".into(),
        "radar/points".into(),
        "world/rays".into(),
    ];
    for m in methods {
        want.push(format!("series/speed/{m}"));
        want.push(format!("series/error/{m}"));
    }
    let refs: Vec<&str> = want.iter().map(String::as_str).collect();
    let v = probe(&py, &rrd, &refs);
    let truth_csv = std::fs::read_to_string(cap.join("truth.csv")).unwrap();
    let truth = csv_column(&truth_csv, "speed_m_s", None);
    let rec_truth = by_frame(&v, "series/speed/truth", "Scalars:scalars");
    assert_eq!(rec_truth.len(), 3);
    for ((f, t), (rf, rt)) in truth.iter().zip(&rec_truth) {
        assert_eq!(f, rf);
        assert!(
            (t - scalar(rt)).abs() < 1e-9,
            "frame {f}: truth {t} vs {rt}"
        );
    }
    let est = std::fs::read_to_string(&csv).unwrap();
    for m in methods {
        let speeds = csv_column(&est, "speed_m_s", Some(("method", m)));
        // The methods with a history start late in a 3-frame capture: `imu` aligns over its
        // first 0.5 s of radar fixes (none), `radar-inertial` once 0.2 s of IMU record is in
        // and `phase-track` once its tracks span three frames (frame 2 on); every other
        // method estimates every frame.
        let want = match *m {
            "imu" => 0,
            "radar-inertial" | "phase-track" => 1,
            _ => 3,
        };
        assert_eq!(speeds.len(), want, "{m}: {speeds:?}");
        let rec = by_frame(&v, &format!("series/speed/{m}"), "Scalars:scalars");
        let err = by_frame(&v, &format!("series/error/{m}"), "Scalars:scalars");
        assert_eq!((rec.len(), err.len()), (want, want), "{m}");
        for (i, &(f, s)) in speeds.iter().enumerate() {
            let t = truth.iter().find(|(tf, _)| *tf == f).unwrap().1;
            assert_eq!((rec[i].0, err[i].0), (f, f), "{m}");
            assert!((scalar(rec[i].1) - s).abs() < 1e-6, "{m} frame {f}");
            assert!((scalar(err[i].1) - (s - t)).abs() < 1e-6, "{m} frame {f}");
        }
    }
    let points = by_frame(&v, "radar/points", "Points3D:positions");
    assert_eq!(points.len(), 3);
    assert!(points.iter().all(|(_, p)| p.as_array().unwrap().len() >= 3));
    let rays = by_frame(&v, "world/rays", "LineStrips3D:strips");
    assert!(rays.iter().all(|(_, r)| r.as_array().unwrap().is_empty()));
}

fn dist(a: &serde_json::Value, b: &[f64]) -> f64 {
    (0..3)
        .map(|k| (a[k].as_f64().unwrap() - b[k]).powi(2))
        .sum::<f64>()
        .sqrt()
}

fn xyz(v: &serde_json::Value) -> Vec<f64> {
    (0..3).map(|k| v[k].as_f64().unwrap()).collect()
}

#[test]
fn view_records_the_platform_apart_from_the_radar_and_the_floor_rays() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("hand.rrd");
    let o = egoradar(
        &[
            "view",
            "scenes/paper/platform_handheld_0p35.toml",
            "--frames",
            "3",
            "--methods",
            "radartrack",
            "--out",
            out.to_str().unwrap(),
        ],
        &repo(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let Some(py) = checker_python() else {
        return;
    };
    let entities: Vec<String> = ["world/platform", "world/radar", "world/rays", "world/floor"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    check(&py, &out, &entities);
    let v = probe(&py, &out, &["world/platform", "world/radar", "world/rays"]);
    let platform = by_frame(&v, "world/platform", "Transform3D:translation");
    let radar = by_frame(&v, "world/radar", "Transform3D:translation");
    let strips = by_frame(&v, "world/rays", "LineStrips3D:strips");
    let labels = by_frame(&v, "world/rays", "LineStrips3D:labels");
    assert_eq!((platform.len(), radar.len(), strips.len()), (3, 3, 3));
    for f in 0..3 {
        // The hand holds the stick; the radar is at its tip, 0.95 m away (f32 positions).
        let r = xyz(&radar[f].1[0]);
        let arm = dist(&platform[f].1[0], &r);
        assert!(
            (arm - 0.95).abs() < 1e-5,
            "frame {f}: platform–radar {arm} m"
        );
        // Three corners, each by line of sight and off the floor (z = 0), from the radar.
        let s = strips[f].1.as_array().unwrap();
        let l: Vec<&str> = labels[f]
            .1
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_str().unwrap())
            .collect();
        assert_eq!(s.len(), l.len());
        assert_eq!(l.iter().filter(|x| **x == "0 bounces").count(), 3, "{l:?}");
        assert_eq!(l.iter().filter(|x| **x == "1 bounces").count(), 3, "{l:?}");
        for (strip, label) in s.iter().zip(&l) {
            let pts = strip.as_array().unwrap();
            assert!(dist(&pts[0], &r) < 1e-5, "a ray starts at the radar");
            if *label == "1 bounces" {
                assert_eq!(pts.len(), 3);
                assert!(
                    pts[1][2].as_f64().unwrap().abs() < 1e-5,
                    "bounce on the floor"
                );
            } else {
                assert_eq!(pts.len(), 2);
            }
        }
    }
}

/// Without `EGORADAR_RRD_CHECKER` the checker runs above are skipped; this test then shows up
/// as ignored, with the reason, in `cargo test`'s summary.
#[test]
#[cfg_attr(
    not(egoradar_rrd_checker),
    ignore = "SKIPPED the official rerun checker on `view`/`estimate --rerun` recordings: set EGORADAR_RRD_CHECKER to a Python with rerun-sdk==0.36.3 (docs/RECORDINGS.md)"
)]
fn official_rerun_checker_is_enabled() {
    assert!(
        std::env::var_os("EGORADAR_RRD_CHECKER").is_some(),
        "built with EGORADAR_RRD_CHECKER set, run without it"
    );
}
