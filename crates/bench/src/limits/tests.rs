//! Tests of limits files: parsing with located errors, and every metric's check.

use super::*;
use crate::report::Group;
use crate::results::SceneTag;

fn known() -> Known {
    Known {
        methods: vec!["radartrack".into(), "mine".into()],
        scenes: vec!["s1".into(), "s2".into()],
        categories: vec!["speed".into()],
        groups: vec!["Overall/all".into(), "Speed bands/Low".into()],
    }
}

fn tables() -> Vec<Table> {
    vec![Table {
        title: "Speed bands".into(),
        note: String::new(),
        groups: vec![Group {
            name: "Low".into(),
            paper_mae_m_s: None,
            filter: Box::new(|r: &ResultRow| r.truth_speed_m_s < 0.25),
        }],
    }]
}

/// Scene s1 at 0.2 m/s, s2 at 0.5 m/s; 10 frames each; method m's error is `err_m_s`
/// on every frame, none on frames ≥ `estimated`.
fn rows(method: &str, err_m_s: f64, estimated: u64) -> Vec<ResultRow> {
    let mut out = Vec::new();
    for (scene, v) in [("s1", 0.2), ("s2", 0.5)] {
        for f in 0..10 {
            let tag = SceneTag {
                scene,
                category: "speed",
                label: "l",
                platform: "ugv",
            };
            let mut r = ResultRow::pending(
                tag,
                f,
                0.1 * f as f64,
                crate::results::RowTruth::from_velocity([0.0, v, 0.0]),
                method,
                None,
            );
            if f < estimated {
                r.speed_m_s = Some(v + err_m_s);
                r.status = crate::results::RowStatus::Ok;
            }
            out.push(r);
        }
    }
    out
}

fn parse(text: &str) -> Result<Limits, LimitsError> {
    Limits::parse(text, "l.toml", &known())
}

#[test]
fn every_bound_is_one_check_with_its_scope() {
    let l = parse(
        "# comment\n[[limit]]\nmethod = \"radartrack\"\nmae_max_mm_s = 2.0\ncoverage_min = 0.9\n\n\
         [[limit]]\nmethod = \"mine\"\ngroup = \"Speed bands/Low\"\np90_max_mm_s = 5\nlatency_max_ms = 10\ncoverage_2sigma_min = 0.9\n",
    )
    .unwrap();
    let ids: Vec<String> = l.bounds.iter().map(Bound::id).collect();
    assert_eq!(
        ids,
        [
            "radartrack · all frames · mae_max_mm_s",
            "radartrack · all frames · coverage_min",
            "mine · group Speed bands/Low · p90_max_mm_s",
            "mine · group Speed bands/Low · coverage_2sigma_min",
            "mine · group Speed bands/Low · latency_max_ms",
        ]
    );
    assert_eq!(l.bounds[0].line, 2);
    assert_eq!(l.bounds[2].line, 7);
}

#[test]
fn bad_files_are_located() {
    let cases = [
        (
            "[[limit]]\nmethod = \"nope\"\nmae_max_mm_s = 1\n",
            "l.toml:1:1: limit[0].method: unknown method 'nope' (this run has: mine, radartrack)",
        ),
        (
            "[[limit]]\nmethod = \"mine\"\nmae_max = 1\n",
            "l.toml:3:1: unknown field `mae_max`",
        ),
        (
            "[[limit]]\nmethod = \"mine\"\n",
            "l.toml:1:1: limit[0]: no bound",
        ),
        (
            "[[limit]]\nmethod = \"mine\"\ncoverage_min = 1.5\n",
            "limit[0].coverage_min: 1.5 is not a fraction in [0, 1]",
        ),
        (
            "[[limit]]\nmethod = \"mine\"\nmae_max_mm_s = -1\n",
            "limit[0].mae_max_mm_s: -1 is not a finite number > 0",
        ),
        (
            "[[limit]]\nmethod = \"mine\"\nmae_max_mm_s = nan\n",
            "is not a finite number > 0",
        ),
        (
            "[[limit]]\nmethod = \"mine\"\nscene = \"s1\"\ngroup = \"Overall/all\"\nmae_max_mm_s = 1\n",
            "limit[0].group: give at most one of scene, category, group",
        ),
        (
            "[[limit]]\nmethod = \"mine\"\nscene = \"s9\"\nmae_max_mm_s = 1\n",
            "unknown scene 's9' (this run has: s1, s2)",
        ),
        (
            "[[limit]]\nmethod = \"mine\"\ngroup = \"Low\"\nmae_max_mm_s = 1\n",
            "unknown group 'Low'",
        ),
        ("x = 1\n", "l.toml:1:1: unknown field `x`"),
        ("", "l.toml:1:1: no [[limit]] table"),
        (
            "[[limit]]\nmethod = \"mine\"\nmae_max_mm_s = \"5\"\n",
            "l.toml:3:16: invalid type",
        ),
        ("[[limit]\n", "l.toml:1:"),
    ];
    for (text, needle) in cases {
        let e = parse(text).unwrap_err().to_string();
        assert!(e.contains(needle), "{text:?}: {e}");
        assert!(!e.contains('\n'), "one line: {e}");
    }
}

