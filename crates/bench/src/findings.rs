//! The report's automatic findings: which method wins a group of frames, weighing coverage
//! and chance, never the lowest MAE alone.
//!
//! Rule. A method *covers* a group when it estimates at least [`MIN_COVERAGE`] of the group's
//! frames. Among the covering methods, the one of lowest MAE *wins* only when, against every
//! other covering method, the 95 % confidence interval of the paired MAE difference — over the
//! frames both estimated, by [`crate::bootstrap::paired_mean_diff`] (percentile bootstrap,
//! seeded) — lies wholly below zero. Otherwise the group is a *tie* between the leader and the
//! methods it does not beat; with a single covering method it is *uncontested*; with none,
//! *no method covers this group*. Methods under the coverage bar with a lower MAE than the
//! verdict's method are named, with their coverage, so nobody mistakes them for winners.

use crate::bootstrap::{DEFAULT_RESAMPLES, PairedInterval, paired_mean_diff};
use crate::metrics::{ErrorStats, stats};
use crate::results::ResultRow;
use std::collections::BTreeMap;
use std::fmt::Write;

/// Fraction of a group's frames a method must estimate to be ranked.
pub(crate) const MIN_COVERAGE: f64 = 0.8;
/// Two-sided confidence level of the paired intervals.
pub(crate) const CONFIDENCE: f64 = 0.95;
/// Seed of every bootstrap in the findings (the report is a pure function of the rows).
const SEED: u64 = 0x16_f1_4d_00;

/// One method's standing in a group.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Standing {
    /// Method name.
    pub method: String,
    /// Its statistics over the group.
    pub stats: ErrorStats,
}

impl Standing {
    fn covers(&self) -> bool {
        self.stats.frames > 0 && self.stats.coverage() >= MIN_COVERAGE
    }
    fn mae(&self) -> f64 {
        self.stats.mae_m_s.unwrap_or(f64::INFINITY)
    }
}

/// The leader against one rival: the interval of `mean(|e_leader| − |e_rival|)` (m/s) over the
/// frames both estimated (`None`: fewer than two such frames).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Duel {
    /// The rival.
    pub rival: Standing,
    /// The paired interval.
    pub interval: Option<PairedInterval>,
}

impl Duel {
    fn beaten(&self) -> bool {
        self.interval.is_some_and(|i| i.a_smaller())
    }
}

/// The verdict on one group.
// A few verdicts per report: the size of the largest variant does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Verdict {
    /// No method has an estimate in the group.
    NoEstimate,
    /// No method estimates ≥ [`MIN_COVERAGE`] of the frames; `best` estimates the most.
    Uncovered {
        /// The method with the most estimated frames (lowest MAE among equals).
        best: Standing,
    },
    /// One method covers the group; there is nobody to beat.
    Uncontested {
        /// That method.
        leader: Standing,
    },
    /// The leader beats every other covering method beyond the interval.
    Win {
        /// The winner.
        leader: Standing,
        /// Its duel against the closest rival (the one of next-lowest MAE).
        closest: Duel,
    },
    /// The leader does not beat at least one covering rival beyond chance.
    Tie {
        /// Lowest MAE among the covering methods.
        leader: Standing,
        /// The rivals it does not beat.
        unbeaten: Vec<Duel>,
    },
}

/// Per-frame absolute errors of one method in a group, keyed by (scene, frame).
fn errors<'a>(rows: &[&'a ResultRow], method: &str) -> BTreeMap<(&'a str, u64), f64> {
    rows.iter()
        .filter(|r| r.method == method)
        .filter_map(|r| r.abs_error_m_s().map(|e| ((r.scene.as_str(), r.frame), e)))
        .collect()
}

