//! MAE against a swept parameter, with the Cramér–Rao bound and the Doppler bin width.

use super::{
    DrawResult, Figure, Key, LegendEntry, PlotError, both, draw_marker, layout, log_range,
    method_colour, method_entries, method_marker, speed_tick,
};
use crate::metrics::stats;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// Error against a swept parameter: MAE per method (lines and markers, over estimated
/// frames), the RMS Cramér–Rao bound (dashed black) and the Doppler bin width (grey) — log y;
/// log x for speed. The y axis holds the bound and every MAE (nothing is clipped).
pub(crate) fn sweep_plot(
    dir: &Path,
    param: crate::sweep::SweepParam,
    points: &[&crate::sweep::SweepPoint],
    methods: &[String],
    doppler_bin_m_s: f64,
) -> Result<Vec<PathBuf>, PlotError> {
    let mut series = vec![Vec::new(); methods.len()];
    let mut crb = Vec::new();
    for p in points {
        let Ok(rows) = &p.rows else { continue };
        for (mi, m) in methods.iter().enumerate() {
            if let Some(v) = stats(rows.iter().filter(|r| &r.method == m)).mae_m_s {
                series[mi].push((p.value, v));
            }
        }
        let c: Vec<f64> = rows.iter().filter_map(|r| r.crb_speed_m_s).collect();
        if !c.is_empty() {
            crb.push((
                p.value,
                (c.iter().map(|x| x * x).sum::<f64>() / c.len() as f64).sqrt(),
            ));
        }
    }
    let xs: Vec<f64> = points.iter().map(|p| p.value).collect();
    let x0 = xs.iter().cloned().fold(f64::INFINITY, f64::min);
    let x1 = xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let (x0, x1) = if x0.is_finite() { (x0, x1) } else { (0.0, 1.0) };
    let y = log_range(
        series
            .iter()
            .flatten()
            .chain(crb.iter())
            .map(|p| p.1)
            .chain([doppler_bin_m_s]),
    )
    .unwrap_or((1e-5, 1.0));
    let fig = SweepFig {
        param,
        methods,
        series,
        crb,
        bin: doppler_bin_m_s,
        x: (x0, if x1 > x0 { x1 } else { x0 + 1.0 }),
        y,
    };
    both(dir, &format!("sweep_{}", param.name()), (1100, 600), &fig)
}

struct SweepFig<'a> {
    param: crate::sweep::SweepParam,
    methods: &'a [String],
    series: Vec<Vec<(f64, f64)>>,
    crb: Vec<(f64, f64)>,
    bin: f64,
    x: (f64, f64),
    y: (f64, f64),
}

impl SweepFig<'_> {
    fn draw_on<
        DB: DrawingBackend,
        X: Ranged<ValueType = f64> + plotters::coord::ranged1d::ValueFormatter<f64>,
    >(
        &self,
        root: &DrawingArea<DB, Shift>,
        xr: X,
    ) -> DrawResult<DB> {
        let grey = RGBColor(150, 150, 150);
        let mut legend = Vec::new();
        if self.bin.is_finite() {
            legend.push(LegendEntry::new(
                format!("Doppler bin {:.4} m/s", self.bin),
                grey,
                Key::Line {
                    width: 2,
                    dashed: false,
                    marker: None,
                },
            ));
        }
        if !self.crb.is_empty() {
            legend.push(LegendEntry::new(
                "CRB (RMS over frames)",
                BLACK,
                Key::Line {
                    width: 2,
                    dashed: true,
                    marker: None,
                },
            ));
        }
        legend.extend(method_entries(self.methods, true));
        let foot = vec![
            "MAE over the frames each method estimated at each value; a method missing at a value estimated none there.".to_string(),
            "CRB: RMS over frames of the per-frame Cramér–Rao bound on the speed (planar model, noise-floor SNR).".to_string(),
        ];
        let plot = layout(root, &legend, &foot)?;
        let mut chart = ChartBuilder::on(&plot)
            .caption(
                format!("MAE vs {}", self.param.axis_label()),
                ("sans-serif", 21),
            )
            .margin(12)
            .x_label_area_size(48)
            .y_label_area_size(78)
            .build_cartesian_2d(xr, (self.y.0..self.y.1).log_scale())?;
        chart
            .configure_mesh()
            .x_desc(self.param.axis_label())
            .y_desc("MAE (m/s)")
            .y_label_formatter(&speed_tick)
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 15))
            .draw()?;
        let (x0, x1) = self.x;
        if self.bin.is_finite() {
            chart.draw_series(LineSeries::new(
                vec![(x0, self.bin), (x1, self.bin)],
                grey.stroke_width(2),
            ))?;
        }
        if !self.crb.is_empty() {
            chart.draw_series(DashedLineSeries::new(
                self.crb.iter().cloned(),
                8,
                5,
                BLACK.stroke_width(2),
            ))?;
        }
        for (mi, m) in self.methods.iter().enumerate() {
            let c = method_colour(m);
            let pts = &self.series[mi];
            chart.draw_series(LineSeries::new(pts.iter().cloned(), c.stroke_width(2)))?;
            for p in pts {
                let px = chart.backend_coord(p);
                draw_marker(root, method_marker(m), px, c, 4)?;
            }
        }
        Ok(())
    }
}

impl Figure for SweepFig<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let (x0, x1) = self.x;
        if self.param == crate::sweep::SweepParam::Speed && x0 > 0.0 {
            let xr: plotters::coord::combinators::LogCoord<f64> = (x0..x1).log_scale().into();
            self.draw_on(root, xr)
        } else {
            let xr: plotters::coord::types::RangedCoordf64 = (x0..x1).into();
            self.draw_on(root, xr)
        }
    }
}
