//! Static/dynamic segmentation and heading, RadarTrack-style (docs/PHYSICS.md §5, corrections 1–2):
//! `v̂_i = v_r,i/(cos φ_i·cos(θ_i − α))`, static = `|v̂_i − mode(v̂)| < k·σ`, iterated with the
//! heading α from the pair formula, which yields **tan α**:
//! `tan α̂_ij = (v_rj cos θi − v_ri cos θj)/(v_ri sin θj − v_rj sin θi)` (mode over pairs,
//! near-parallel pairs skipped).
//!
//! σ is the robust spread of v̂ about the mode (1.4826·MAD), clamped to
//! [`sigma_floor`, `sigma_ceiling`] — a sample σ alone collapses to 0 on a clean static scene and
//! swells to admit movers on a dynamic one. Consensus: at least unknowns + 1 points (1 with a
//! heading prior, 2 without) must agree — a redundant point, dof ≥ 1 — otherwise the scene is
//! reported all-dynamic (more candidates than that) or underdetermined (exactly as many
//! candidates as unknowns: radial velocities cannot tell a mover from a static point then).

use crate::estimate::{NoEstimate, PointLabel};
use crate::frontend::{Point, Timing};
use crate::stats::{circular_mode, kde_mode, mad_sigma};
use serde::{Deserialize, Serialize};

/// Segmentation parameters (names as in the paper where it has them).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct SegmentParams {
    /// k of the `k·σ` gate (paper: 1).
    pub k: f64,
    /// Lower clamp of σ as a fraction of the Doppler bin width (default ¼ bin ≈ the argmax
    /// quantisation RMSE bin/√12).
    pub sigma_floor_bins: f64,
    /// Upper clamp of σ in Doppler bins (default 1 bin).
    pub sigma_ceiling_bins: f64,
    /// Points with |azimuth| beyond this are excluded (rad; default 70°).
    pub max_abs_azimuth_rad: f64,
    /// Points with `|cos φ·cos(θ − α)|` below this are excluded from v̂ (default cos 80°).
    pub min_cos: f64,
    /// Pairs closer than this in azimuth are skipped for the heading (rad; default 5°).
    pub min_pair_separation_rad: f64,
    /// Kernel width of the heading mode (rad; default 2°).
    pub heading_bandwidth_rad: f64,
    /// Alternations of (mode, static set, heading).
    pub max_iterations: usize,
}

impl Default for SegmentParams {
    fn default() -> Self {
        SegmentParams {
            k: 1.0,
            sigma_floor_bins: 0.25,
            sigma_ceiling_bins: 1.0,
            max_abs_azimuth_rad: 70f64.to_radians(),
            min_cos: 80f64.to_radians().cos(),
            min_pair_separation_rad: 5f64.to_radians(),
            heading_bandwidth_rad: 2f64.to_radians(),
            max_iterations: 10,
        }
    }
}

/// The result of segmentation.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Segmentation {
    /// One label per point.
    pub labels: Vec<PointLabel>,
    /// Indices of the static points.
    pub static_idx: Vec<usize>,
    /// Heading α (rad); the prior when one was given.
    pub heading_rad: f64,
    /// Whether α came from a prior.
    pub heading_known: bool,
    /// Speed implied by the mode, `−mode(v̂)` (m/s, ≥ 0 after the heading's sign is resolved).
    pub speed_m_s: f64,
    /// The σ used for the gate (m/s).
    pub sigma_m_s: f64,
    /// The planar ego velocity the static set implies (m/s, radar frame): `speed·(sin α, cos α)`.
    pub velocity_xy_m_s: [f64; 2],
    /// Static points confirmed by their position in an earlier frame (temporal segmentation,
    /// [`crate::temporal`]; 0 for the single-frame rule).
    pub confirmed: usize,
    /// The static set has exactly as many points as unknowns and every one is confirmed over
    /// the window: the history is the redundant observation, and the fit may be exactly
    /// determined ([`crate::fit::FitOptions::allow_exact`]).
    pub history_redundant: bool,
}

/// `v_r/cos φ` and θ of a point: its radial velocity projected into the azimuth plane.
fn planar(p: &Point) -> (f64, f64) {
    let c = p.elevation_rad.cos().max(1e-6);
    (p.radial_velocity_m_s / c, p.azimuth_rad)
}

