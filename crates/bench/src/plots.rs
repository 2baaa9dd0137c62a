//! SVG and PNG figures (plotters): error box plots per method, MAE by group, estimate vs truth
//! time series per scene, and sweeps. Labels use the bundled DejaVu Sans (assets/), so PNGs
//! render the same on any machine.
//!
//! Conventions every figure follows (what a reviewer checks): axes labelled with units; group
//! and method names on the axis, not in the data; one legend, to the right of the data
//! ([`draw_legend`]); one colour and marker per method in every figure ([`method_colour`],
//! [`method_marker`]); y ranges from the bulk of the data, with values beyond the axis drawn
//! as triangles at its edge and counted; a footnote saying what is drawn (whiskers, gaps,
//! coverage).

mod bars;
mod boxplot;
mod series;
mod sweep_fig;

pub(crate) use bars::mae_bars;
pub(crate) use boxplot::error_boxplot;
pub(crate) use series::time_series;
pub(crate) use sweep_fig::sweep_plot;

use crate::results::ResultRow;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::{Path, PathBuf};

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// A plot that could not be drawn or written.
#[derive(Debug, thiserror::Error)]
#[error("plot {path}: {msg}")]
pub struct PlotError {
    /// Output file.
    pub path: String,
    /// What failed.
    pub msg: String,
}

fn ensure_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // Registering can only fail on a malformed font; the bundled one is checked by a test.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// A named group of result rows: its label and its membership test.
pub(crate) type RowGroup = (String, Box<dyn Fn(&ResultRow) -> bool>);

/// The colour of a method, the same in every figure: the Okabe–Ito colour-blind-safe palette
/// (Okabe & Ito, *Color Universal Design*, 2008), one fixed colour per built-in method;
/// other names (external estimators) get one of the remaining colours by a hash of the name.
pub(crate) fn method_colour(method: &str) -> RGBColor {
    const EXTRA: [RGBColor; 4] = [
        RGBColor(80, 80, 80),
        RGBColor(170, 140, 0),
        RGBColor(140, 80, 40),
        RGBColor(120, 60, 160),
    ];
    match method {
        "radartrack" => RGBColor(0, 114, 178),
        "doppler-lsq" => RGBColor(213, 94, 0),
        "doppler-argmax" => RGBColor(230, 159, 0),
        "doppler-interp" => RGBColor(0, 158, 115),
        "kellner" => RGBColor(204, 121, 167),
        "imu" => RGBColor(86, 180, 233),
        "radar-inertial" => RGBColor(0, 0, 0),
        "phase-track" => RGBColor(160, 30, 30),
        other => EXTRA[(fnv(other) % EXTRA.len() as u64) as usize],
    }
}

fn fnv(s: &str) -> u64 {
    s.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

/// A marker shape.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Marker {
    /// Filled circle.
    Circle,
    /// Filled square.
    Square,
    /// Filled upward triangle.
    Triangle,
    /// Filled diamond.
    Diamond,
    /// Diagonal cross.
    Cross,
    /// Hollow circle.
    Ring,
    /// Hollow square.
    Frame,
    /// Upright cross.
    Plus,
}

/// The marker of a method, the same in every figure (so overlapping series stay apart).
pub(crate) fn method_marker(method: &str) -> Marker {
    match method {
        "radartrack" => Marker::Circle,
        "doppler-lsq" => Marker::Diamond,
        "doppler-argmax" => Marker::Square,
        "doppler-interp" => Marker::Triangle,
        "kellner" => Marker::Cross,
        "imu" => Marker::Ring,
        "radar-inertial" => Marker::Frame,
        "phase-track" => Marker::Plus,
        other => [Marker::Circle, Marker::Square, Marker::Triangle][(fnv(other) % 3) as usize],
    }
}

pub(crate) type DrawResult<DB> =
    Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// Draw marker `m` centred on backend pixel `p` (absolute) of `area`.
