//! Box plot of |speed error| per method over the frames it estimated (log axis), like the
//! paper's overall figure.

use super::{
    DrawResult, Figure, Key, LegendEntry, PlotError, axis_label, both, draw_edge_mark, layout,
    log_range, method_colour, method_entries, speed_tick,
};
use crate::metrics::percentile_sorted;
use crate::results::ResultRow;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// Box plot of |error| per method. Box: quartiles; line: median; whiskers: 5th–95th
/// percentile; dots: frames beyond the whiskers; triangles: frames beyond the axis (counted).
/// Only frames with an estimate enter; each method's `estimated/frames` is under its name.
pub(crate) fn error_boxplot(
    dir: &Path,
    rows: &[ResultRow],
    methods: &[String],
) -> Result<Vec<PathBuf>, PlotError> {
    let per: Vec<Per> = methods
        .iter()
        .map(|m| {
            let mine: Vec<&ResultRow> = rows.iter().filter(|r| &r.method == m).collect();
            let mut e: Vec<f64> = mine.iter().filter_map(|r| r.abs_error_m_s()).collect();
            e.sort_by(f64::total_cmp);
            Per {
                frames: mine.len(),
                errors: e,
            }
        })
        .collect();
    // The axis holds every method's 5th–95th percentile; the rest is marked at the edges.
    let range = log_range(per.iter().flat_map(|p| {
        [
            percentile_sorted(&p.errors, 0.05),
            percentile_sorted(&p.errors, 0.95),
        ]
        .into_iter()
        .flatten()
    }))
    .unwrap_or((1e-4, 1e-1));
    both(
        dir,
        "error_boxplot",
        (1100, 600),
        &BoxFig {
            methods,
            per,
            range,
        },
    )
}

struct Per {
    frames: usize,
    errors: Vec<f64>,
}

struct BoxFig<'a> {
    methods: &'a [String],
    per: Vec<Per>,
    range: (f64, f64),
}

impl Figure for BoxFig<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let (lo, hi) = self.range;
        let n = self.methods.len().max(1);
        let mut legend = method_entries(self.methods, false);
        legend.push(LegendEntry::new(
            "beyond the axis",
            RGBColor(90, 90, 90),
            Key::Edge,
        ));
        let foot = vec![
            "Box: 25th–75th percentile; line: median; whiskers: 5th–95th percentile; dots: frames beyond the whiskers;".to_string(),
            "triangles: frames beyond the axis (count beside). Only frames with an estimate count (estimated/frames under each name).".to_string(),
        ];
        let plot = layout(root, &legend, &foot)?;
        let mut chart = ChartBuilder::on(&plot)
            .caption(
                "Absolute speed error per method (frames with an estimate)",
                ("sans-serif", 21),
            )
            .margin(12)
            .x_label_area_size(52)
            .y_label_area_size(78)
            .build_cartesian_2d(0f64..n as f64, (lo..hi).log_scale())?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(0)
            .y_desc("|speed error| (m/s)")
            .y_label_formatter(&speed_tick)
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 15))
            .draw()?;
        for (i, (m, p)) in self.methods.iter().zip(&self.per).enumerate() {
            let xm = i as f64 + 0.5;
            let under = chart.backend_coord(&(xm, lo));
            axis_label(
                root,
                under,
                &[m.clone(), format!("{}/{}", p.errors.len(), p.frames)],
            )?;
            let e = &p.errors;
            let (Some(p5), Some(q1), Some(q2), Some(q3), Some(p95)) = (
                percentile_sorted(e, 0.05),
                percentile_sorted(e, 0.25),
                percentile_sorted(e, 0.5),
                percentile_sorted(e, 0.75),
                percentile_sorted(e, 0.95),
            ) else {
                continue;
            };
            let cl = |v: f64| v.clamp(lo, hi);
            let (x0, x1) = (i as f64 + 0.25, i as f64 + 0.75);
            let c = method_colour(m);
            chart.draw_series(std::iter::once(Rectangle::new(
                [(x0, cl(q1)), (x1, cl(q3))],
                c.mix(0.35).filled(),
            )))?;
            chart.draw_series(std::iter::once(Rectangle::new(
                [(x0, cl(q1)), (x1, cl(q3))],
                c.stroke_width(2),
            )))?;
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(x0, cl(q2)), (x1, cl(q2))],
                BLACK.stroke_width(2),
            )))?;
            for (a, b) in [(p5, q1), (q3, p95)] {
                chart.draw_series(std::iter::once(PathElement::new(
                    vec![(xm, cl(a)), (xm, cl(b))],
                    c.stroke_width(2),
                )))?;
            }
            for w in [p5, p95] {
                chart.draw_series(std::iter::once(PathElement::new(
                    vec![(xm - 0.1, cl(w)), (xm + 0.1, cl(w))],
                    c.stroke_width(2),
                )))?;
            }
            let inside: Vec<(f64, f64)> = e
                .iter()
                .filter(|&&v| (v < p5 || v > p95) && v >= lo && v <= hi)
                .map(|&v| (xm, v))
                .collect();
            chart.draw_series(inside.iter().map(|&p| Circle::new(p, 2, c.filled())))?;
            let above = e.iter().filter(|&&v| v > hi).count();
            let below = e.iter().filter(|&&v| v < lo).count();
            for (count, y, up) in [(above, hi, true), (below, lo, false)] {
                if count == 0 {
                    continue;
                }
                let px = chart.backend_coord(&(xm, y));
                let py = if up { px.1 + 2 } else { px.1 - 2 };
                draw_edge_mark(root, (px.0, py), up, c)?;
                let (bx, by) = root.get_base_pixel();
                root.draw(&Text::new(
                    format!("{count}"),
                    (px.0 + 8 - bx, py - by + if up { 0 } else { -12 }),
                    ("sans-serif", 12).into_font().color(&c),
                ))?;
            }
        }
        Ok(())
    }
}
