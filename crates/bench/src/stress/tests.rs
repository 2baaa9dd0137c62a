//! Tests of the stress search: the `--until` grammar, the decision rule and the bisection on
//! a synthetic method whose error is known in closed form.

use super::*;
use crate::results::SceneTag;

#[test]
fn until_conditions_parse_with_units_and_bad_ones_are_named() {
    let u = parse_until("mae > 5 mm/s").unwrap();
    assert_eq!((u.metric, u.above), (StressMetric::Mae, true));
    assert!((u.threshold - 5e-3).abs() < 1e-15);
    let u = parse_until("p90>=0.02m/s").unwrap();
    assert_eq!(
        (u.metric, u.above, u.threshold),
        (StressMetric::P90, true, 0.02)
    );
    let u = parse_until("coverage < 90 %").unwrap();
    assert_eq!((u.metric, u.above), (StressMetric::Coverage, false));
    assert!((u.threshold - 0.9).abs() < 1e-12);
    assert_eq!(parse_until("coverage <= 0.5").unwrap().threshold, 0.5);
    for (bad, needle) in [
        ("mae 5 mm/s", "expected METRIC OP VALUE"),
        ("speed > 5 mm/s", "metric must be"),
        ("mae > 5", "needs a unit"),
        ("mae > x mm/s", "not a finite number"),
        ("mae > -1 mm/s", "must be > 0"),
        ("coverage < 2", "not in [0, 1]"),
        ("coverage < 0.5 mm/s", "no unit or %"),
    ] {
        let e = parse_until(bad).unwrap_err().to_string();
        assert!(
            e.starts_with("--until: ") && e.contains(needle),
            "{bad}: {e}"
        );
    }
}

/// Rows of a synthetic method at parameter `x`: |error| of frame i is
/// `scale(x) · 0.7` on even and `scale(x) · 1.3` on odd frames, so over an even number of
/// frames the MAE is exactly scale(x).
fn rows_at(x: f64, frames: u64, scale: &dyn Fn(f64) -> f64) -> Vec<ResultRow> {
    let tag = SceneTag {
        scene: "s",
        category: "stress",
        label: "l",
        platform: "ugv",
    };
    (0..frames)
        .map(|i| {
            let mut r = ResultRow::pending(
                tag,
                i,
                0.1 * i as f64,
                crate::results::RowTruth::from_velocity([0.0, 0.2, 0.0]),
                "m",
                None,
            );
            let e = scale(x) * if i % 2 == 0 { 0.7 } else { 1.3 };
            r.speed_m_s = Some(0.2 + e);
            r.status = crate::results::RowStatus::Ok;
            r
        })
        .collect()
}

#[test]
fn bisection_finds_a_known_crossing_within_its_resolution_in_few_probes() {
    // MAE falls 10× per 20 dB: 1 mm/s at 10 dB.
    let scale = |snr: f64| 1e-3 * 10f64.powf(-(snr - 10.0) / 20.0);
    let until = parse_until("mae > 1 mm/s").unwrap();
    let range = Range {
        lo: -20.0,
        hi: 40.0,
        resolution: 0.25,
        integer: false,
    };
    let rule = FrameRule { min: 10, max: 40 };
    let mut calls = 0;
    let out = search::<()>(range, &until, rule, 1, &mut |x, n| {
        calls += 1;
        Ok(rows_at(x, n, &scale))
    })
    .unwrap();
    let truth = 10.0;
    let Crossing::Found {
        holds_at,
        breaks_at,
        estimate,
        uncertainty,
    } = out.crossing
    else {
        panic!("{:?}", out.crossing)
    };
    assert!(breaks_at < holds_at, "low SNR breaks");
    assert!((holds_at - breaks_at).abs() <= 0.25);
    assert!(
        breaks_at <= truth + 0.3 && truth - 0.3 <= holds_at,
        "{truth} vs [{breaks_at}, {holds_at}]"
    );
    assert!((estimate - truth).abs() < 0.25, "{estimate} vs {truth}");
    assert!(uncertainty.0 <= estimate && estimate <= uncertainty.1);
    // 2 ends + ⌈log2(60 / 0.25)⌉ = 8 halvings.
    assert_eq!(out.probes.len(), 10);
    assert!(calls >= out.probes.len());
}

