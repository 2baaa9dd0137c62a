//! Pure conversions from the plain-data model to what rerun draws: coordinates, colours,
//! quantised heatmaps and the decimated path. No rerun types here, so all of it is unit-tested.

use crate::error::VizError;
use crate::model::{Heatmap, PointLabel, PointView};

/// Colour of static things (scatterers, points labelled static): blue.
pub const STATIC_RGB: [u8; 3] = [40, 110, 230];
/// Colour of moving things: orange.
pub const DYNAMIC_RGB: [u8; 3] = [245, 140, 20];
/// Colour of unlabelled detections: grey.
pub const UNLABELED_RGB: [u8; 3] = [150, 150, 150];
/// Colour of the truth series: near-white (visible on rerun's dark theme).
pub(crate) const TRUTH_RGB: [u8; 3] = [235, 235, 235];

/// Series colours for estimators, in order of first appearance (cycled).
const METHOD_PALETTE: [[u8; 3]; 8] = [
    [230, 60, 60],
    [60, 190, 90],
    [70, 140, 255],
    [240, 190, 40],
    [190, 90, 220],
    [40, 200, 200],
    [255, 120, 170],
    [160, 120, 60],
];

/// Colour for the `index`-th estimator series.
pub(crate) fn method_rgb(index: usize) -> [u8; 3] {
    METHOD_PALETTE[index % METHOD_PALETTE.len()]
}

/// Colour of a detection by its estimator label.
pub fn label_rgb(label: PointLabel) -> [u8; 3] {
    match label {
        PointLabel::Static => STATIC_RGB,
        PointLabel::Dynamic => DYNAMIC_RGB,
        PointLabel::Unlabeled => UNLABELED_RGB,
    }
}

/// Colour of a multipath ray by bounce count: line of sight green, one bounce yellow, more red.
pub fn bounce_rgb(bounces: u32) -> [u8; 3] {
    match bounces {
        0 => [80, 220, 80],
        1 => [240, 220, 60],
        _ => [240, 70, 60],
    }
}

/// Cartesian position of a detection in the radar frame, m (docs/PHYSICS.md §1, TI convention):
/// `x = r·cos φ·sin θ`, `y = r·cos φ·cos θ`, `z = r·sin φ`, with azimuth θ from boresight (+y)
/// toward +x and elevation φ from the x–y plane toward +z.
pub fn radar_xyz(point: &PointView) -> [f64; 3] {
    let (r, az, el) = (point.range_m, point.azimuth_rad, point.elevation_rad);
    [
        r * el.cos() * az.sin(),
        r * el.cos() * az.cos(),
        r * el.sin(),
    ]
}

/// Narrow a position to rerun's f32 (sub-µm at the metre scales of a scene).
pub(crate) fn f32x3(p: [f64; 3]) -> [f32; 3] {
    [p[0] as f32, p[1] as f32, p[2] as f32]
}

/// Normalise a quaternion `[x, y, z, w]` and narrow it to f32; `None` if it is not finite or
/// has (near) zero norm, i.e. is not a rotation.
pub(crate) fn unit_quat_f32(q: [f64; 4]) -> Option<[f32; 4]> {
    let norm = q.iter().map(|c| c * c).sum::<f64>().sqrt();
    if !norm.is_finite() || norm < 1e-12 {
        return None;
    }
    Some([
        (q[0] / norm) as f32,
        (q[1] / norm) as f32,
        (q[2] / norm) as f32,
        (q[3] / norm) as f32,
    ])
}

/// A heatmap quantised to one byte per cell.
#[derive(Debug, Clone, PartialEq)]
pub struct Quantised {
    /// Row-major bytes, `rows × cols`.
    pub bytes: Vec<u8>,
    /// The map's peak in dB (maps to 255); `None` if every cell is `-inf`.
    pub peak_db: Option<f32>,
}

/// Quantise a dB map to u8 over a fixed dynamic range below its peak:
/// `q = round(255 · clamp((v − (peak − D)) / D, 0, 1))`, D = `dynamic_range_db`.
/// So 255 is the frame's peak and 0 is everything at or below `peak − D` (including `-inf`).
/// One byte per cell keeps a paper-size frame (256 × 182 + 256 × 64 cells) at 63 kB before
/// compression. Errors on a shape mismatch or a NaN / `+inf` cell.
pub fn quantise_db(
    map: &Heatmap,
    field: &'static str,
    dynamic_range_db: f32,
) -> Result<Quantised, VizError> {
    let expected = map.rows.saturating_mul(map.cols);
    if expected != map.values_db.len() {
        return Err(VizError::HeatmapShape {
            field,
            rows: map.rows,
            cols: map.cols,
            expected,
            len: map.values_db.len(),
        });
    }
    let mut peak = f32::NEG_INFINITY;
    for (index, &v) in map.values_db.iter().enumerate() {
        if v.is_nan() || v == f32::INFINITY {
            return Err(VizError::HeatmapValue {
                field,
                index,
                row: index / map.cols,
                col: index % map.cols,
                value: v,
            });
        }
        peak = peak.max(v);
    }
    if peak == f32::NEG_INFINITY {
        return Ok(Quantised {
            bytes: vec![0; expected],
            peak_db: None,
        });
    }
    let floor = peak - dynamic_range_db;
    let bytes = map
        .values_db
        .iter()
        .map(|&v| {
            let unit = ((v - floor) / dynamic_range_db).clamp(0.0, 1.0);
            (unit * 255.0).round() as u8
        })
        .collect();
    Ok(Quantised {
        bytes,
        peak_db: Some(peak),
    })
}

