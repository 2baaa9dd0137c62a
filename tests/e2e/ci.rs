//! CI gating: a limits file that passes exits 0; one tightened bound exits 1 and is named in
//! stderr, verdict.json and the JUnit file (parsed by the `junitparser` package when
//! `EGORADAR_JUNIT_CHECKER` names a Python that has it — `.ci/run` installs it and sets
//! `EGORADAR_JUNIT_REQUIRED=1`, so in CI a missing checker is a failure, not a skip); a run
//! against itself as baseline has no regression; an external biased by +5 % is a regression
//! with its interval, in `bench --baseline` and in `bench compare`.
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .unwrap()
}

pub(crate) fn egoradar_in(cwd: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_egoradar"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("run egoradar")
}

pub(crate) fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn code(o: &Output) -> Option<i32> {
    o.status.code()
}

fn json(p: impl AsRef<Path>) -> serde_json::Value {
    let p = p.as_ref();
    serde_json::from_slice(&std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display())))
        .unwrap()
}

fn text(p: impl AsRef<Path>) -> String {
    let p = p.as_ref();
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The naive example external (examples/01_external_estimator).
fn naive() -> String {
    let script = repo().join("examples/01_external_estimator/naive_doppler.py");
    format!("python3 {}", script.display())
}

/// The JUnit file as a real consumer reads it: one line per test case,
/// `suite|classname|name|result kinds|messages`, or `None` when no checker is configured.
fn junit_cases(xml: &Path) -> Option<Vec<String>> {
    let Ok(py) = std::env::var("EGORADAR_JUNIT_CHECKER") else {
        assert!(
            std::env::var("EGORADAR_JUNIT_REQUIRED").is_err(),
            "EGORADAR_JUNIT_REQUIRED is set but EGORADAR_JUNIT_CHECKER is not"
        );
        eprintln!("EGORADAR_JUNIT_CHECKER not set: skipped the junitparser check");
        return None;
    };
    let script = "import sys, junitparser\n\
        x = junitparser.JUnitXml.fromfile(sys.argv[1])\n\
        n = 0\n\
        for s in x:\n\
        \x20   for c in s:\n\
        \x20       n += 1\n\
        \x20       kinds = ','.join(type(r).__name__ for r in c.result)\n\
        \x20       msgs = ' // '.join((r.message or '') for r in c.result)\n\
        \x20       print(f'{s.name}|{c.classname}|{c.name}|{kinds}|{msgs}')\n\
        \x20   assert s.tests == len(list(s)), (s.name, s.tests)\n\
        \x20   assert s.failures == sum(1 for c in s if any(type(r).__name__ == 'Failure' for r in c.result))\n\
        print(f'total|{n}')\n";
    let o = Command::new(&py)
        .arg("-c")
        .arg(script)
        .arg(xml)
        .output()
        .expect("run the JUnit checker");
    assert!(o.status.success(), "junitparser: {}", stderr(&o));
    Some(
        String::from_utf8(o.stdout)
            .unwrap()
            .lines()
            .map(String::from)
            .collect(),
    )
}

const LIMITS: &str = "examples/02_ci/paper_limits.toml";

#[test]
fn the_example_limits_pass_on_the_paper_suite_and_a_tightened_bound_fails_by_name() {
    let t = tempfile::tempdir().unwrap();
    let limits = repo().join(LIMITS);
    let ext = format!("mine={}", naive());
    let run = |out: &str, limits: &Path| {
        egoradar_in(
            t.path(),
            &[
                "bench",
                "--realism",
                "ideal",
                "--frames",
                "2",
                "--external",
                &ext,
                "--limits",
                limits.to_str().unwrap(),
                "--junit",
                &format!("{out}.xml"),
                "--out",
                out,
            ],
        )
    };
    let o = run("pass", &limits);
    assert_eq!(code(&o), Some(0), "{}", stderr(&o));
    let v = json(t.path().join("pass/verdict.json"));
    assert_eq!(v["pass"], true, "{v}");
    assert_eq!(v["failed_checks"], 0);
    let checks = v["checks"].as_array().unwrap();
    assert!(checks.len() >= 10, "{}", checks.len());
    // The 2σ coverage bounds: evaluated on radartrack's own σ, honestly not evaluated on the
    // naive external, which gives none.
    let two_sigma: Vec<_> = checks
        .iter()
        .filter(|c| c["key"] == "coverage_2sigma_min")
        .collect();
    assert_eq!(two_sigma.len(), 2, "{two_sigma:?}");
    for c in two_sigma {
        let note = c["note"].as_str().unwrap();
        if c["method"] == "mine" {
            assert_eq!(c["status"], "not_evaluated", "{c}");
            assert!(note.contains("rows carry no σ"), "{c}");
        } else {
            assert_eq!(c["status"], "pass", "{c}");
            assert!(note.contains("estimated frames with a σ"), "{c}");
            let m = c["measured"].as_f64().unwrap();
            assert!((0.0..=1.0).contains(&m), "{c}");
        }
    }
    // Latency was measured (and is only in verdict.json / JUnit, not report.md).
    let lat: Vec<_> = checks
        .iter()
        .filter(|c| c["key"] == "latency_max_ms")
        .collect();
    assert!(!lat.is_empty());
    assert!(
        lat.iter().all(|c| c["measured"].as_f64().unwrap() > 0.0),
        "{lat:?}"
    );
    let report = text(t.path().join("pass/report.md"));
    assert!(
        report.starts_with("# egoradar bench report\n\n## Verdict\n\nLimits `"),
        "{}",
        &report[..300.min(report.len())]
    );
    assert!(report.contains("**PASS**"), "{report}");
    assert!(
        !report.contains("latency ≤"),
        "no latency result in report.md"
    );

    // Tighten radartrack's overall MAE bound to 0.001 mm/s: exit 1, named everywhere.
    let src = text(&limits);
    let needle = "mae_max_mm_s = 60.0 # overall";
    assert!(src.contains(needle), "the example lost its overall bound");
    let tight = t.path().join("tight.toml");
    std::fs::write(
        &tight,
        src.replace(needle, "mae_max_mm_s = 0.001 # overall"),
    )
    .unwrap();
    let o = run("fail", &tight);
    let e = stderr(&o);
    assert_eq!(code(&o), Some(1), "{e}");
    let id = "radartrack · all frames · mae_max_mm_s";
    assert!(
        e.contains(&format!("egoradar: limit FAIL {id}: MAE ")) && e.contains("> bound 0.00 mm/s"),
        "{e}"
    );
    assert_eq!(
        e.matches("limit FAIL").count(),
        1,
        "only that bound fails: {e}"
    );
    assert!(e.contains("verdict FAIL — 1 limit(s) failed"), "{e}");
    let v = json(t.path().join("fail/verdict.json"));
    assert_eq!(v["pass"], false);
    assert_eq!(v["failed_checks"], 1);
    let failed: Vec<_> = v["checks"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["status"] == "fail")
        .collect();
    assert_eq!(failed.len(), 1);
    assert_eq!(failed[0]["id"], id);
    assert_eq!(failed[0]["bound"], 0.001);
    assert!(failed[0]["measured"].as_f64().unwrap() > 0.001);
    let report = text(t.path().join("fail/report.md"));
    assert!(report.contains("**FAIL**"), "{report}");
    let xml = text(t.path().join("fail.xml"));
    assert_eq!(xml.matches("<failure ").count(), 1, "{xml}");
    assert!(
        xml.contains("FAIL radartrack · all frames · mae_max_mm_s: MAE "),
        "{xml}"
    );
    if let Some(cases) = junit_cases(&t.path().join("fail.xml")) {
        let fails: Vec<&String> = cases.iter().filter(|c| c.contains("|Failure|")).collect();
        assert_eq!(fails.len(), 1, "{cases:?}");
        assert!(
            fails[0].starts_with("egoradar limits|egoradar.limits.radartrack|all frames · MAE ≤ 0.00 mm/s|Failure|FAIL radartrack"),
            "{}",
            fails[0]
        );
        assert!(
            cases
                .iter()
                .any(|c| c.contains("|Skipped|") && c.contains("rows carry no σ"))
        );
        assert_eq!(cases.last().unwrap(), &format!("total|{}", checks.len()));
        let pass = junit_cases(&t.path().join("pass.xml")).unwrap();
        assert!(pass.iter().all(|c| !c.contains("|Failure|")), "{pass:?}");
    }
}

/// A temp dir with two of the paper's clean scenes (absolute radar_cfg).
fn two_scenes() -> tempfile::TempDir {
    let tmp = tempfile::tempdir().unwrap();
    let suite = tmp.path().join("suite");
    std::fs::create_dir(&suite).unwrap();
    let cfg = repo().join("scenes/radar/iwr1843_radartrack.cfg");
    for s in ["speed_ugv_0p20", "refl_3static"] {
        let text = text(repo().join(format!("scenes/paper/{s}.toml")));
        let line = text.lines().find(|l| l.starts_with("radar_cfg")).unwrap();
        let text = text.replace(line, &format!("radar_cfg = {:?}", cfg.to_str().unwrap()));
        std::fs::write(suite.join(format!("{s}.toml")), text).unwrap();
    }
    tmp
}

#[test]
fn a_baseline_against_itself_has_no_regression_and_a_biased_external_is_one() {
    let t = two_scenes();
    let bench = |out: &str, ext: &str, extra: &[&str]| {
        let mut a = vec![
            "bench",
            "suite",
            "--frames",
            "6",
            "--methods",
            "doppler-interp",
            "--external",
            ext,
            "--out",
            out,
        ];
        a.extend_from_slice(extra);
        egoradar_in(t.path(), &a)
    };
    let good = format!("naive={}", naive());
    let o = bench("base", &good, &[]);
    assert_eq!(code(&o), Some(0), "{}", stderr(&o));
    assert!(
        !t.path().join("base/verdict.json").exists(),
        "no gate, no verdict"
    );
    // Against itself: every comparison is "no significant change" with a zero interval.
    let o = bench(
        "same",
        &good,
        &["--baseline", "base", "--junit", "same.xml"],
    );
    assert_eq!(code(&o), Some(0), "{}", stderr(&o));
    let v = json(t.path().join("same/verdict.json"));
    assert_eq!(
        (v["pass"].clone(), v["regressions"].clone()),
        (true.into(), 0.into())
    );
    let cmp = v["baseline"]["comparisons"].as_array().unwrap();
    assert!(cmp.len() >= 4, "{v}");
    for c in cmp {
        assert_eq!(c["change"], "no_significant_change", "{c}");
        assert_eq!(
            (c["ci_lo_m_s"].as_f64(), c["ci_hi_m_s"].as_f64()),
            (Some(0.0), Some(0.0))
        );
        assert_eq!(c["pairs"], c["frames"], "{c}");
    }
    // The same external with its speed × 1.05.
    let biased = format!(
        "naive={} \"$EGORADAR_CAPTURE_DIR\" | awk -F, 'NR == 1 {{ print; next }} {{ printf \"%s,%.9f\\n\", $1, $2 * 1.05 }}'; :",
        naive()
    );
    let o = bench(
        "worse",
        &biased,
        &["--baseline", "base", "--junit", "worse.xml"],
    );
    let e = stderr(&o);
    assert_eq!(code(&o), Some(1), "{e}");
    assert!(
        e.contains("egoradar: baseline REGRESSION naive · Overall/all: ΔMAE +"),
        "{e}"
    );
    assert!(!e.contains("REGRESSION doppler-interp"), "{e}");
    let v = json(t.path().join("worse/verdict.json"));
    assert_eq!(v["pass"], false);
    let all = v["baseline"]["comparisons"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["method"] == "naive" && c["group"] == "Overall/all")
        .unwrap()
        .clone();
    assert_eq!(all["change"], "regression", "{all}");
    // +5 % of ≈ 0.2–0.25 m/s, partly offset where the naive estimate under-read.
    let (d, lo, hi) = (
        all["delta_mae_m_s"].as_f64().unwrap(),
        all["ci_lo_m_s"].as_f64().unwrap(),
        all["ci_hi_m_s"].as_f64().unwrap(),
    );
    assert!(
        lo > all["tolerance_m_s"].as_f64().unwrap() && lo <= d && d <= hi,
        "{all}"
    );
    assert!((0.001..0.013).contains(&d), "ΔMAE {d}");
    assert_eq!(all["pairs"], 12);
    let report = text(t.path().join("worse/report.md"));
    assert!(
        report.contains("| **REGRESSION** | naive | Overall/all | 12 |"),
        "{report}"
    );
    assert!(text(t.path().join("worse.xml")).contains("<failure message=\"REGRESSION naive"));
    if let Some(cases) = junit_cases(&t.path().join("worse.xml")) {
        assert!(
            cases.iter().any(|c| c.starts_with(
                "egoradar baseline|egoradar.baseline.naive|Overall/all · ΔMAE|Failure|REGRESSION"
            )),
            "{cases:?}"
        );
    }
    // `bench compare` says the same without running.
    let o = egoradar_in(t.path(), &["bench", "compare", "base", "worse"]);
    assert_eq!(code(&o), Some(1), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("| **REGRESSION** | naive | Overall/all | 12 |"),
        "{out}"
    );
    let line = |s: &str| {
        s.lines()
            .find(|l| l.contains("REGRESSION naive · Overall/all"))
            .map(String::from)
    };
    assert_eq!(
        line(&stderr(&o)).map(|l| l.replace("egoradar: baseline ", "")),
        line(&e).map(|l| l.replace("egoradar: baseline ", ""))
    );
    let o = egoradar_in(t.path(), &["bench", "compare", "base", "same"]);
    assert_eq!(code(&o), Some(0), "{}", stderr(&o));
    // Runs of other frames are not paired: bad input.
    let o = egoradar_in(
        t.path(),
        &[
            "bench",
            "suite",
            "--frames",
            "3",
            "--methods",
            "doppler-interp",
            "--out",
            "short",
        ],
    );
    assert_eq!(code(&o), Some(0), "{}", stderr(&o));
    let o = egoradar_in(t.path(), &["bench", "compare", "base", "short"]);
    assert_eq!(code(&o), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("frame limit 6, this run with 3"),
        "{}",
        stderr(&o)
    );
}
