//! `report.md`: tables per method × category with the paper's figures beside ours, and a short
//! automatic finding per table. A pure function of the (sorted) rows and the run's metadata.

use crate::metrics::{ErrorStats, stats};
use crate::results::ResultRow;
use std::collections::BTreeSet;
use std::fmt::Write;

/// A named group of frames within a table, with the paper's figure for it when there is one.
pub struct Group {
    /// Row label.
    pub name: String,
    /// The paper's reported MAE for this group (m/s), for RadarTrack on real hardware.
    pub paper_mae_m_s: Option<f64>,
    /// Which rows belong to the group.
    pub filter: Box<dyn Fn(&ResultRow) -> bool>,
}

/// One table of the report.
pub struct Table {
    /// Section title.
    pub title: String,
    /// What the table groups by, in one sentence.
    pub note: String,
    /// Its groups, in order.
    pub groups: Vec<Group>,
}

/// The speed bands of the paper (m/s), disjoint: sub-Doppler below one Doppler bin, then
/// Low up to 0.25, Mid 0.25–0.61, High from 0.61 (the paper's High band ends at 1.05 m/s, the
/// fastest speed scene; its truth wobbles a little above with the suspension).
pub(crate) fn speed_band(speed_m_s: f64, doppler_bin_m_s: f64) -> &'static str {
    if speed_m_s < doppler_bin_m_s {
        "sub-Doppler"
    } else if speed_m_s < 0.25 {
        "Low"
    } else if speed_m_s < 0.61 {
        "Mid"
    } else {
        "High"
    }
}

fn fmt_mm(v: Option<f64>) -> String {
    v.map_or("—".into(), |x| format!("{:.2}", x * 1e3))
}

fn fmt_ratio(v: Option<f64>) -> String {
    v.map_or("—".into(), |x| format!("{x:.2}"))
}

/// The methods present in the rows, in a stable order (alphabetical).
pub(crate) fn methods(rows: &[ResultRow]) -> Vec<String> {
    let set: BTreeSet<&str> = rows.iter().map(|r| r.method.as_str()).collect();
    set.into_iter().map(String::from).collect()
}

/// Statistics of every method in every group of a table: `[group][method]`.
pub(crate) fn table_stats(
    rows: &[ResultRow],
    table: &Table,
    methods: &[String],
) -> Vec<Vec<ErrorStats>> {
    table
        .groups
        .iter()
        .map(|g| {
            methods
                .iter()
                .map(|m| stats(rows.iter().filter(|r| &r.method == m && (g.filter)(r))))
                .collect()
        })
        .collect()
}

/// A one-paragraph finding for a table: per group, the verdict of [`crate::findings`] — a
/// method wins only when it covers ≥ 80 % of the frames and its lead over every other covering
/// method is beyond the 95 % interval of the paired MAE difference; else a tie or no method
/// covers the group — and where our RadarTrack stands against the paper's figure.
pub(crate) fn finding(
    rows: &[ResultRow],
    table: &Table,
    methods: &[String],
    st: &[Vec<ErrorStats>],
) -> String {
    use crate::findings::{Verdict, describe, group_seed, verdict};
    let mut lines = Vec::new();
    let mut wins: Vec<(String, usize)> = Vec::new();
    let (mut ties, mut uncovered, mut uncontested, mut groups) = (0, 0, 0, 0);
    for (gi, g) in table.groups.iter().enumerate() {
        let mine: Vec<&ResultRow> = rows.iter().filter(|r| (g.filter)(r)).collect();
        if mine.is_empty() {
            continue;
        }
        groups += 1;
        let v = verdict(
            &mine,
            methods,
            group_seed(&format!("{}/{}", table.title, g.name)),
        );
        match &v {
            Verdict::Win { leader, .. } => match wins.iter_mut().find(|(m, _)| *m == leader.method)
            {
                Some(w) => w.1 += 1,
                None => wins.push((leader.method.clone(), 1)),
            },
            Verdict::Tie { .. } => ties += 1,
            Verdict::Uncontested { .. } => uncontested += 1,
            Verdict::Uncovered { .. } | Verdict::NoEstimate => uncovered += 1,
        }
        let mut s = describe(&g.name, &mine, methods, &v);
        if let (Some(p), Some(i)) = (
            g.paper_mae_m_s,
            methods.iter().position(|x| x == "radartrack"),
        ) && let Some(ours) = st[gi][i].mae_m_s
        {
            let _ = write!(
                s,
                "; our radartrack {} mm/s on {}/{} vs the paper's {} mm/s",
                fmt_mm(Some(ours)),
                st[gi][i].estimated,
                st[gi][i].frames,
                fmt_mm(Some(p))
            );
        }
        lines.push(s);
    }
    if groups == 0 {
        return "No group has frames.".into();
    }
    wins.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    let mut tally: Vec<String> = wins
        .iter()
        .map(|(m, n)| format!("{m} wins {n}/{groups}"))
        .collect();
    for (n, what) in [
        (ties, "tie"),
        (uncontested, "uncontested"),
        (uncovered, "not covered"),
    ] {
        if n > 0 {
            tally.push(format!("{n}/{groups} {what}"));
        }
    }
    format!(
        "{} (a win needs ≥ {:.0} % of the group's frames estimated and a lead beyond the {:.0} % CI of the paired MAE difference). {}.",
        tally.join(", "),
        100.0 * crate::findings::MIN_COVERAGE,
        100.0 * crate::findings::CONFIDENCE,
        lines.join("; ")
    )
}

