//! Estimate vs truth over time for one scene.

use super::{
    DrawResult, Figure, Key, LegendEntry, PlotError, both, draw_edge_mark, draw_marker, layout,
    method_colour, method_entries, method_marker,
};
use crate::metrics::percentile_sorted;
use crate::results::ResultRow;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Speed estimate vs truth over time for one scene: truth as a black line, each method's
/// estimates as its markers, joined only across consecutive frames that both have an estimate
/// (a frame without one leaves a gap). The y range covers the truth plus three times the 90th
/// percentile of |error| over all methods; estimates beyond it are triangles at the edge.
pub(crate) fn time_series(
    dir: &Path,
    scene: &str,
    rows: &[ResultRow],
    methods: &[String],
) -> Result<Vec<PathBuf>, PlotError> {
    let mine: Vec<&ResultRow> = rows.iter().filter(|r| r.scene == scene).collect();
    let mut truth: BTreeMap<u64, (f64, f64)> = BTreeMap::new();
    for r in &mine {
        truth.entry(r.frame).or_insert((r.t_s, r.truth_speed_m_s));
    }
    let t0 = truth.values().next().map_or(0.0, |p| p.0);
    let t1 = truth
        .values()
        .next_back()
        .map_or(1.0, |p| p.0)
        .max(t0 + 1e-3);
    let pad_t = 0.02 * (t1 - t0);
    let tmin = truth.values().map(|p| p.1).fold(f64::INFINITY, f64::min);
    let tmax = truth.values().map(|p| p.1).fold(0.0, f64::max);
    let tmin = if tmin.is_finite() { tmin } else { 0.0 };
    let mut dev: Vec<f64> = mine.iter().filter_map(|r| r.abs_error_m_s()).collect();
    dev.sort_by(f64::total_cmp);
    let d90 = percentile_sorted(&dev, 0.9).unwrap_or(0.0);
    let margin = (3.0 * d90).max(0.1 * tmax).max(0.005);
    let y = ((tmin - margin).max(0.0), tmax + margin);
    // Per method: runs of consecutive frames with an estimate.
    let series: Vec<Vec<Vec<(f64, f64)>>> = methods
        .iter()
        .map(|m| {
            let est: BTreeMap<u64, (f64, f64)> = mine
                .iter()
                .filter(|r| &r.method == m)
                .filter_map(|r| {
                    r.speed_m_s
                        .filter(|v| v.is_finite())
                        .map(|v| (r.frame, (r.t_s, v)))
                })
                .collect();
            let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
            let mut prev: Option<u64> = None;
            for f in truth.keys() {
                match est.get(f) {
                    Some(p) => {
                        if prev.is_none_or(|q| q + 1 != *f) || runs.is_empty() {
                            runs.push(Vec::new());
                        }
                        runs.last_mut().expect("pushed").push(*p);
                        prev = Some(*f);
                    }
                    None => prev = None,
                }
            }
            runs
        })
        .collect();
    let fig = SeriesFig {
        scene,
        methods,
        truth: truth.values().copied().collect(),
        series,
        t: (t0 - pad_t, t1 + pad_t),
        y,
    };
    both(dir, &format!("timeseries_{scene}"), (1100, 560), &fig)
}

struct SeriesFig<'a> {
    scene: &'a str,
    methods: &'a [String],
    truth: Vec<(f64, f64)>,
    series: Vec<Vec<Vec<(f64, f64)>>>,
    t: (f64, f64),
    y: (f64, f64),
}

impl Figure for SeriesFig<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let (y0, y1) = self.y;
        let mut legend = vec![LegendEntry::new(
            "truth",
            BLACK,
            Key::Line {
                width: 3,
                dashed: false,
                marker: None,
            },
        )];
        // A method without a single estimate in the scene says "(none)" in the legend, rather than
        // leaving the reader to look for its markers.
        legend.extend(
            method_entries(self.methods, true)
                .into_iter()
                .zip(&self.series)
                .map(|(mut e, runs)| {
                    if runs.iter().all(Vec::is_empty) {
                        e.label = format!("{} (none)", e.label);
                    }
                    e
                }),
        );
        legend.push(LegendEntry::new(
            "beyond the axis",
            RGBColor(90, 90, 90),
            Key::Edge,
        ));
        let mut beyond = 0usize;
        for runs in &self.series {
            beyond += runs
                .iter()
                .flatten()
                .filter(|p| p.1 > y1 || p.1 < y0)
                .count();
        }
        let foot = vec![
            "Truth: frame-mean speed of the array reference point. Lines join consecutive frames with an estimate; a gap is a frame without one; (none): no estimate in the scene.".to_string(),
            format!(
                "Axis: truth ± 3 × the 90th percentile of |error| (at least 10 % of the top speed); {beyond} estimate(s) beyond it drawn as triangles at the edge."
            ),
        ];
        let plot = layout(root, &legend, &foot)?;
        let mut chart = ChartBuilder::on(&plot)
            .caption(
                format!("{}: speed estimate vs truth", self.scene),
                ("sans-serif", 20),
            )
            .margin(12)
            .x_label_area_size(48)
            .y_label_area_size(78)
            .build_cartesian_2d(self.t.0..self.t.1, y0..y1)?;
        chart
            .configure_mesh()
            .x_desc("time t (s)")
            .y_desc("speed (m/s)")
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 15))
            .draw()?;
        chart.draw_series(LineSeries::new(
            self.truth.iter().cloned(),
            BLACK.stroke_width(3),
        ))?;
        for (mi, m) in self.methods.iter().enumerate() {
            let c = method_colour(m);
            let mk = method_marker(m);
            for run in &self.series[mi] {
                let clamped: Vec<(f64, f64)> =
                    run.iter().map(|&(t, v)| (t, v.clamp(y0, y1))).collect();
                if clamped.len() > 1 {
                    chart.draw_series(LineSeries::new(clamped.iter().cloned(), c.mix(0.6)))?;
                }
                for &(t, v) in run {
                    if v > y1 || v < y0 {
                        let p = chart.backend_coord(&(t, if v > y1 { y1 } else { y0 }));
                        let up = v > y1;
                        draw_edge_mark(root, (p.0, if up { p.1 + 1 } else { p.1 - 1 }), up, c)?;
                    } else {
                        let p = chart.backend_coord(&(t, v));
                        draw_marker(root, mk, p, c, 4)?;
                    }
                }
            }
        }
        Ok(())
    }
}
