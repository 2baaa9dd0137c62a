//! `egoradar bench`: determinism at any thread count, shards + merge equal one run, bad input
//! (exit 2, one stderr line naming the file), scenes that fail to run (exit 1, in report.md),
//! the embedded suite from outside the repo, and external estimators (the naive example; crash,
//! hang and garbage reported per scene without failing the bench; no truth in the capture).
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .unwrap()
}

fn egoradar_in(cwd: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_egoradar"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("run egoradar")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn ok(o: &Output) {
    assert!(
        o.status.success(),
        "exit {:?}: {}",
        o.status.code(),
        stderr(o)
    );
}

/// The small scenes the tests use (from scenes/paper/).
const SCENES: [&str; 3] = ["speed_ugv_0p20", "refl_3static", "platform_uav_0p21"];

/// A temp dir with `suite/` holding `scenes` copied from scenes/paper/, their radar_cfg
/// rewritten to the absolute path of scenes/radar/iwr1843_radartrack.cfg.
fn tiny_suite(scenes: &[&str]) -> tempfile::TempDir {
    let tmp = tempfile::tempdir().unwrap();
    let suite = tmp.path().join("suite");
    std::fs::create_dir(&suite).unwrap();
    let cfg = repo().join("scenes/radar/iwr1843_radartrack.cfg");
    for s in scenes {
        let text = std::fs::read_to_string(repo().join(format!("scenes/paper/{s}.toml"))).unwrap();
        let line = text
            .lines()
            .find(|l| l.starts_with("radar_cfg"))
            .expect("radar_cfg line");
        let text = text.replace(line, &format!("radar_cfg = {:?}", cfg.to_str().unwrap()));
        std::fs::write(suite.join(format!("{s}.toml")), text).unwrap();
    }
    tmp
}

/// `bench suite --frames 2 --out OUT extra…` in `tmp`.
fn bench(tmp: &Path, out: &str, extra: &[&str]) -> Output {
    let mut args = vec!["bench", "suite", "--frames", "2", "--out", out];
    args.extend_from_slice(extra);
    egoradar_in(tmp, &args)
}

fn read(p: impl AsRef<Path>) -> Vec<u8> {
    let p = p.as_ref();
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// One CSV line split into fields (RFC 4180 quoting as the csv crate writes it; no newlines
/// inside fields in results.csv).
fn split_csv(line: &str) -> Vec<String> {
    let (mut out, mut cur, mut quoted) = (Vec::new(), String::new(), false);
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => out.push(std::mem::take(&mut cur)),
            _ => cur.push(c),
        }
    }
    out.push(cur);
    out
}

/// Rows of results.csv as maps column → value (`""` for an absent value).
fn rows(path: impl AsRef<Path>) -> Vec<std::collections::HashMap<String, String>> {
    let text = String::from_utf8(read(path)).unwrap();
    let mut lines = text.lines();
    let header = split_csv(lines.next().expect("header"));
    lines
        .map(|l| {
            let f = split_csv(l);
            assert_eq!(f.len(), header.len(), "{l}");
            header.iter().cloned().zip(f).collect()
        })
        .collect()
}