#[test]
fn checks_pass_fail_and_say_why_they_were_not_evaluated() {
    let l = parse(
        "[[limit]]\nmethod = \"mine\"\nmae_max_mm_s = 2.0\np90_max_mm_s = 1.0\ncoverage_min = 0.9\ncoverage_2sigma_min = 0.5\nlatency_max_ms = 5\n\
         [[limit]]\nmethod = \"mine\"\ngroup = \"Speed bands/Low\"\nmae_max_mm_s = 1.4\n\
         [[limit]]\nmethod = \"radartrack\"\nmae_max_mm_s = 1.0\n",
    )
    .unwrap();
    // 1.5 mm/s on 8 of 10 frames per scene.
    let r = rows("mine", 1.5e-3, 8);
    let c = evaluate(&l, &r, &tables(), None);
    let s: Vec<(&Status, Option<f64>)> = c.iter().map(|c| (&c.status, c.measured)).collect();
    assert_eq!(s[0].0, &Status::Pass);
    assert!((s[0].1.unwrap() - 1.5).abs() < 1e-9);
    assert_eq!(s[1].0, &Status::Fail);
    assert_eq!(s[2], (&Status::Fail, Some(0.8)));
    assert_eq!(c[3].status, Status::NotEvaluated);
    assert!(c[3].note.contains("rows carry no σ"), "{}", c[3].note);
    assert_eq!(c[4].status, Status::NotEvaluated);
    assert!(c[4].note.contains("no latency measured"));
    // The group holds only s1's frames (0.2 m/s < 0.25).
    assert_eq!((c[5].status.clone(), c[5].frames), (Status::Fail, 10));
    // A method with no frames in the rows is not evaluated, not passed.
    assert_eq!(c[6].status, Status::NotEvaluated);
    assert!(c[2].line().starts_with("FAIL mine · all frames · coverage_min: coverage 0.800 < bound 0.900 (20 frames, 16 estimated"), "{}", c[2].line());
    // Latency: median of the frames' wall times.
    let mut lat = Latencies::new();
    for row in &r {
        lat.insert(
            (row.scene.clone(), row.frame, row.method.clone()),
            1e-3 * (1 + row.frame) as f64,
        );
    }
    let c = evaluate(&l, &r, &tables(), Some(&lat));
    assert_eq!(c[4].status, Status::Fail);
    assert!((c[4].measured.unwrap() - 5.5).abs() < 1e-9);
    // No estimate at all fails an error bound.
    let c = evaluate(&l, &rows("mine", 0.0, 0), &tables(), None);
    assert_eq!(
        (c[0].status.clone(), c[0].note.as_str()),
        (Status::Fail, "no frame estimated")
    );
}

#[test]
fn two_sigma_coverage_counts_errors_within_twice_sigma() {
    let r = rows("mine", 1e-3, 10);
    let (v, n) = coverage_2sigma(&r, |row| Some(if row.scene == "s1" { 1e-3 } else { 4e-4 }));
    assert_eq!((v, n), (Some(0.5), 20));
    assert_eq!(coverage_2sigma(&r, |_| None), (None, 0));
}