fn draw_marker<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    m: Marker,
    p: (i32, i32),
    c: RGBColor,
    r: i32,
) -> DrawResult<DB> {
    let (bx, by) = area.get_base_pixel();
    let (x, y) = (p.0 - bx, p.1 - by);
    match m {
        Marker::Circle => area.draw(&Circle::new((x, y), r, c.filled())),
        Marker::Ring => area.draw(&Circle::new((x, y), r, c.stroke_width(2))),
        Marker::Square => area.draw(&Rectangle::new(
            [(x - r, y - r), (x + r, y + r)],
            c.filled(),
        )),
        Marker::Frame => area.draw(&Rectangle::new(
            [(x - r, y - r), (x + r, y + r)],
            c.stroke_width(2),
        )),
        Marker::Triangle => area.draw(&Polygon::new(
            vec![(x, y - r - 1), (x - r - 1, y + r), (x + r + 1, y + r)],
            c.filled(),
        )),
        Marker::Diamond => area.draw(&Polygon::new(
            vec![
                (x, y - r - 1),
                (x + r + 1, y),
                (x, y + r + 1),
                (x - r - 1, y),
            ],
            c.filled(),
        )),
        Marker::Plus => {
            area.draw(&PathElement::new(
                vec![(x - r, y), (x + r, y)],
                c.stroke_width(2),
            ))?;
            area.draw(&PathElement::new(
                vec![(x, y - r), (x, y + r)],
                c.stroke_width(2),
            ))
        }
        Marker::Cross => {
            area.draw(&PathElement::new(
                vec![(x - r, y - r), (x + r, y + r)],
                c.stroke_width(2),
            ))?;
            area.draw(&PathElement::new(
                vec![(x - r, y + r), (x + r, y - r)],
                c.stroke_width(2),
            ))
        }
    }
}

/// A triangle at the edge of the data for a value beyond the axis: pointing up at the top
/// edge, down at the bottom (backend pixel `p`, absolute).
fn draw_edge_mark<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: (i32, i32),
    up: bool,
    c: RGBColor,
) -> DrawResult<DB> {
    let (bx, by) = area.get_base_pixel();
    let (x, y) = (p.0 - bx, p.1 - by);
    let pts = if up {
        vec![(x, y), (x - 5, y + 9), (x + 5, y + 9)]
    } else {
        vec![(x, y), (x - 5, y - 9), (x + 5, y - 9)]
    };
    area.draw(&Polygon::new(pts, c.filled()))
}

/// How a legend entry is keyed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Key {
    /// A filled swatch (bars, boxes); `pale` draws it as a pale fill with an outline.
    Swatch {
        /// Pale fill (e.g. low coverage).
        pale: bool,
    },
    /// A line of this width, solid or dashed, with an optional marker on it.
    Line {
        /// Stroke width (px).
        width: u32,
        /// Dashed.
        dashed: bool,
        /// Marker drawn on the line.
        marker: Option<Marker>,
    },
    /// An edge triangle (values beyond the axis).
    Edge,
}

/// One legend entry.
#[derive(Debug, Clone)]
pub(crate) struct LegendEntry {
    /// Label.
    pub label: String,
    /// Colour.
    pub colour: RGBColor,
    /// Key.
    pub key: Key,
}

impl LegendEntry {
    /// An entry.
    pub(crate) fn new(label: impl Into<String>, colour: RGBColor, key: Key) -> Self {
        LegendEntry {
            label: label.into(),
            colour,
            key,
        }
    }
}

/// Width of the legend column at the right of every figure (px).
const LEGEND_W: u32 = 200;
/// Height of the footnote row under every figure (px).
const FOOT_H: u32 = 44;

/// The one legend of every figure: a column of entries in its own area, outside the data.
pub(crate) fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[LegendEntry],
) -> DrawResult<DB> {
    let font = ("sans-serif", 14).into_font().color(&BLACK);
    let row = 22;
    let top = 48;
    let h = top + row * entries.len() as i32 + 4;
    area.draw(&Rectangle::new(
        [(4, top - 12), (LEGEND_W as i32 - 8, h)],
        BLACK.stroke_width(1),
    ))?;
    for (i, e) in entries.iter().enumerate() {
        let y = top + row * i as i32;
        let (x0, x1) = (12, 36);
        let c = e.colour;
        match e.key {
            Key::Swatch { pale } => {
                if pale {
                    area.draw(&Rectangle::new(
                        [(x0, y - 6), (x1, y + 6)],
                        c.mix(0.3).filled(),
                    ))?;
                    area.draw(&Rectangle::new(
                        [(x0, y - 6), (x1, y + 6)],
                        c.stroke_width(1),
                    ))?;
                } else {
                    area.draw(&Rectangle::new([(x0, y - 6), (x1, y + 6)], c.filled()))?;
                }
            }
            Key::Line {
                width,
                dashed,
                marker,
            } => {
                if dashed {
                    for k in 0..3 {
                        let a = x0 + k * 9;
                        area.draw(&PathElement::new(
                            vec![(a, y), (a + 5, y)],
                            c.stroke_width(width),
                        ))?;
                    }
                } else {
                    area.draw(&PathElement::new(
                        vec![(x0, y), (x1, y)],
                        c.stroke_width(width),
                    ))?;
                }
                if let Some(m) = marker {
                    let (bx, by) = area.get_base_pixel();
                    draw_marker(area, m, ((x0 + x1) / 2 + bx, y + by), c, 4)?;
                }
            }
            Key::Edge => {
                let (bx, by) = area.get_base_pixel();
                draw_edge_mark(area, ((x0 + x1) / 2 + bx, y - 5 + by), true, c)?;
            }
        }
        area.draw(&Text::new(
            e.label.clone(),
            (x1 + 8, y),
            font.clone().pos(Pos::new(HPos::Left, VPos::Center)),
        ))?;
    }
    Ok(())
}