/// At most `max_points` vertices of a path: every k-th vertex (k = ⌈n / (max − 1)⌉) from the
/// first, plus the last, so the strip always ends at the current position and its cost per
/// frame stays bounded however long the run.
pub fn decimate_path(path: &[[f32; 3]], max_points: usize) -> Vec<[f32; 3]> {
    let max_points = max_points.max(2);
    if path.len() <= max_points {
        return path.to_vec();
    }
    let stride = path.len().div_ceil(max_points - 1);
    let mut out: Vec<[f32; 3]> = path.iter().step_by(stride).copied().collect();
    let last = path[path.len() - 1];
    if out.last() != Some(&last) {
        out.push(last);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn point(range_m: f64, azimuth_rad: f64, elevation_rad: f64) -> PointView {
        PointView {
            range_m,
            azimuth_rad,
            elevation_rad,
            radial_velocity_m_s: 0.0,
            snr_db: 20.0,
            label: PointLabel::Unlabeled,
        }
    }

    #[test]
    fn boresight_is_plus_y_and_positive_azimuth_is_plus_x() {
        let p = radar_xyz(&point(2.0, 0.0, 0.0));
        assert!(p[0].abs() < 1e-12 && (p[1] - 2.0).abs() < 1e-12 && p[2].abs() < 1e-12);
        let q = radar_xyz(&point(2.0, std::f64::consts::FRAC_PI_2, 0.0));
        assert!((q[0] - 2.0).abs() < 1e-12 && q[1].abs() < 1e-12);
        let u = radar_xyz(&point(2.0, 0.3, std::f64::consts::FRAC_PI_2));
        assert!((u[2] - 2.0).abs() < 1e-12 && u[0].abs() < 1e-12 && u[1].abs() < 1e-12);
    }

    proptest! {
        #[test]
        fn radar_xyz_preserves_range_and_angles(
            r in 0.1f64..50.0, az in -1.5f64..1.5, el in -1.4f64..1.4
        ) {
            let p = radar_xyz(&point(r, az, el));
            let norm = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
            prop_assert!((norm - r).abs() < 1e-9 * r.max(1.0));
            prop_assert!((p[0].atan2(p[1]) - az).abs() < 1e-9);
            prop_assert!(((p[2] / r).asin() - el).abs() < 1e-9);
        }

        #[test]
        fn quantise_is_monotone_and_peak_is_255(
            values in proptest::collection::vec(-200.0f32..100.0, 1..200)
        ) {
            let map = Heatmap { rows: 1, cols: values.len(), values_db: values.clone() };
            let q = quantise_db(&map, "t", 60.0).unwrap();
            let peak = values.iter().copied().fold(f32::NEG_INFINITY, f32::max);
            prop_assert_eq!(q.peak_db, Some(peak));
            for (i, &v) in values.iter().enumerate() {
                if v == peak { prop_assert_eq!(q.bytes[i], 255); }
                if v <= peak - 60.0 { prop_assert_eq!(q.bytes[i], 0); }
                for (j, &w) in values.iter().enumerate() {
                    if v < w { prop_assert!(q.bytes[i] <= q.bytes[j]); }
                }
            }
        }

        #[test]
        fn decimated_path_is_bounded_and_keeps_both_ends(n in 0usize..5000, max in 2usize..600) {
            let path: Vec<[f32; 3]> = (0..n).map(|i| [i as f32, 0.0, 0.0]).collect();
            let d = decimate_path(&path, max);
            prop_assert!(d.len() <= max);
            if n > 0 {
                prop_assert_eq!(d[0], path[0]);
                prop_assert_eq!(d[d.len() - 1], path[n - 1]);
            }
            prop_assert!(d.windows(2).all(|w| w[0][0] < w[1][0]));
        }
    }

    #[test]
    fn quantise_maps_mid_range_linearly() {
        // peak 0 dB, D = 60 dB: −30 dB → 127.5 → 128; −60 dB → 0; −inf → 0.
        let map = Heatmap {
            rows: 2,
            cols: 2,
            values_db: vec![0.0, -30.0, -60.0, f32::NEG_INFINITY],
        };
        let q = quantise_db(&map, "t", 60.0).unwrap();
        assert_eq!(q.bytes, vec![255, 128, 0, 0]);
    }

    #[test]
    fn quantise_rejects_bad_shape_and_nan() {
        let bad = Heatmap {
            rows: 3,
            cols: 2,
            values_db: vec![0.0; 5],
        };
        let e = quantise_db(&bad, "range_doppler_db", 60.0).unwrap_err();
        assert_eq!(
            e.to_string(),
            "range_doppler_db: 3 rows x 2 cols needs 6 values, got 5"
        );
        let nan = Heatmap {
            rows: 2,
            cols: 2,
            values_db: vec![0.0, 1.0, f32::NAN, 2.0],
        };
        let e = quantise_db(&nan, "range_azimuth_db", 60.0).unwrap_err();
        assert!(e.to_string().contains("index 2 (row 1, col 0)"), "{e}");
        let all_zero_power = Heatmap {
            rows: 1,
            cols: 3,
            values_db: vec![f32::NEG_INFINITY; 3],
        };
        let q = quantise_db(&all_zero_power, "t", 60.0).unwrap();
        assert_eq!((q.bytes, q.peak_db), (vec![0, 0, 0], None));
    }

    #[test]
    fn quaternions_are_normalised_or_rejected() {
        let q = unit_quat_f32([0.0, 0.0, 2.0, 2.0]).unwrap();
        let half_sqrt2 = std::f32::consts::FRAC_1_SQRT_2;
        assert!((q[2] - half_sqrt2).abs() < 1e-6 && (q[3] - half_sqrt2).abs() < 1e-6);
        assert!(unit_quat_f32([0.0; 4]).is_none());
        assert!(unit_quat_f32([f64::NAN, 0.0, 0.0, 1.0]).is_none());
    }
}