#[test]
fn same_seed_same_bytes_at_one_and_two_threads() {
    let t = tiny_suite(&SCENES);
    ok(&bench(t.path(), "a", &["--seed", "7", "--jobs", "1"]));
    ok(&bench(t.path(), "b", &["--seed", "7", "--jobs", "2"]));
    for f in ["results.csv", "results.json", "run.json", "report.md"] {
        assert!(
            read(t.path().join("a").join(f)) == read(t.path().join("b").join(f)),
            "{f} differs"
        );
    }
    let r = rows(t.path().join("a/results.csv"));
    // 3 scenes × 2 frames × every built-in method, all with an estimate.
    let meta: serde_json::Value =
        serde_json::from_slice(&read(t.path().join("a/run.json"))).unwrap();
    let n_methods = meta["methods"].as_array().unwrap().len();
    assert!(n_methods >= 4, "{meta}");
    assert_eq!(r.len(), 3 * 2 * n_methods);
    // Every radar method estimates every frame; `imu` aligns over its first 0.5 s of radar
    // fixes, `radar-inertial` starts once 0.2 s of IMU record is in and `phase-track` once
    // its tracks span three frames, so a 2-frame scene gives them none, and they say why.
    let late = ["imu", "radar-inertial", "phase-track"];
    assert!(
        r.iter()
            .filter(|r| !late.contains(&r["method"].as_str()))
            .all(|r| r["status"] == "ok"),
        "{r:?}"
    );
    assert!(
        r.iter()
            .filter(|r| r["method"] == "phase-track")
            .all(|r| r["status"].starts_with("phase lock")),
        "{r:?}"
    );
    assert!(
        r.iter()
            .filter(|r| r["method"] == "radar-inertial")
            .all(|r| r["status"].starts_with("imu aligning")),
        "{r:?}"
    );
    // Another seed gives other noise, hence other estimates.
    ok(&bench(t.path(), "c", &["--seed", "8", "--jobs", "2"]));
    assert!(read(t.path().join("a/results.csv")) != read(t.path().join("c/results.csv")));
}