fn duel(rows: &[&ResultRow], leader: &Standing, rival: &Standing, seed: u64) -> Duel {
    let a = errors(rows, &leader.method);
    let b = errors(rows, &rival.method);
    let (mut ea, mut eb) = (Vec::new(), Vec::new());
    for (k, x) in &a {
        if let Some(y) = b.get(k) {
            ea.push(*x);
            eb.push(*y);
        }
    }
    let interval = if ea.len() >= 2 {
        paired_mean_diff(&ea, &eb, DEFAULT_RESAMPLES, CONFIDENCE, seed)
    } else {
        None
    };
    Duel {
        rival: rival.clone(),
        interval,
    }
}

/// The standings of `methods` over `rows` (one group's rows, any methods).
pub(crate) fn standings(rows: &[&ResultRow], methods: &[String]) -> Vec<Standing> {
    methods
        .iter()
        .map(|m| Standing {
            method: m.clone(),
            stats: stats(rows.iter().copied().filter(|r| &r.method == m)),
        })
        .filter(|s| s.stats.frames > 0)
        .collect()
}

/// Apply the rule to one group's rows. `seed` feeds the bootstraps (the caller derives it from
/// the group, so that every group has its own stream and the report stays reproducible).
pub(crate) fn verdict(rows: &[&ResultRow], methods: &[String], seed: u64) -> Verdict {
    let st = standings(rows, methods);
    if st.iter().all(|s| s.stats.estimated == 0) {
        return Verdict::NoEstimate;
    }
    let mut covering: Vec<&Standing> = st.iter().filter(|s| s.covers()).collect();
    covering.sort_by(|a, b| a.mae().total_cmp(&b.mae()).then(a.method.cmp(&b.method)));
    let Some(leader) = covering.first().copied() else {
        let best = st
            .iter()
            .max_by(|a, b| {
                a.stats
                    .estimated
                    .cmp(&b.stats.estimated)
                    .then(b.mae().total_cmp(&a.mae()))
                    .then(b.method.cmp(&a.method))
            })
            .expect("a method has an estimate");
        return Verdict::Uncovered { best: best.clone() };
    };
    if covering.len() == 1 {
        return Verdict::Uncontested {
            leader: leader.clone(),
        };
    }
    let duels: Vec<Duel> = covering[1..]
        .iter()
        .enumerate()
        .map(|(i, r)| duel(rows, leader, r, seed.wrapping_add(i as u64)))
        .collect();
    let unbeaten: Vec<Duel> = duels.iter().filter(|d| !d.beaten()).cloned().collect();
    if unbeaten.is_empty() {
        Verdict::Win {
            leader: leader.clone(),
            closest: duels.into_iter().next().expect("two covering methods"),
        }
    } else {
        Verdict::Tie {
            leader: leader.clone(),
            unbeaten,
        }
    }
}

fn mm(v: f64) -> String {
    format!("{:.2}", v * 1e3)
}

fn who(s: &Standing) -> String {
    match s.stats.mae_m_s {
        Some(v) => format!(
            "{} {} mm/s on {}/{}",
            s.method,
            mm(v),
            s.stats.estimated,
            s.stats.frames
        ),
        None => format!("{} no estimate on {} frames", s.method, s.stats.frames),
    }
}

/// `[lo, hi]` of the interval in mm/s, leader minus rival.
fn ci(i: &Option<PairedInterval>) -> String {
    match i {
        Some(i) => format!(
            "Δ {} mm/s, {:.0} % CI [{}, {}] over {} common frames",
            mm(i.mean_diff),
            100.0 * i.confidence,
            mm(i.lo),
            mm(i.hi),
            i.n
        ),
        None => "fewer than 2 common frames".into(),
    }
}