#[test]
fn a_crossing_of_coverage_alone_is_the_bracket_middle_not_an_extrapolation() {
    // MAE 0.2 mm/s from 5 dB up; below, 0.1 mm/s on the only 2 frames in 5 estimated (starved).
    let until = parse_until("mae > 1 mm/s").unwrap();
    let range = Range {
        lo: 0.0,
        hi: 10.0,
        resolution: 0.5,
        integer: false,
    };
    let rule = FrameRule { min: 5, max: 5 };
    let out = search::<()>(range, &until, rule, 1, &mut |x, n| {
        let mut rows = rows_at(x, n, &|x| if x < 5.0 { 1e-4 } else { 2e-4 });
        if x < 5.0 {
            for r in rows.iter_mut().skip(2) {
                r.speed_m_s = None;
                r.status = crate::results::RowStatus::NoEstimate("refused".into());
            }
        }
        Ok(rows)
    })
    .unwrap();
    let Crossing::Found {
        holds_at,
        breaks_at,
        estimate,
        ..
    } = out.crossing
    else {
        panic!("{:?}", out.crossing)
    };
    assert!(
        breaks_at < 5.0 && holds_at >= 5.0,
        "[{breaks_at}, {holds_at}]"
    );
    // Both ends' MAE is below the threshold: no slope to interpolate (extrapolating it clamped
    // the estimate to the end that holds), so the middle.
    assert_eq!(estimate, 0.5 * (holds_at + breaks_at));
}

#[test]
fn ends_that_agree_are_no_crossing_and_integer_ranges_probe_integers() {
    let until = parse_until("mae > 1 mm/s").unwrap();
    let rule = FrameRule { min: 5, max: 5 };
    let range = Range {
        lo: 0.0,
        hi: 10.0,
        resolution: 1.0,
        integer: false,
    };
    let out = search::<()>(range, &until, rule, 1, &mut |x, n| {
        Ok(rows_at(x, n, &|_| 1e-4))
    })
    .unwrap();
    assert_eq!(
        out.crossing,
        Crossing::NoCrossing {
            broken_at_both_ends: false
        }
    );
    assert_eq!(out.probes.len(), 2);
    // Movers: error 0.4 mm/s per mover → crosses 1 mm/s between 2 and 3.
    let range = Range {
        lo: 0.0,
        hi: 10.0,
        resolution: 1.0,
        integer: true,
    };
    let out = search::<()>(
        range,
        &parse_until("mae > 1 mm/s").unwrap(),
        rule,
        1,
        &mut |x, n| {
            assert_eq!(x, x.round(), "integer probes");
            Ok(rows_at(x, n, &|m| 4e-4 * m))
        },
    )
    .unwrap();
    let Crossing::Found {
        holds_at,
        breaks_at,
        ..
    } = out.crossing
    else {
        panic!()
    };
    assert_eq!((holds_at, breaks_at), (2.0, 3.0));
}

#[test]
fn a_probe_near_the_threshold_doubles_its_frames_and_is_marked_undecided() {
    // Errors ±30 % around exactly the threshold: no frame count decides.
    let until = parse_until("mae > 1 mm/s").unwrap();
    let rows = rows_at(0.0, 10, &|_| 1e-3);
    let refs: Vec<&ResultRow> = rows.iter().collect();
    let mean: f64 = rows.iter().map(|r| r.abs_error_m_s().unwrap()).sum::<f64>() / 10.0;
    let st = decide(&refs, &until, 3);
    assert_eq!(st.decision, Decision::Undecided, "{st:?} (MAE {mean})");
    let (lo, hi) = st.metric_ci.unwrap();
    assert!(lo < 1e-3 && 1e-3 < hi);
    let range = Range {
        lo: 0.0,
        hi: 1.0,
        resolution: 0.5,
        integer: false,
    };
    let mut seen = Vec::new();
    let out = search::<()>(
        range,
        &until,
        FrameRule { min: 4, max: 16 },
        3,
        &mut |x, n| {
            seen.push(n);
            // Far from the threshold at x = 1, at it at x = 0.
            Ok(rows_at(x, n, &|x| 1e-3 * (1.0 + 4.0 * x)))
        },
    )
    .unwrap();
    assert_eq!(&seen[..3], &[4, 8, 16], "doubling at the undecided end");
    assert_eq!(out.probes[0].runs, 3);
    assert_eq!(out.probes[0].stats.decision, Decision::Undecided);
    assert_eq!(out.probes[0].frames_simulated, 4 + 8 + 16);
}

#[test]
fn no_estimate_is_broken_for_an_error_metric_and_coverage_decides_on_fractions() {
    let tag = SceneTag {
        scene: "s",
        category: "c",
        label: "l",
        platform: "ugv",
    };
    let rows: Vec<ResultRow> = (0..8)
        .map(|i| {
            ResultRow::pending(
                tag,
                i,
                0.0,
                crate::results::RowTruth::from_velocity([0.0, 0.2, 0.0]),
                "m",
                None,
            )
        })
        .collect();
    let refs: Vec<&ResultRow> = rows.iter().collect();
    let st = decide(&refs, &parse_until("mae > 1 mm/s").unwrap(), 0);
    assert_eq!(st.decision, Decision::Broken);
    let st = decide(&refs, &parse_until("coverage < 0.5").unwrap(), 0);
    assert_eq!((st.decision, st.metric), (Decision::Broken, Some(0.0)));
}