/// Heading from the pair formula over `idx`, as the mode of 2α (the formula fixes α modulo π).
pub(crate) fn pair_heading(points: &[Point], idx: &[usize], params: &SegmentParams) -> Option<f64> {
    let mut betas = Vec::new();
    let mut weights = Vec::new();
    for (a, &i) in idx.iter().enumerate() {
        for &j in &idx[a + 1..] {
            let (vi, ti) = planar(&points[i]);
            let (vj, tj) = planar(&points[j]);
            let sep = (ti - tj).sin().abs();
            if sep < params.min_pair_separation_rad.sin() {
                continue;
            }
            let num = vj * ti.cos() - vi * tj.cos();
            let den = vi * tj.sin() - vj * ti.sin();
            if num == 0.0 && den == 0.0 {
                continue;
            }
            betas.push(2.0 * num.atan2(den));
            weights.push(sep);
        }
    }
    circular_mode(&betas, &weights, 2.0 * params.heading_bandwidth_rad).map(|b| b / 2.0)
}

/// The points a segmentation considers: unfolded, within the azimuth limit, with a finite
/// radial velocity.
pub(crate) fn candidates(points: &[Point], params: &SegmentParams) -> Vec<usize> {
    (0..points.len())
        .filter(|&i| {
            let p = &points[i];
            p.doppler_fold == 0
                && p.azimuth_rad.abs() <= params.max_abs_azimuth_rad
                && p.radial_velocity_m_s.is_finite()
        })
        .collect()
}

/// Segment `points` into static and dynamic, with a heading prior or the pair heading.
pub(crate) fn segment(
    points: &[Point],
    timing: &Timing,
    prior_heading_rad: Option<f64>,
    params: &SegmentParams,
) -> Result<Segmentation, NoEstimate> {
    if points.is_empty() {
        return Err(NoEstimate::NoDetections);
    }
    let mut labels = vec![PointLabel::Excluded; points.len()];
    let folded = points.iter().filter(|p| p.doppler_fold != 0).count();
    let cand = candidates(points, params);
    let dof = if prior_heading_rad.is_some() { 1 } else { 2 };
    let alias_err = || NoEstimate::AliasingSuspected {
        n_points: folded,
        v_max_m_s: timing.max_velocity_m_s,
    };
    if cand.len() < dof {
        return Err(if folded > 0 {
            alias_err()
        } else {
            NoEstimate::TooFewStatic {
                found: cand.len(),
                needed: dof,
            }
        });
    }
    if cand.len() == dof {
        return Err(NoEstimate::Underdetermined {
            points: cand.len(),
            unknowns: dof,
            chi2_per_dof: None,
            limit_per_dof: None,
        });
    }
    let needed = dof + 1;
    let floor = params.sigma_floor_bins * timing.velocity_bin_m_s;
    let ceiling = (params.sigma_ceiling_bins * timing.velocity_bin_m_s).max(floor);
    let mut alpha = match prior_heading_rad {
        Some(a) => a,
        None => pair_heading(points, &cand, params).ok_or(NoEstimate::IllConditioned {
            cond: f64::INFINITY,
            limit: 0.0,
        })?,
    };
    let mut static_idx: Vec<usize> = Vec::new();
    let mut mode = 0.0;
    let mut sigma = floor;
    for _ in 0..params.max_iterations.max(1) {
        let mut vh = Vec::new();
        let mut vi = Vec::new();
        for &i in &cand {
            let p = &points[i];
            let c = p.elevation_rad.cos() * (p.azimuth_rad - alpha).cos();
            if c.abs() >= params.min_cos {
                vh.push(p.radial_velocity_m_s / c);
                vi.push(i);
            }
        }
        if vh.len() < dof {
            return Err(NoEstimate::TooFewStatic {
                found: vh.len(),
                needed: dof,
            });
        }
        mode = kde_mode(&vh, None, floor / 2.0).ok_or(NoEstimate::TooFewStatic {
            found: 0,
            needed: dof,
        })?;
        sigma = mad_sigma(&vh, mode).unwrap_or(floor).clamp(floor, ceiling);
        let new: Vec<usize> = vi
            .iter()
            .zip(&vh)
            .filter(|(_, v)| (*v - mode).abs() < params.k * sigma)
            .map(|(&i, _)| i)
            .collect();
        let changed = new != static_idx;
        static_idx = new;
        if prior_heading_rad.is_none()
            && static_idx.len() >= 2
            && let Some(a) = pair_heading(points, &static_idx, params)
        {
            let moved = (a - alpha).sin().abs() > 1e-12;
            alpha = a;
            if !changed && !moved {
                break;
            }
            continue;
        }
        if !changed {
            break;
        }
    }
    // v̂ = −s: a positive mode means the radar moves along α + π.
    let mut speed = -mode;
    if prior_heading_rad.is_none() && speed < 0.0 {
        alpha = wrap_pi(alpha + std::f64::consts::PI);
        speed = -speed;
    }
    for &i in &cand {
        labels[i] = PointLabel::Dynamic;
    }
    for &i in &static_idx {
        labels[i] = PointLabel::Static;
    }
    if static_idx.len() < needed {
        return Err(if cand.len() > dof {
            NoEstimate::AllDynamic {
                n_points: cand.len(),
                largest: static_idx.len(),
                needed,
            }
        } else {
            NoEstimate::Underdetermined {
                points: static_idx.len(),
                unknowns: dof,
                chi2_per_dof: None,
                limit_per_dof: None,
            }
        });
    }
    Ok(Segmentation {
        labels,
        static_idx,
        heading_rad: alpha,
        heading_known: prior_heading_rad.is_some(),
        speed_m_s: speed,
        sigma_m_s: sigma,
        velocity_xy_m_s: [speed * alpha.sin(), speed * alpha.cos()],
        confirmed: 0,
        history_redundant: false,
    })
}