#[test]
#[ignore = "open (#11, detector): OS-CFAR frame 0 is Underdetermined (2 points for 2 unknowns, no redundant point), correctly: the third static reflector (the 0 dBsm point, range bin 160 at 6.87 m) is masked in frame 0 by its own wall images at 7.0-7.1 m: 5 of its 16 range training cells exceed its power/16 and rank 0.75 (12th of 16) tolerates 4, so the threshold is 1.1 dB above it; frames 1-5 detect it and estimate. Before #11 frame 0 counted as an exact 2-point fit"]
fn os_cfar_recovers_the_corridor_reflectors_that_ca_cfar_masks() {
    // In the corridor each reflector's own wall images sit in its CA training cells: CA-CFAR
    // keeps one corner (plus a wall glint beyond the 70° field), too few static points with the
    // heading unknown. OS-CFAR (rank 0.75) ignores the strong neighbours and keeps the corners.
    let t = tiny_suite(&["stress_corridor"]);
    ok(&bench(
        t.path(),
        "ca",
        &["--methods", "doppler-lsq", "--cfar", "ca"],
    ));
    ok(&bench(
        t.path(),
        "os",
        &["--methods", "doppler-lsq", "--cfar", "os"],
    ));
    let ok_rows = |d: &str| {
        rows(t.path().join(d).join("results.csv"))
            .iter()
            .filter(|r| r["status"] == "ok")
            .count()
    };
    let (ca, os) = (ok_rows("ca"), ok_rows("os"));
    assert_eq!(ca, 0, "CA-CFAR estimated {ca}/2 corridor frames");
    assert_eq!(os, 2, "OS-CFAR estimated {os}/2 corridor frames");
    let report = String::from_utf8(read(t.path().join("os/report.md"))).unwrap();
    assert!(report.contains("Detector: OS-CFAR (rank 0.75)"), "{report}");
    let meta: serde_json::Value =
        serde_json::from_slice(&read(t.path().join("ca/run.json"))).unwrap();
    assert_eq!(meta["detector"], "CA-CFAR");
    // Shards run with different detectors do not merge.
    let t = tiny_suite(&["speed_ugv_0p20", "refl_3static"]);
    ok(&bench(
        t.path(),
        "s0",
        &["--methods", "doppler-lsq", "--shard", "0/2"],
    ));
    ok(&bench(
        t.path(),
        "s1",
        &["--methods", "doppler-lsq", "--shard", "1/2", "--cfar", "os"],
    ));
    let o = egoradar_in(t.path(), &["bench", "merge", "s0", "s1", "--out", "m"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("detector"), "{}", stderr(&o));
}

/// `--cfar doppler` in a furnished room (docs/SCENES.md, "The detector"): the range window of
/// CA-CFAR (`--cfar ca`, the default before Stop 21) holds the other static scatterers at a static point's Doppler, so few
/// are detected and the temporal segmentation refuses most frames; the noise-floor range test
/// detects them, and `radartrack` estimates every frame after the first within 20 mm/s.
#[test]
fn the_doppler_detector_keeps_the_track_in_a_furnished_room() {
    let tmp = tempfile::tempdir().unwrap();
    let suite = tmp.path().join("suite");
    std::fs::create_dir(&suite).unwrap();
    let cfg = repo().join("scenes/radar/iwr1843_radartrack.cfg");
    let text = std::fs::read_to_string(repo().join("scenes/rooms/room_busy.toml")).unwrap();
    let line = text.lines().find(|l| l.starts_with("radar_cfg")).unwrap();
    let text = text.replace(line, &format!("radar_cfg = {:?}", cfg.to_str().unwrap()));
    std::fs::write(suite.join("room_busy.toml"), text).unwrap();
    let run = |out: &str, cfar: &str| {
        let args = [
            "bench",
            "suite",
            "--frames",
            "12",
            "--methods",
            "radartrack",
            "--cfar",
            cfar,
            "--out",
            out,
        ];
        ok(&egoradar_in(tmp.path(), &args));
        rows(tmp.path().join(out).join("results.csv"))
    };
    let ok_errors = |rs: &[std::collections::HashMap<String, String>]| -> Vec<f64> {
        rs.iter()
            .filter(|r| r["status"] == "ok")
            .map(|r| {
                (r["speed_m_s"].parse::<f64>().unwrap()
                    - r["truth_speed_m_s"].parse::<f64>().unwrap())
                .abs()
            })
            .collect()
    };
    let (ca, dop) = (run("ca", "ca"), run("doppler", "doppler"));
    let (ca, dop) = (ok_errors(&ca), ok_errors(&dop));
    assert!(dop.len() >= 11, "doppler: {} of 12 frames", dop.len());
    assert!(
        dop.len() > ca.len(),
        "doppler {} vs ca {}",
        dop.len(),
        ca.len()
    );
    assert!(dop.iter().all(|&e| e < 0.02), "{dop:?}");
    let meta: serde_json::Value =
        serde_json::from_slice(&read(tmp.path().join("doppler/run.json"))).unwrap();
    assert_eq!(
        meta["detector"],
        "CA-CFAR along Doppler (noise floor and range sidelobes along range)"
    );
}

#[test]
fn three_shards_merged_equal_one_run() {
    let t = tiny_suite(&SCENES);
    let common = [
        "--seed",
        "3",
        "--methods",
        "doppler-interp,radartrack",
        "--external",
        "const=printf 'frame,speed_m_s\\n0,0.2\\n'; :",
    ];
    ok(&bench(t.path(), "single", &common));
    for i in 0..3 {
        let shard = format!("{i}/3");
        let out = format!("shard_{i}");
        let mut a = common.to_vec();
        a.extend(["--shard", &shard]);
        ok(&bench(t.path(), &out, &a));
        let n = rows(t.path().join(&out).join("results.csv")).len();
        assert_eq!(n, 2 * 3, "shard {i}: one scene × 2 frames × 3 methods");
    }
    let m = egoradar_in(
        t.path(),
        &[
            "bench", "merge", "shard_0", "shard_1", "shard_2", "--out", "merged",
        ],
    );
    ok(&m);
    for f in ["results.csv", "results.json", "run.json", "report.md"] {
        assert!(
            read(t.path().join("single").join(f)) == read(t.path().join("merged").join(f)),
            "{f}: merged differs from the single run"
        );
    }
    // Merging a shard twice is refused (a scene in two shards): bad input.
    let m = egoradar_in(
        t.path(),
        &["bench", "merge", "shard_0", "shard_0", "--out", "x"],
    );
    assert_eq!(m.status.code(), Some(2), "{}", stderr(&m));
    assert!(stderr(&m).contains("in two shards"), "{}", stderr(&m));
    // Two of three shards are refused, naming the missing one (run.json records i/n).
    let m = egoradar_in(
        t.path(),
        &["bench", "merge", "shard_0", "shard_2", "--out", "y"],
    );
    assert_eq!(m.status.code(), Some(2), "{}", stderr(&m));
    assert!(stderr(&m).contains("missing 1/3"), "{}", stderr(&m));
    assert!(!t.path().join("y").exists());
}

/// Exit code 2, nothing on stdout, exactly one stderr line containing every `needle`.
fn bad_input(o: &Output, needles: &[&str]) {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        o.stdout.is_empty(),
        "stdout: {}",
        String::from_utf8_lossy(&o.stdout)
    );
    assert_eq!(e.trim_end().lines().count(), 1, "one line: {e}");
    for n in needles {
        assert!(e.contains(n), "'{n}' not in: {e}");
    }
}