/// Render one table as Markdown.
pub(crate) fn render_table(rows: &[ResultRow], table: &Table, methods: &[String]) -> String {
    let st = table_stats(rows, table, methods);
    let mut out = String::new();
    let _ = writeln!(out, "## {}\n\n{}\n", table.title, table.note);
    let _ = writeln!(
        out,
        "| group | method | frames | estimated | MAE mm/s | median mm/s | p90 mm/s | RMSE mm/s | RMSE/CRB | paper MAE mm/s |"
    );
    let _ = writeln!(out, "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    for (gi, g) in table.groups.iter().enumerate() {
        for (mi, m) in methods.iter().enumerate() {
            let s = &st[gi][mi];
            if s.frames == 0 {
                continue;
            }
            let paper = if m == "radartrack" {
                fmt_mm(g.paper_mae_m_s)
            } else {
                String::new()
            };
            let _ = writeln!(
                out,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                g.name,
                m,
                s.frames,
                s.estimated,
                fmt_mm(s.mae_m_s),
                fmt_mm(s.median_m_s),
                fmt_mm(s.p90_m_s),
                fmt_mm(s.rmse_m_s),
                fmt_ratio(s.rmse_over_crb),
                paper
            );
        }
    }
    let _ = writeln!(
        out,
        "\n**Finding.** {}\n",
        finding(rows, table, methods, &st)
    );
    out
}

/// The "Uncertainty calibration" section: per group of `tables` and method, the 2σ coverage
/// and median |error|/σ of the methods' own σ, their mean error and whether it is a bias; then
/// one line counting the "ok" estimates above `v_max_m_s` or off by more than 10σ.
pub(crate) fn render_calibration(
    rows: &[ResultRow],
    tables: &[Table],
    methods: &[String],
    v_max_of: &dyn Fn(&ResultRow) -> Option<f64>,
) -> String {
    let mut out = String::new();
    out.push_str(
        "## Uncertainty calibration

",
    );
    out.push_str(
        "Every estimate carries its own σ of the speed (`sigma_speed_m_s`: the covariance of its \
         velocity fit, scaled up by its residuals; docs/CRB.md). Errors here are against what the \
         method estimated: the 3-D speed when it gives v_z, the horizontal speed when it reports \
         v_z as not observed. A right σ with Gaussian errors covers 95.4 % of frames at 2σ and \
         gives a median |error|/σ of 0.67. *biased*: the mean error exceeds 0.1 × the RMS CRB and \
         3 standard errors; such a method may beat the bound.\n\n",
    );
    let _ = writeln!(
        out,
        "| table | group | method | with σ | 2σ coverage | median \\|err\\|/σ | mean error mm/s | biased |"
    );
    let _ = writeln!(out, "|---|---|---|---:|---:|---:|---:|---|");
    for t in tables {
        let st = table_stats(rows, t, methods);
        for (gi, g) in t.groups.iter().enumerate() {
            for (mi, m) in methods.iter().enumerate() {
                let s = &st[gi][mi];
                if s.with_sigma == 0 {
                    continue;
                }
                let _ = writeln!(
                    out,
                    "| {} | {} | {} | {} | {} | {} | {} | {} |",
                    t.title,
                    g.name,
                    m,
                    s.with_sigma,
                    s.coverage_2sigma
                        .map_or("—".into(), |c| format!("{:.1} %", 100.0 * c)),
                    fmt_ratio(s.median_error_over_sigma),
                    fmt_mm(s.mean_error_m_s),
                    match s.biased {
                        Some(true) => "yes",
                        Some(false) => "no",
                        None => "—",
                    }
                );
            }
        }
    }
    let bad = crate::metrics::implausible_ok(rows, v_max_of);
    let mut vmaxes: Vec<f64> = rows.iter().filter_map(v_max_of).collect();
    vmaxes.sort_by(f64::total_cmp);
    vmaxes.dedup();
    let vmax = match (vmaxes.first(), vmaxes.last()) {
        (Some(lo), Some(hi)) if lo == hi => format!("v_max = {lo:.3} m/s"),
        (Some(lo), Some(hi)) => {
            format!("the scene's own radar's v_max, {lo:.3}–{hi:.3} m/s in this suite")
        }
        _ => "v_max (unknown for this run)".into(),
    };
    if bad.is_empty() {
        let _ = writeln!(
            out,
            "\n**Implausible \"ok\" estimates** (speed above {vmax}, or |error| > 10σ): none in {} rows.\n",
            rows.len()
        );
    } else {
        let list: Vec<String> = bad
            .iter()
            .take(12)
            .map(|r| {
                format!(
                    "`{}` frame {} {} ({} mm/s off, σ {} mm/s)",
                    r.scene,
                    r.frame,
                    r.method,
                    fmt_mm(r.estimand_abs_error_m_s()),
                    fmt_mm(r.sigma_speed_m_s)
                )
            })
            .collect();
        let _ = writeln!(
            out,
            "\n**Implausible \"ok\" estimates** (speed above {vmax}, or |error| > 10σ): {} of {} rows{} — {}{}.\n",
            bad.len(),
            rows.len(),
            implausible_breakdown(&bad),
            list.join("; "),
            if bad.len() > 12 { "; …" } else { "" }
        );
    }
    out
}

