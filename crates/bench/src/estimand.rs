//! The report's "What is estimated" section: the estimand in one paragraph, and planar and
//! 3-D errors shown apart per group and method, saying where v_z is and is not observed.
//!
//! Planar error: `| |(v̂x, v̂y)| − |(v̄x, v̄y)| |` (radar x–y, the horizontal plane of a level
//! radar). 3-D error: `| |v̂| − |v̄| |` over the estimates that give `vz_m_s` — an estimate without
//! it is planar-only: its 3-D error in the other tables counts the unobserved `v̄z`.

use crate::results::ResultRow;
use std::collections::BTreeSet;
use std::fmt::Write;

/// The estimand, in one paragraph (also the definition the bench scores against).
pub(crate) const ESTIMAND: &str = "**What is estimated.** A frame's velocity is the mean, over the frame's \
active chirps (every loop × chirp, each at its ramp start), of the 3-D velocity of the radar's \
array reference point (RX1's phase centre), each chirp's velocity taken in that chirp's radar axes \
(x right, y boresight, z up). A Doppler FFT, a phase slope or a Doppler fit over the frame measures \
exactly this average — the slow-time phase of a static point advances by (4π/λ)·∫v·û dt — so every \
error in this report is against it (`truth.csv`: `speed_m_s`, `vx_m_s`…; the instantaneous velocity \
at the middle chirp is kept as `inst_*` but not scored; on a vibrating UAV the two differ by \
centimetres per second). `speed` is |v̄| in 3-D. An estimate without `vz_m_s` is planar-only: in the \
tables above its error counts the v̄_z it did not observe; the table below shows the planar error \
(|v̂_xy| against |v̄_xy|) and the 3-D error of the estimates that do give v_z apart.";

/// The groups of the planar/3-D table: category, and platform kind for `platform` scenes.
fn group_of(r: &ResultRow) -> String {
    if r.category == "platform" {
        format!("platform: {}", r.platform)
    } else {
        r.category.clone()
    }
}

fn mean(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

fn mm(v: Option<f64>) -> String {
    v.map_or("—".into(), |x| format!("{:.2}", x * 1e3))
}

/// Render the section.
pub(crate) fn render_estimand(rows: &[ResultRow], methods: &[String]) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "## What is estimated: planar and 3-D errors\n\n{ESTIMAND}\n"
    );
    let _ = writeln!(
        out,
        "| group | method | estimated | with v_z | planar MAE mm/s | 3-D MAE (v_z estimated) mm/s | mean |v̄_z| truth mm/s |"
    );
    let _ = writeln!(out, "|---|---|---:|---:|---:|---:|---:|");
    let groups: BTreeSet<String> = rows.iter().map(group_of).collect();
    let mut notes = Vec::new();
    for g in &groups {
        let in_g: Vec<&ResultRow> = rows.iter().filter(|r| &group_of(r) == g).collect();
        let (mut seen, mut unseen) = (Vec::new(), Vec::new());
        for m in methods {
            let ok: Vec<&&ResultRow> = in_g
                .iter()
                .filter(|r| &r.method == m && r.speed_m_s.is_some())
                .collect();
            if ok.is_empty() {
                continue;
            }
            let planar: Vec<f64> = ok.iter().filter_map(|r| r.planar_abs_error_m_s()).collect();
            let with_vz: Vec<f64> = ok
                .iter()
                .filter(|r| r.vz_m_s.is_some())
                .filter_map(|r| r.abs_error_m_s())
                .collect();
            let vz_truth: Vec<f64> = ok.iter().map(|r| r.truth_vz_m_s.abs()).collect();
            if with_vz.is_empty() {
                unseen.push(m.as_str());
            } else {
                seen.push(format!("{m} ({}/{})", with_vz.len(), ok.len()));
            }
            let _ = writeln!(
                out,
                "| {g} | {m} | {} | {} | {} | {} | {} |",
                ok.len(),
                with_vz.len(),
                mm(mean(&planar)),
                mm(mean(&with_vz)),
                mm(mean(&vz_truth)),
            );
        }
        let seen = if seen.is_empty() {
            "no method".to_string()
        } else {
            seen.join(", ")
        };
        let unseen = if unseen.is_empty() {
            "none".to_string()
        } else {
            unseen.join(", ")
        };
        notes.push(format!(
            "- {g}: v_z observed by {seen}; planar-only: {unseen}."
        ));
    }
    let _ = writeln!(
        out,
        "\nWhere v_z is observed (estimates giving `vz_m_s`, of those with an estimate):\n"
    );
    for n in notes {
        let _ = writeln!(out, "{n}");
    }
    out.push('\n');
    out
}