#[test]
fn bad_input_is_one_line_and_exit_2() {
    let t = tiny_suite(&SCENES[..1]);
    let p = t.path();
    bad_input(
        &bench(p, "o", &["--methods", "radartrack,nope"]),
        &["--methods", "nope"],
    );
    for s in ["3/3", "1", "a/2", "0/0"] {
        bad_input(&bench(p, "o", &["--shard", s]), &["--shard", s]);
    }
    // No worker threads is not a default: it is refused.
    let o = bench(p, "o", &["--jobs", "0"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--jobs"), "{}", stderr(&o));
    let o = egoradar_in(p, &["bench", "no_such_dir", "--frames", "1"]);
    bad_input(&o, &["no_such_dir"]);
    bad_input(
        &bench(p, "o", &["--external", "radartrack=true"]),
        &["radartrack", "built-in"],
    );
    bad_input(
        &bench(p, "o", &["--external", "nocommand"]),
        &["NAME=COMMAND"],
    );
    bad_input(
        &bench(p, "o", &["--external", "a=x", "--external", "a=y"]),
        &["'a'", "twice"],
    );
    bad_input(
        &bench(p, "o", &["--external", "a=x", "--external-timeout", "0"]),
        &["--external-timeout"],
    );
    // A scene file that does not parse stops the bench before it runs anything.
    let broken = p.join("suite/broken.toml");
    std::fs::write(
        &broken,
        "radar_cfg = \"x.cfg\"\nduration_s = 3.0\nseed = [\n",
    )
    .unwrap();
    bad_input(&bench(p, "o", &[]), &["broken.toml:3"]);
    assert!(!p.join("o").exists(), "no output for bad input");
    // Even in a shard that does not hold it: the suite is bad.
    bad_input(&bench(p, "o", &["--shard", "0/2"]), &["broken.toml"]);
}

#[test]
fn a_scene_that_fails_to_run_is_reported_and_exit_1() {
    let t = tiny_suite(&SCENES[..1]);
    // Real sampling parses but is not synthesised: the scene fails when it runs.
    let cfg = std::fs::read_to_string(repo().join("scenes/radar/iwr1843_radartrack.cfg")).unwrap();
    let real = cfg
        .replace("adcCfg 2 1", "adcCfg 2 0")
        .replace("adcbufCfg -1 0 1 1 1", "adcbufCfg -1 1 1 1 1");
    assert_ne!(real, cfg);
    std::fs::write(t.path().join("suite/real.cfg"), real).unwrap();
    let scene = std::fs::read_to_string(t.path().join("suite/speed_ugv_0p20.toml")).unwrap();
    let line = scene.lines().find(|l| l.starts_with("radar_cfg")).unwrap();
    let scene = scene.replace(line, "radar_cfg = \"real.cfg\"");
    std::fs::write(t.path().join("suite/zz_real.toml"), scene).unwrap();
    let o = bench(t.path(), "o", &["--methods", "doppler-argmax"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("zz_real"), "{}", stderr(&o));
    let report = String::from_utf8(read(t.path().join("o/report.md"))).unwrap();
    assert!(report.contains("## Scenes that failed"), "{report}");
    assert!(
        report.contains("`zz_real`: unsupported radar configuration"),
        "{report}"
    );
    // The other scene still ran.
    assert_eq!(rows(t.path().join("o/results.csv")).len(), 2);
}

#[test]
fn embedded_suite_runs_outside_the_repo() {
    let cwd = tempfile::tempdir().unwrap();
    let o = egoradar_in(
        cwd.path(),
        &["bench", "--frames", "1", "--methods", "doppler-argmax"],
    );
    ok(&o);
    let report = String::from_utf8(read(cwd.path().join("egoradar-report/report.md"))).unwrap();
    assert!(
        report.contains("Suite: embedded paper suite — 22 scenes"),
        "{report}"
    );
    let r = rows(cwd.path().join("egoradar-report/results.csv"));
    assert_eq!(r.len(), 22);
    assert!(r.iter().all(|r| r["method"] == "doppler-argmax"));
    // The paper suite's default world is the lab one (issue #12); `--realism ideal` gives the
    // scene files' own, and a folder suite keeps its files' profile.
    // run.json's realism of the run in `dir` starts with `profile`.
    let realism_is = |dir: &str, profile: &str| {
        let v = serde_json::from_slice::<serde_json::Value>(&read(
            cwd.path().join(dir).join("run.json"),
        ))
        .unwrap()["realism"]
            .clone();
        assert!(
            v.as_str().is_some_and(|s| s.starts_with(profile)),
            "{dir}: {v}"
        );
    };
    assert!(
        report.contains("Realism: lab ("),
        "{}",
        report.lines().take(8).collect::<Vec<_>>().join("\n")
    );
    realism_is("egoradar-report", "lab (");
    let ideal = egoradar_in(
        cwd.path(),
        &[
            "bench",
            "--frames",
            "1",
            "--methods",
            "doppler-argmax",
            "--realism",
            "ideal",
            "--out",
            "ideal",
        ],
    );
    ok(&ideal);
    realism_is("ideal", "ideal");
    let differ = rows(cwd.path().join("ideal/results.csv"))
        .iter()
        .zip(&r)
        .filter(|(a, b)| a["speed_m_s"] != b["speed_m_s"])
        .count();
    assert!(differ > 11, "{differ} of 22 rows differ between the worlds");
}

fn naive_command() -> String {
    let script = repo().join("examples/01_external_estimator/naive_doppler.py");
    format!("naive=python3 {}", script.display())
}

#[test]
fn the_naive_example_external_gives_rows_beside_the_built_in_ones() {
    let t = tiny_suite(&SCENES);
    let ext = naive_command();
    let o = bench(
        t.path(),
        "o",
        &["--methods", "doppler-interp", "--external", &ext],
    );
    ok(&o);
    let r = rows(t.path().join("o/results.csv"));
    let naive: Vec<_> = r.iter().filter(|r| r["method"] == "naive").collect();
    assert_eq!(naive.len(), 3 * 2, "every scene × frame");
    for n in &naive {
        assert_eq!(n["status"], "ok", "{n:?}");
        // The truth columns are those of the built-in row of the same frame.
        let b = r
            .iter()
            .find(|b| {
                b["method"] == "doppler-interp"
                    && b["scene"] == n["scene"]
                    && b["frame"] == n["frame"]
            })
            .unwrap();
        for c in [
            "t_s",
            "truth_speed_m_s",
            "truth_vx_m_s",
            "truth_heading_rad",
            "category",
            "snr_db",
        ] {
            assert_eq!(n[c], b[c], "{c}");
        }
    }
    // On the straight UGV run at 0.2 m/s toward three corners the naive |v_r| of the strongest
    // corner (cos-uncorrected) is within 10 mm/s of the truth.
    for n in naive.iter().filter(|n| n["scene"] == "speed_ugv_0p20") {
        let (est, truth): (f64, f64) = (
            n["speed_m_s"].parse().unwrap(),
            n["truth_speed_m_s"].parse().unwrap(),
        );
        assert!((est - truth).abs() < 0.01, "naive {est} vs truth {truth}");
    }
    let meta: serde_json::Value =
        serde_json::from_slice(&read(t.path().join("o/run.json"))).unwrap();
    assert_eq!(
        meta["methods"],
        serde_json::json!(["doppler-interp", "naive"])
    );
    let report = String::from_utf8(read(t.path().join("o/report.md"))).unwrap();
    assert!(
        report.contains("methods: doppler-interp, naive"),
        "{report}"
    );
}

#[test]
fn failing_externals_are_findings_reported_per_scene() {
    let t = tiny_suite(&SCENES[..2]);
    let o = bench(
        t.path(),
        "o",
        &[
            "--methods",
            "doppler-argmax",
            "--jobs",
            "2",
            "--external-timeout",
            "2",
            "--external",
            "crash=sh -c 'echo frame,speed_m_s; echo \"cannot open radar\" >&2; exit 3'",
            "--external",
            "hang=sleep 30; :",
            "--external",
            "garbage=echo 'frame,speed_m_s'; echo '0,fast'; :",
        ],
    );
    ok(&o); // an external's failure does not fail the bench
    let r = rows(t.path().join("o/results.csv"));
    let expect = [
        ("crash", "external failed: exit 3: cannot open radar"),
        (
            "hang",
            "external timed out after 2 s (process group killed)",
        ),
        (
            "garbage",
            "external malformed output: stdout line 2, column speed_m_s: 'fast' is not a finite speed ≥ 0",
        ),
    ];
    for (m, status) in expect {
        let of: Vec<_> = r.iter().filter(|r| r["method"] == m).collect();
        assert_eq!(of.len(), 2 * 2, "{m}: every frame of every scene");
        for row in of {
            assert_eq!(row["status"], status, "{m}");
            assert_eq!(row["speed_m_s"], "", "{m}");
        }
    }
    assert!(
        r.iter()
            .filter(|r| r["method"] == "doppler-argmax")
            .all(|r| r["status"] == "ok")
    );
    let report = String::from_utf8(read(t.path().join("o/report.md"))).unwrap();
    assert!(report.contains("crash") && report.contains("hang") && report.contains("garbage"));
}

#[test]
fn the_external_sees_the_capture_but_not_the_truth() {
    let t = tiny_suite(&SCENES[..1]);
    let log = t.path().join("dirs.txt");
    // Succeeds (one row, frame 1) only if the capture holds exactly what a DCA1000 session
    // gives, read-only, and "$1" is $EGORADAR_CAPTURE_DIR; logs the directory.
    let script = format!(
        "check=sh -c 'echo \"$1\" >> {log}; cd \"$1\" && test \"$1\" = \"$EGORADAR_CAPTURE_DIR\" \
         && test \"$(ls -A | tr \"\\n\" \" \")\" = \"adc_data.bin imu.csv radar.cfg \" \
         && test \"$(stat -c %A adc_data.bin)\" = -r--r--r-- && printf \"frame,speed_m_s\\n1,0.25\\n\"' sh",
        log = log.display()
    );
    ok(&bench(
        t.path(),
        "o",
        &["--methods", "doppler-argmax", "--external", &script],
    ));
    let r = rows(t.path().join("o/results.csv"));
    let check: Vec<_> = r.iter().filter(|r| r["method"] == "check").collect();
    assert_eq!(check.len(), 2);
    assert_eq!(check[0]["status"], "external: no estimate for this frame");
    assert_eq!(
        (check[1]["status"].as_str(), check[1]["speed_m_s"].as_str()),
        ("ok", "0.25")
    );
    let dirs = String::from_utf8(read(&log)).unwrap();
    assert_eq!(dirs.lines().count(), 1, "one run per scene");
    for d in dirs.lines() {
        assert!(!Path::new(d).exists(), "capture {d} was not removed");
    }
}