/// A seed per group name (FNV-1a), mixed with [`SEED`].
pub(crate) fn group_seed(name: &str) -> u64 {
    name.bytes().fold(0xcbf2_9ce4_8422_2325u64 ^ SEED, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

/// What the verdict's method is (for counting): `Some(method)` for a win.
#[cfg(test)]
pub(crate) fn winner(v: &Verdict) -> Option<&str> {
    match v {
        Verdict::Win { leader, .. } => Some(&leader.method),
        _ => None,
    }
}

/// The sentence for one group (no trailing period), e.g.
/// `High: **doppler-lsq wins** (doppler-lsq 0.52 mm/s on 30/30; closest kellner …)`.
pub(crate) fn describe(
    group: &str,
    rows: &[&ResultRow],
    methods: &[String],
    v: &Verdict,
) -> String {
    let mut s = match v {
        Verdict::NoEstimate => format!("{group}: no method has an estimate"),
        Verdict::Uncovered { best } => format!(
            "{group}: **no method covers this group** (none estimates ≥ {:.0} % of its frames; most: {})",
            100.0 * MIN_COVERAGE,
            who(best)
        ),
        Verdict::Uncontested { leader } => format!(
            "{group}: only {} covers it ({}; nobody to beat)",
            leader.method,
            who(leader)
        ),
        Verdict::Win { leader, closest } => format!(
            "{group}: **{} wins** ({}; closest {}: {})",
            leader.method,
            who(leader),
            who(&closest.rival),
            ci(&closest.interval)
        ),
        Verdict::Tie { leader, unbeaten } => {
            let others: Vec<String> = unbeaten
                .iter()
                .map(|d| format!("{} ({})", who(&d.rival), ci(&d.interval)))
                .collect();
            format!(
                "{group}: **tie** — lowest MAE {}, not beyond chance against {}",
                who(leader),
                others.join("; ")
            )
        }
    };
    // Methods with a lower MAE that do not cover the group.
    let bar = match v {
        Verdict::Uncontested { leader }
        | Verdict::Win { leader, .. }
        | Verdict::Tie { leader, .. } => leader.mae(),
        _ => f64::INFINITY,
    };
    if bar.is_finite() {
        let under: Vec<String> = standings(rows, methods)
            .into_iter()
            .filter(|x| !x.covers() && x.mae() < bar)
            .map(|x| who(&x))
            .collect();
        if !under.is_empty() {
            let _ = write!(
                s,
                "; lower MAE but under {:.0} % coverage: {}",
                100.0 * MIN_COVERAGE,
                under.join(", ")
            );
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::results::SceneTag;

    /// Rows of method `m` on scene "s": frame f has error `err(f)`, or no estimate.
    fn rows(m: &str, n: u64, err: impl Fn(u64) -> Option<f64>) -> Vec<ResultRow> {
        (0..n)
            .map(|f| {
                let tag = SceneTag {
                    scene: "s",
                    category: "stress",
                    label: "s",
                    platform: "ugv",
                };
                let mut r = ResultRow::pending(
                    tag,
                    f,
                    0.1 * f as f64,
                    crate::results::RowTruth::from_velocity([0.0, 1.0, 0.0]),
                    m,
                    None,
                );
                r.speed_m_s = err(f).map(|e| 1.0 + e);
                r.status = if r.speed_m_s.is_some() {
                    crate::results::RowStatus::Ok
                } else {
                    crate::results::RowStatus::NoEstimate("no".into())
                };
                r
            })
            .collect()
    }

    /// A deterministic ±1 pattern (frame-to-frame scatter).
    fn wiggle(f: u64) -> f64 {
        if (f * 7 + 3) % 5 < 2 { 1.0 } else { -1.0 }
    }

    fn judge(all: &[ResultRow]) -> (Verdict, String) {
        let refs: Vec<&ResultRow> = all.iter().collect();
        let ms = crate::report::methods(all);
        let v = verdict(&refs, &ms, group_seed("g"));
        let s = describe("g", &refs, &ms, &v);
        (v, s)
    }

    #[test]
    fn a_method_on_one_frame_in_thirty_does_not_win_and_is_named() {
        let mut all = rows("argmax", 30, |f| (f == 4).then_some(0.001));
        all.extend(rows("lsq", 30, |f| Some(0.010 + 0.001 * wiggle(f))));
        all.extend(rows("kellner", 30, |f| Some(0.030 + 0.002 * wiggle(f))));
        let (v, s) = judge(&all);
        assert_eq!(winner(&v), Some("lsq"), "{s}");
        assert!(s.contains("**lsq wins**"), "{s}");
        assert!(
            s.contains("lower MAE but under 80 % coverage: argmax 1.00 mm/s on 1/30"),
            "{s}"
        );
        let Verdict::Win { closest, .. } = &v else {
            unreachable!()
        };
        assert_eq!(closest.rival.method, "kellner");
        let ci = closest.interval.unwrap();
        assert!(ci.hi < 0.0 && ci.n == 30, "{ci:?}");
    }

    #[test]
    fn a_lead_inside_the_interval_is_a_tie() {
        // 0.18 mm/s apart with ±5 mm/s frame-to-frame scatter of the difference.
        let mut all = rows("a", 30, |f| Some(0.010 + 0.005 * wiggle(f)));
        all.extend(rows("b", 30, |f| Some(0.01018 + 0.005 * wiggle(f + 1))));
        let (v, s) = judge(&all);
        assert!(matches!(v, Verdict::Tie { .. }), "{s}");
        assert!(s.contains("**tie**") && !s.contains("wins"), "{s}");
        // The same gap with no scatter is a win.
        let mut all = rows("a", 30, |_| Some(0.010));
        all.extend(rows("b", 30, |_| Some(0.01018)));
        assert_eq!(winner(&judge(&all).0), Some("a"));
    }

    #[test]
    fn coverage_below_eighty_percent_everywhere_means_no_method_covers_the_group() {
        // 23/30 = 77 % and 6/30: nobody covers; 24/30 = 80 % exactly covers.
        let mut all = rows("imu", 30, |f| (f < 23).then_some(0.002));
        all.extend(rows("lsq", 30, |f| (f % 5 == 0).then_some(0.001)));
        let (v, s) = judge(&all);
        assert!(matches!(v, Verdict::Uncovered { .. }), "{s}");
        assert!(s.contains("**no method covers this group**"), "{s}");
        assert!(s.contains("most: imu 2.00 mm/s on 23/30"), "{s}");
        let mut all = rows("imu", 30, |f| (f < 24).then_some(0.002));
        all.extend(rows("lsq", 30, |f| (f % 5 == 0).then_some(0.001)));
        let (v, s) = judge(&all);
        assert!(matches!(v, Verdict::Uncontested { .. }), "{s}");
        assert!(s.contains("only imu covers it"), "{s}");
        assert!(winner(&v).is_none());
    }

    #[test]
    fn the_table_finding_tallies_wins_ties_and_uncovered_groups() {
        use crate::report::{Group, Table, finding, table_stats};
        let mut all = rows("a", 30, |_| Some(0.001));
        all.extend(rows("b", 30, |_| Some(0.005)));
        let mut other = rows("a", 30, |_| None);
        for r in &mut other {
            r.scene = "t".into();
        }
        all.extend(other);
        let table = Table {
            title: "T".into(),
            note: String::new(),
            groups: vec![
                Group {
                    name: "s".into(),
                    paper_mae_m_s: None,
                    filter: Box::new(|r: &ResultRow| r.scene == "s"),
                },
                Group {
                    name: "t".into(),
                    paper_mae_m_s: None,
                    filter: Box::new(|r: &ResultRow| r.scene == "t"),
                },
                Group {
                    name: "empty".into(),
                    paper_mae_m_s: None,
                    filter: Box::new(|_: &ResultRow| false),
                },
            ],
        };
        let ms = crate::report::methods(&all);
        let st = table_stats(&all, &table, &ms);
        let f = finding(&all, &table, &ms, &st);
        assert!(f.starts_with("a wins 1/2, 1/2 not covered"), "{f}");
        assert!(
            f.contains("s: **a wins**") && f.contains("t: no method has an estimate"),
            "{f}"
        );
        assert!(!f.contains("empty"), "{f}");
        // Same rows, same text (seeded bootstrap).
        assert_eq!(f, finding(&all, &table, &ms, &st));
    }
}