/// The method entries of a legend (colour and marker of each).
pub(crate) fn method_entries(methods: &[String], with_line: bool) -> Vec<LegendEntry> {
    methods
        .iter()
        .map(|m| {
            let key = if with_line {
                Key::Line {
                    width: 1,
                    dashed: false,
                    marker: Some(method_marker(m)),
                }
            } else {
                Key::Swatch { pale: false }
            };
            LegendEntry::new(m.clone(), method_colour(m), key)
        })
        .collect()
}

/// Split a figure into the data area, the legend column and the footnote row; draw the
/// legend and the footnote (one or two lines).
fn layout<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    legend: &[LegendEntry],
    footnote: &[String],
) -> Result<DrawingArea<DB, Shift>, DrawingAreaErrorKind<DB::ErrorType>> {
    let (w, h) = root.dim_in_pixel();
    let (body, foot) = root.split_vertically(h - FOOT_H);
    let (plot, leg) = body.split_horizontally(w - LEGEND_W);
    draw_legend(&leg, legend)?;
    let font = ("sans-serif", 13).into_font().color(&RGBColor(60, 60, 60));
    for (i, line) in footnote.iter().take(2).enumerate() {
        foot.draw(&Text::new(
            line.clone(),
            (14, 6 + 18 * i as i32),
            font.clone(),
        ))?;
    }
    Ok(plot)
}

/// Text centred under an x position of the axis (backend pixel `p`, absolute), one line per
/// entry of `lines`.
fn axis_label<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: (i32, i32),
    lines: &[String],
) -> DrawResult<DB> {
    let (bx, by) = area.get_base_pixel();
    for (i, l) in lines.iter().enumerate() {
        let size = if i == 0 { 15 } else { 12 };
        area.draw(&Text::new(
            l.clone(),
            (p.0 - bx, p.1 - by + 6 + 17 * i as i32),
            ("sans-serif", size)
                .into_font()
                .color(&BLACK)
                .pos(Pos::new(HPos::Center, VPos::Top)),
        ))?;
    }
    Ok(())
}

/// A figure that can draw itself on any plotters backend.
pub(crate) trait Figure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB>;
}

/// Write one figure as `<stem>.svg` and `<stem>.png`.
pub(crate) fn both(
    dir: &Path,
    stem: &str,
    size: (u32, u32),
    fig: &impl Figure,
) -> Result<Vec<PathBuf>, PlotError> {
    ensure_font();
    let svg = dir.join(format!("{stem}.svg"));
    let png = dir.join(format!("{stem}.png"));
    let err = |p: &Path, e: String| PlotError {
        path: p.display().to_string(),
        msg: e,
    };
    {
        let root = SVGBackend::new(&svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&svg, e.to_string()))?;
        fig.draw(&root).map_err(|e| err(&svg, e.to_string()))?;
        root.present().map_err(|e| err(&svg, e.to_string()))?;
    }
    {
        let root = BitMapBackend::new(&png, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&png, e.to_string()))?;
        fig.draw(&root).map_err(|e| err(&png, e.to_string()))?;
        root.present().map_err(|e| err(&png, e.to_string()))?;
    }
    Ok(vec![svg, png])
}

/// A log axis `[lo, hi]` (m/s) that holds `values` (positive, finite), widened by a factor 2
/// each way and rounded out to decades' thirds; `None` when there is no such value.
fn log_range(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for v in values.into_iter().filter(|v| v.is_finite() && *v > 0.0) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    (hi > 0.0).then(|| {
        let lo = 10f64.powf(((lo / 2.0).log10() * 3.0).floor() / 3.0);
        let hi = 10f64.powf(((hi * 2.0).log10() * 3.0).ceil() / 3.0);
        (lo, hi.max(lo * 10.0))
    })
}

/// Format a speed tick (m/s) compactly: `1e-4`, `0.01`, `2`.
fn speed_tick(v: &f64) -> String {
    let e = v.log10();
    if (e - e.round()).abs() < 1e-9 && !(-2.0..=1.0).contains(&e) {
        format!("1e{}", e.round() as i32)
    } else {
        let s = format!("{v:.6}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

#[cfg(test)]
mod tests;