/// Wrap an angle into (−π, π].
pub(crate) fn wrap_pi(a: f64) -> f64 {
    let w = a.sin().atan2(a.cos());
    if w <= -std::f64::consts::PI {
        w + 2.0 * std::f64::consts::PI
    } else {
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pt(az_deg: f64, vr: f64) -> Point {
        Point {
            range_bin: 10,
            doppler_bin: 0,
            range_m: 3.0,
            azimuth_rad: az_deg.to_radians(),
            elevation_rad: 0.0,
            radial_velocity_m_s: vr,
            snr_db: 40.0,
            chirp_snr_db: 20.0,
            doppler_fold: 0,
            coherence: 1.0,
        }
    }

    fn timing() -> Timing {
        let cfg: egoradar_radar::RadarConfig =
            include_str!("../../../scenes/radar/iwr1843_radartrack.cfg")
                .parse()
                .unwrap();
        Timing::new(&cfg)
    }

    #[test]
    fn pair_formula_gives_the_heading_and_labels_a_mover() {
        let (s, alpha) = (0.8f64, 25f64.to_radians());
        let vr = |az: f64| -s * (az.to_radians() - alpha).cos();
        let mut pts: Vec<Point> = [-40.0, -10.0, 15.0, 50.0]
            .iter()
            .map(|&a| pt(a, vr(a)))
            .collect();
        pts.push(pt(5.0, vr(5.0) + 0.6)); // a mover
        let seg = segment(&pts, &timing(), None, &SegmentParams::default()).unwrap();
        assert!(
            (seg.heading_rad - alpha).abs() < 1e-9,
            "{}",
            seg.heading_rad.to_degrees()
        );
        assert!((seg.speed_m_s - s).abs() < 1e-9);
        assert_eq!(seg.static_idx, vec![0, 1, 2, 3]);
        assert_eq!(seg.labels[4], PointLabel::Dynamic);
    }

    #[test]
    fn backwards_motion_resolves_the_pi_ambiguity() {
        let (s, alpha) = (0.5f64, 170f64.to_radians());
        let pts: Vec<Point> = [-30.0, 0.0, 30.0]
            .iter()
            .map(|&a: &f64| pt(a, -s * (a.to_radians() - alpha).cos()))
            .collect();
        let seg = segment(&pts, &timing(), None, &SegmentParams::default()).unwrap();
        assert!(
            (wrap_pi(seg.heading_rad - alpha)).abs() < 1e-9,
            "{}",
            seg.heading_rad.to_degrees()
        );
        assert!((seg.speed_m_s - s).abs() < 1e-9);
    }

    #[test]
    fn inconsistent_points_are_all_dynamic() {
        let pts = vec![pt(-30.0, 0.4), pt(0.0, -0.9), pt(20.0, 0.1), pt(45.0, -0.2)];
        match segment(&pts, &timing(), None, &SegmentParams::default()) {
            Err(NoEstimate::AllDynamic { .. }) => {}
            other => panic!("{other:?}"),
        }
    }
}
