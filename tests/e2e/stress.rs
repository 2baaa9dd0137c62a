//! `egoradar stress`: the SNR at which doppler-interp crosses 1 mm/s on a clean scene, found by
//! bisection within ±1 dB of a dense sweep's answer in fewer probes — for the built-in method
//! and for an external (a wrapper running `egoradar estimate --method doppler-interp` on the
//! capture it is given, so its answer is the same method's).
use super::ci::{egoradar_in, stderr};
use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .unwrap()
}

/// Frames per point of the sweep and per probe of the search (fixed: the same data).
const FRAMES: &str = "5";
/// The dense sweep: 1 dB steps over the range of the search. (Per-sample SNR of the strongest
/// echo; the range and Doppler FFTs add ≈ 46 dB. Below about −26 dB doppler-interp refuses
/// more than half the frames — too few detections for a redundant fit — while the MAE of the
/// frames it estimates stays ≈ 0.2 mm/s, so the crossing is one of coverage; below −29 dB it
/// estimates none.)
const SWEEP: &str = "-32:-20:lin13";
const THRESHOLD_M_S: f64 = 1e-3;

/// The first crossing of `THRESHOLD_M_S` going down in SNR, interpolated linearly between the
/// sweep's points; a point where fewer than `stress::MIN_COVERAGE` of the frames are estimated
/// counts as broken whatever the errors of the few it estimated (the rule `stress` applies to
/// an error metric), and the crossing then is midway to it.
fn sweep_crossing(csv: &str) -> f64 {
    let mut pts: Vec<(f64, f64)> = csv
        .lines()
        .skip(1)
        .filter_map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            let (frames, estimated): (f64, f64) = (f[2].parse().ok()?, f[3].parse().ok()?);
            let mae = if estimated < egoradar_bench::STRESS_MIN_COVERAGE * frames {
                f64::INFINITY
            } else {
                f[4].parse().ok()?
            };
            Some((f[0].parse().ok()?, mae))
        })
        .collect();
    pts.sort_by(|a, b| b.0.total_cmp(&a.0));
    assert!(
        pts[0].1 < THRESHOLD_M_S,
        "holds at the top of the sweep: {pts:?}"
    );
    for w in pts.windows(2) {
        let ((x0, m0), (x1, m1)) = (w[0], w[1]);
        if m1 > THRESHOLD_M_S {
            if m1.is_infinite() {
                return 0.5 * (x0 + x1);
            }
            return x0 + (THRESHOLD_M_S - m0) / (m1 - m0) * (x1 - x0);
        }
    }
    panic!("no crossing in the sweep: {pts:?}")
}

fn stress(cwd: &Path, out: &str, method: &str, extra: &[&str]) -> (f64, usize, serde_json::Value) {
    let scene = repo().join("scenes/paper/speed_ugv_0p20.toml");
    let mut a = vec![
        "stress",
        scene.to_str().unwrap(),
        "--method",
        method,
        "--vary",
        "snr_db",
        "--until",
        "mae > 1 mm/s",
        "--range=-32:-20",
        "--resolution",
        "0.5",
        "--frames",
        FRAMES,
        "--max-frames",
        FRAMES,
        "--out",
        out,
    ];
    a.extend_from_slice(extra);
    let o = egoradar_in(cwd, &a);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(cwd.join(out).join("stress.json")).unwrap()).unwrap();
    let c = &v["outcome"]["crossing"];
    assert_eq!(c["kind"], "found", "{v}");
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("crossing at snr_db ≈"), "{stdout}");
    for f in ["stress.csv", "stress_snr_db.svg", "stress_snr_db.png"] {
        assert!(cwd.join(out).join(f).is_file(), "{f}");
    }
    let est = c["estimate"].as_f64().unwrap();
    let (lo, hi) = (
        c["uncertainty"][0].as_f64().unwrap(),
        c["uncertainty"][1].as_f64().unwrap(),
    );
    assert!(lo <= est && est <= hi && hi - lo <= 3.0, "{c}");
    (est, v["probes"].as_u64().unwrap() as usize, v)
}

#[test]
fn stress_finds_the_snr_where_doppler_interp_crosses_1_mm_s_like_a_dense_sweep() {
    let t = tempfile::tempdir().unwrap();
    let scene = repo().join("scenes/paper/speed_ugv_0p20.toml");
    let o = egoradar_in(
        t.path(),
        &[
            "sweep",
            scene.to_str().unwrap(),
            &format!("--snr-db={SWEEP}"),
            "--methods",
            "doppler-interp",
            "--frames",
            FRAMES,
            "--out",
            "sweep",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(t.path().join("sweep/sweep_snr_db.csv")).unwrap();
    let dense = sweep_crossing(&csv);
    let points = csv.lines().count() - 1;
    let (est, probes, _) = stress(t.path(), "builtin", "doppler-interp", &[]);
    assert!(
        (est - dense).abs() <= 1.0,
        "stress {est} dB vs sweep {dense} dB"
    );
    assert!(probes < points, "{probes} probes vs {points} sweep points");
    // The same method as an external: the wrapper runs `egoradar estimate` on the capture.
    let ext = format!(
        "wrap={} estimate \"$EGORADAR_CAPTURE_DIR\" --method doppler-interp | awk -F, 'NR == 1 {{ print \"frame,speed_m_s\"; next }} $3 != \"\" {{ print $1 \",\" $3 }}'; :",
        env!("CARGO_BIN_EXE_egoradar")
    );
    let (est_ext, probes_ext, _) = stress(t.path(), "external", "wrap", &["--external", &ext]);
    assert!(
        (est_ext - dense).abs() <= 1.0,
        "external {est_ext} dB vs sweep {dense} dB"
    );
    assert!(probes_ext < points);
}
