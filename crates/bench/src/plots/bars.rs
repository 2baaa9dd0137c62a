//! Grouped bars of MAE per method for named groups of frames (speed bands, platforms), log axis.

use super::{
    DrawResult, Figure, Key, LegendEntry, PlotError, RowGroup, axis_label, both, layout, log_range,
    method_colour, method_entries, speed_tick,
};
use crate::findings::MIN_COVERAGE;
use crate::metrics::{ErrorStats, stats};
use crate::results::ResultRow;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// Grouped bars of MAE (over estimated frames) per method and group. A bar is pale when the
/// method estimated fewer than [`MIN_COVERAGE`] of the group's frames; `–` marks no estimate.
/// Groups without any frame are left out; with none left, nothing is written.
pub(crate) fn mae_bars(
    dir: &Path,
    stem: &str,
    title: &str,
    x_desc: &str,
    rows: &[ResultRow],
    methods: &[String],
    groups: &[RowGroup],
) -> Result<Vec<PathBuf>, PlotError> {
    let mut names = Vec::new();
    let mut st: Vec<Vec<ErrorStats>> = Vec::new();
    for (name, f) in groups {
        let s: Vec<ErrorStats> = methods
            .iter()
            .map(|m| stats(rows.iter().filter(|r| &r.method == m && f(r))))
            .collect();
        if s.iter().any(|x| x.frames > 0) {
            names.push(name.clone());
            st.push(s);
        }
    }
    if names.is_empty() {
        return Ok(Vec::new());
    }
    let range = log_range(st.iter().flatten().filter_map(|s| s.mae_m_s)).unwrap_or((1e-4, 1e-1));
    both(
        dir,
        stem,
        (1100, 600),
        &BarFig {
            title,
            x_desc,
            methods,
            names,
            st,
            range,
        },
    )
}

struct BarFig<'a> {
    title: &'a str,
    x_desc: &'a str,
    methods: &'a [String],
    names: Vec<String>,
    st: Vec<Vec<ErrorStats>>,
    range: (f64, f64),
}

impl Figure for BarFig<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let (lo, hi) = self.range;
        let ng = self.names.len().max(1);
        let nm = self.methods.len().max(1);
        let mut legend = method_entries(self.methods, false);
        legend.push(LegendEntry::new(
            format!("< {:.0} % of frames", 100.0 * MIN_COVERAGE),
            RGBColor(90, 90, 90),
            Key::Swatch { pale: true },
        ));
        let foot = vec![
            format!(
                "MAE over the frames each method estimated. Pale bars: the method estimated fewer than {:.0} % of the group's frames;",
                100.0 * MIN_COVERAGE
            ),
            "–: no estimate in the group. Frames per group under its name.".to_string(),
        ];
        let plot = layout(root, &legend, &foot)?;
        let mut chart = ChartBuilder::on(&plot)
            .caption(self.title, ("sans-serif", 21))
            .margin(12)
            .x_label_area_size(62)
            .y_label_area_size(78)
            .build_cartesian_2d(0f64..ng as f64, (lo..hi).log_scale())?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(0)
            .x_desc(self.x_desc)
            .y_desc("MAE (m/s)")
            .y_label_formatter(&speed_tick)
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 15))
            .draw()?;
        let w = 0.8 / nm as f64;
        for (gi, row) in self.st.iter().enumerate() {
            let frames = row.iter().map(|s| s.frames).max().unwrap_or(0);
            let under = chart.backend_coord(&(gi as f64 + 0.5, lo));
            axis_label(
                root,
                under,
                &[self.names[gi].clone(), format!("{frames} frames")],
            )?;
            for (mi, s) in row.iter().enumerate() {
                let x0 = gi as f64 + 0.1 + mi as f64 * w;
                let c = method_colour(&self.methods[mi]);
                let Some(v) = s.mae_m_s else {
                    if s.frames > 0 {
                        let p = chart.backend_coord(&(x0 + 0.45 * w, lo));
                        let (bx, by) = root.get_base_pixel();
                        root.draw(&Text::new(
                            "–",
                            (p.0 - bx - 4, p.1 - by - 18),
                            ("sans-serif", 16).into_font().color(&c),
                        ))?;
                    }
                    continue;
                };
                let rect = [(x0, lo), (x0 + w * 0.9, v.clamp(lo, hi))];
                if s.coverage() >= MIN_COVERAGE {
                    chart.draw_series(std::iter::once(Rectangle::new(rect, c.filled())))?;
                } else {
                    chart
                        .draw_series(std::iter::once(Rectangle::new(rect, c.mix(0.3).filled())))?;
                    chart.draw_series(std::iter::once(Rectangle::new(rect, c.stroke_width(1))))?;
                }
            }
        }
        Ok(())
    }
}