/// ` (by method: a 3, b 1; N of them …)` for the implausible line: which methods, and how
/// many rows an unestimated v_z explains. A planar fit reads `v_z·sin φ_i` of each point at
/// elevation φ_i into its radial velocities (docs/CRB.md §8). Where the method gives its
/// `∂speed/∂v_z` (`dspeed_dvz`), a row is its v_z leak when its signed error less
/// `dspeed_dvz·v_z` (the truth's v_z) is within 10 σ — the error is what the fit's own
/// geometry passes on of the true v_z. Without the gradient, only a necessary condition is
/// counted: a planar row whose |v_z| exceeds its error.
fn implausible_breakdown(bad: &[&ResultRow]) -> String {
    let mut by: std::collections::BTreeMap<&str, usize> = Default::default();
    for r in bad {
        *by.entry(r.method.as_str()).or_default() += 1;
    }
    let methods: Vec<String> = by.iter().map(|(m, n)| format!("{m} {n}")).collect();
    let leak = bad
        .iter()
        .filter(|r| {
            match (
                crate::metrics::signed_estimand_error(r),
                r.dspeed_dvz,
                r.sigma_speed_m_s,
            ) {
                (Some(e), Some(g), Some(s)) => (e - g * r.truth_vz_m_s).abs() <= 10.0 * s,
                _ => false,
            }
        })
        .count();
    let vz = bad
        .iter()
        .filter(|r| {
            r.dspeed_dvz.is_none()
                && r.vx_m_s.is_some()
                && r.vz_m_s.is_none()
                && r.estimand_abs_error_m_s()
                    .is_some_and(|e| r.truth_vz_m_s.abs() > e)
        })
        .count();
    format!(
        " (by method: {}; {leak} of them the fit's own leak of the true v_z, which it did not estimate: within 10 σ once its ∂speed/∂v_z × v_z is taken off; {vz} more planar, without that gradient, with |v_z| > |error|)",
        methods.join(", ")
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bands_are_disjoint_and_ordered() {
        let bin = 0.0496;
        assert_eq!(speed_band(0.015, bin), "sub-Doppler");
        assert_eq!(speed_band(0.06, bin), "Low");
        assert_eq!(speed_band(0.25, bin), "Mid");
        assert_eq!(speed_band(0.61, bin), "High");
        assert_eq!(speed_band(1.05, bin), "High");
        assert_eq!(speed_band(1.06, bin), "High");
    }

    #[test]
    fn the_implausible_breakdown_counts_methods_and_rows_an_unobserved_vz_explains() {
        let row = |method: &str, vz_truth: f64, est_vy: f64, vz_est: Option<f64>| {
            let mut r = ResultRow::pending(
                crate::results::SceneTag {
                    scene: "s",
                    category: "c",
                    label: "l",
                    platform: "uav",
                },
                0,
                0.0,
                crate::results::RowTruth::from_velocity([0.0, 0.2, vz_truth]),
                method,
                None,
            );
            r.vx_m_s = Some(0.0);
            r.vy_m_s = Some(est_vy);
            r.vz_m_s = vz_est;
            r.speed_m_s = Some(est_vy.hypot(vz_est.unwrap_or(0.0)));
            r.sigma_speed_m_s = Some(1e-5);
            r.status = crate::results::RowStatus::Ok;
            r
        };
        let with_gradient = |g: f64, vz_truth: f64| {
            let mut r = row("c", vz_truth, 0.203, None);
            r.dspeed_dvz = Some(g);
            r
        };
        let rows = [
            row("a", 0.1, 0.203, None), // planar, 3 mm/s off, |v_z| 100 mm/s: explained
            row("a", 0.001, 0.203, None), // planar, 3 mm/s off, |v_z| 1 mm/s: not
            row("b", 0.1, 0.203, Some(0.1)), // 3-D: v_z was estimated, not explained by it
            // 3 mm/s off with ∂speed/∂v_z = 0.03 and v_z = 0.1 m/s: exactly its leak.
            with_gradient(0.03, 0.1),
            // The same gradient, but v_z = 0.05: a 1.5 mm/s leak leaves 1.5 mm/s ≫ 10 σ.
            with_gradient(0.03, 0.05),
        ];
        let bad: Vec<&ResultRow> = rows.iter().collect();
        assert_eq!(
            implausible_breakdown(&bad),
            " (by method: a 2, b 1, c 2; 1 of them the fit's own leak of the true v_z, which it did not estimate: within 10 σ once its ∂speed/∂v_z × v_z is taken off; 1 more planar, without that gradient, with |v_z| > |error|)"
        );
    }
}
