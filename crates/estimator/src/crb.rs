//! Cramér–Rao bounds per frame: the radial-velocity bound of each point, its angle bounds, and
//! the bound of the velocity vector (and speed) from the full model — radial velocities *and*
//! angles (`docs/CRB.md`, derivation there).
//!
//! 1. One tone in white noise, N loops, per-chirp SNR ρ on one channel (linear), M channels
//!    coherent (ρ → M·ρ): `var(f̂) ≥ 6/((2π)²·M·ρ·N(N² − 1))` in (cycles/loop)² (Rife &
//!    Boorstyn 1974), `v_r = f̂·λ_eff/(2T)`, T the same-TX repetition time (`docs/CRB.md` eq. 1).
//! 2. ρ is the front end's noise-floor SNR (`Point::chirp_snr_db`: cell amplitude over the
//!    median-over-Doppler noise floor of the range bin), never a fit residual (eq. 2).
//! 3. Direction cosines: `var(ψ̂) ≥ 1/(2·L·ρ·Σ(x_m − x̄)²)` over the azimuth row (x in units of
//!    d), `u_x = ψ/κ`; `u_z` from the phase difference of the elevated and azimuth rows,
//!    `var(Δφ) = (1/M_el + 1/M_az)/(2·L·ρ) + (x̄_el − x̄_az)²·var(ψ̂)`, `u_z = −Δφ/(κ·Δz)` (eq. 3).
//! 4. With `v_r,i = −û_i·v` and the angles as nuisance parameters measured with σ_ux, σ_uz,
//!    eliminating them (Schur complement) leaves `J = Σ h_i h_iᵀ/s_i²`, `h_i` the model row,
//!    `s_i² = σ_vr,i² + a_x,i²σ_ux,i² + a_z,i²σ_uz,i²`, `a_x = v_x − v_y·u_x/u_y`,
//!    `a_z = v_z − v_y·u_z/u_y` (eq. 4–5); `cov(v̂) ≥ J⁻¹`, `var(|v̂|) ≥ gᵀJ⁻¹g`, `g = ∂|v|/∂θ`.
//!
//! The bound is conditional on the front end's range processing (the windowed range-FFT cell):
//! the full-data bound with a rectangular matched filter at the exact range is lower by the
//! window's processing loss (Hann: 1.76 dB) and scalloping (`docs/CRB.md`, "What it bounds").

use crate::estimate::PointLabel;
use crate::frontend::{ArrayLayout, FrontEndProduct, Point};
use crate::methods::direction;
use nalgebra::{DMatrix, DVector};
use serde::Serialize;
use std::f64::consts::PI;

/// Radial-velocity CRB (m/s, standard deviation) of one point (`docs/CRB.md` eq. 1).
pub fn radial_velocity_crb_m_s(
    snr_per_chirp: f64,
    n_chirps: usize,
    n_channels: usize,
    wavelength_m: f64,
    repetition_s: f64,
) -> f64 {
    let n = n_chirps as f64;
    let rho = snr_per_chirp * n_channels.max(1) as f64;
    if !(rho > 0.0) || n < 2.0 {
        return f64::INFINITY;
    }
    let var_f = 6.0 / ((2.0 * PI).powi(2) * rho * n * (n * n - 1.0));
    var_f.sqrt() * wavelength_m / (2.0 * repetition_s)
}

/// Standard deviations `(σ_ux, σ_uz)` of the direction cosines of one point with per-chirp,
/// per-channel SNR `snr_per_chirp` over `n_loops` loops (`docs/CRB.md` eq. 3). `σ_uz` is
/// infinite when the layout has no elevated row.
pub fn direction_cosine_crb(
    snr_per_chirp: f64,
    n_loops: usize,
    layout: &ArrayLayout,
) -> (f64, f64) {
    let rho_el = snr_per_chirp * n_loops as f64;
    let az = &layout.azimuth;
    if !(rho_el > 0.0) || az.len() < 2 || !(layout.kappa > 0.0) {
        return (f64::INFINITY, f64::INFINITY);
    }
    let mean =
        |r: &[crate::frontend::RowChannel]| r.iter().map(|c| c.x_d).sum::<f64>() / r.len() as f64;
    let xa = mean(az);
    let sxx: f64 = az.iter().map(|c| (c.x_d - xa).powi(2)).sum();
    let var_psi = 1.0 / (2.0 * rho_el * sxx.max(1e-12));
    let s_ux = var_psi.sqrt() / layout.kappa;
    let el = &layout.elevation;
    let dz = if el.is_empty() {
        0.0
    } else {
        el.iter().map(|c| c.z_d).sum::<f64>() / el.len() as f64
    };
    let s_uz = if el.is_empty() || dz.abs() < 1e-9 {
        f64::INFINITY
    } else {
        let xe = mean(el);
        let var_dphi = (1.0 / el.len() as f64 + 1.0 / az.len() as f64) / (2.0 * rho_el)
            + (xe - xa).powi(2) * var_psi;
        var_dphi.sqrt() / (layout.kappa * dz.abs())
    };
    (s_ux, s_uz)
}

/// What one point contributes to a velocity fit or bound: its direction and the standard
/// deviations of its radial velocity and direction cosines.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PointSigma {
    /// Unit direction û (radar frame).
    pub direction: [f64; 3],
    /// Radial velocity (m/s) — the measurement, or 0 for a bound.
    pub radial_velocity_m_s: f64,
    /// σ of the radial velocity alone (m/s).
    pub sigma_vr_m_s: f64,
    /// σ of u_x.
    pub sigma_ux: f64,
    /// σ of u_z (∞ when not measured).
    pub sigma_uz: f64,
}

impl PointSigma {
    /// The effective variance `s² = σ_vr² + a_x²σ_ux² + a_z²σ_uz²` of `v_r = −û·v` at velocity
    /// `v` (m²/s²; `docs/CRB.md` eq. 5). An infinite σ_uz counts only where `a_z ≠ 0`.
    pub fn effective_variance(&self, v: [f64; 3]) -> f64 {
        let u = self.direction;
        let uy = u[1].abs().max(1e-3).copysign(u[1]);
        let ax = v[0] - v[1] * u[0] / uy;
        let az = v[2] - v[1] * u[2] / uy;
        let term = |a: f64, s: f64| if a == 0.0 { 0.0 } else { (a * s).powi(2) };
        self.sigma_vr_m_s.powi(2) + term(ax, self.sigma_ux) + term(az, self.sigma_uz)
    }
}

/// The noise-floor bound of one front-end point: radial velocity with every virtual channel
/// coherent, direction cosines from the array rows, at the point's measured angle.
pub(crate) fn point_bound(front: &FrontEndProduct, p: &Point) -> PointSigma {
    let rho = 10f64.powf(p.chirp_snr_db / 10.0);
    let (sux, suz) = direction_cosine_crb(rho, front.n_loops(), &front.layout);
    PointSigma {
        direction: direction(p.azimuth_rad, p.elevation_rad),
        radial_velocity_m_s: p.radial_velocity_m_s,
        sigma_vr_m_s: radial_velocity_crb_m_s(
            rho,
            front.n_loops(),
            front.layout.all.len(),
            front.timing.wavelength_m,
            front.timing.loop_period_s,
        ),
        sigma_ux: sux,
        sigma_uz: suz,
    }
}

/// Which components of the velocity are unknown.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum VelocityModel {
    /// The heading is known (rad): only the speed along it.
    KnownHeading(f64),
    /// `v = (v_x, v_y, ·)`, v_z not estimated (taken as 0 in the model).
    Planar,
    /// `v = (v_x, v_y, v_z)`.
    Full,
}

impl VelocityModel {
    /// Number of unknowns.
    pub fn unknowns(&self) -> usize {
        match self {
            VelocityModel::KnownHeading(_) => 1,
            VelocityModel::Planar => 2,
            VelocityModel::Full => 3,
        }
    }
    /// Design row of direction `u` (`v_r = h·θ` for the unknowns θ).
    pub fn row(&self, u: [f64; 3]) -> Vec<f64> {
        match *self {
            VelocityModel::KnownHeading(a) => vec![-(u[0] * a.sin() + u[1] * a.cos())],
            VelocityModel::Planar => vec![-u[0], -u[1]],
            VelocityModel::Full => vec![-u[0], -u[1], -u[2]],
        }
    }
    /// The velocity vector of parameters θ.
    pub fn velocity(&self, th: &[f64]) -> [f64; 3] {
        match *self {
            VelocityModel::KnownHeading(a) => [th[0] * a.sin(), th[0] * a.cos(), 0.0],
            VelocityModel::Planar => [th[0], th[1], 0.0],
            VelocityModel::Full => [th[0], th[1], th[2]],
        }
    }
    /// `∂v/∂θ` (3 × unknowns).
    pub fn jacobian(&self) -> DMatrix<f64> {
        match *self {
            VelocityModel::KnownHeading(a) => {
                DMatrix::from_row_slice(3, 1, &[a.sin(), a.cos(), 0.0])
            }
            VelocityModel::Planar => DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 0.0, 1.0, 0.0, 0.0]),
            VelocityModel::Full => DMatrix::identity(3, 3),
        }
    }
    /// Gradient of |v| with respect to θ at velocity `v` (the model's components of v).
    pub fn speed_gradient(&self, v: [f64; 3]) -> Vec<f64> {
        let vz = if matches!(self, VelocityModel::Full) {
            v[2]
        } else {
            0.0
        };
        let s = (v[0] * v[0] + v[1] * v[1] + vz * vz).sqrt().max(1e-300);
        match *self {
            VelocityModel::KnownHeading(a) => {
                vec![((v[0] * a.sin() + v[1] * a.cos()) / s).signum()]
            }
            VelocityModel::Planar => vec![v[0] / s, v[1] / s],
            VelocityModel::Full => vec![v[0] / s, v[1] / s, vz / s],
        }
    }
}

/// Fisher information `J = Σ h_i h_iᵀ/s_i²` of the model's unknowns at velocity `v`
/// (`docs/CRB.md` eq. 4); points with a non-finite or zero effective variance are skipped.
pub(crate) fn fisher_information(
    points: &[PointSigma],
    v: [f64; 3],
    model: VelocityModel,
) -> DMatrix<f64> {
    let p = model.unknowns();
    let mut j = DMatrix::<f64>::zeros(p, p);
    for pt in points {
        let s2 = pt.effective_variance(v);
        if !(s2 > 0.0) || !s2.is_finite() {
            continue;
        }
        let h = DVector::from_vec(model.row(pt.direction));
        j += &h * h.transpose() / s2;
    }
    j
}

/// Speed CRB (m/s) of the model at velocity `v`; `None` when J is singular.
pub fn speed_crb_m_s(points: &[PointSigma], v: [f64; 3], model: VelocityModel) -> Option<f64> {
    let inv = fisher_information(points, v, model).try_inverse()?;
    let g = DVector::from_vec(model.speed_gradient(v));
    let var = (g.transpose() * inv * g)[(0, 0)];
    (var >= 0.0 && var.is_finite()).then(|| var.sqrt())
}

/// The bounds of one frame.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrameCrb {
    /// Radial-velocity CRB of each static point used (m/s).
    pub radial_velocity_m_s: Vec<f64>,
    /// Speed CRB (m/s), when the geometry determines it.
    pub speed_m_s: Option<f64>,
}

/// The frame's bounds from the front end's static points (by `labels`) at their noise-floor
/// SNRs, all virtual channels coherent, angles included, evaluated at `velocity` (truth or
/// estimate) under `model` (use [`crate::Estimate::velocity_model`] for a method's own).
pub fn frame_crb(
    front: &FrontEndProduct,
    labels: &[PointLabel],
    velocity: [f64; 3],
    model: VelocityModel,
) -> FrameCrb {
    let pts: Vec<PointSigma> = front
        .points
        .iter()
        .zip(labels)
        .filter(|(_, l)| **l == PointLabel::Static)
        .map(|(p, _)| point_bound(front, p))
        .collect();
    FrameCrb {
        speed_m_s: speed_crb_m_s(&pts, velocity, model),
        radial_velocity_m_s: pts.iter().map(|p| p.sigma_vr_m_s).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pt(u: [f64; 3], s: f64) -> PointSigma {
        PointSigma {
            direction: u,
            radial_velocity_m_s: 0.0,
            sigma_vr_m_s: s,
            sigma_ux: 0.0,
            sigma_uz: 0.0,
        }
    }

    #[test]
    fn paper_config_figures() {
        // λ = 3.893 mm, T = 216 µs, N = 182 → 1.43 / 0.45 / 0.14 mm/s.
        for (db, want) in [(0.0, 1.43e-3), (10.0, 0.45e-3), (20.0, 0.143e-3)] {
            let s = radial_velocity_crb_m_s(10f64.powf(db / 10.0), 182, 1, 3.893e-3, 216e-6);
            assert!((s - want).abs() < 0.01e-3, "{db} dB: {s}");
        }
    }

    #[test]
    fn one_point_along_the_heading_bounds_the_speed_by_its_own_bound() {
        let p = [pt([0.0, 1.0, 0.0], 2e-4)];
        let s = speed_crb_m_s(&p, [0.0, 1.0, 0.0], VelocityModel::KnownHeading(0.0)).unwrap();
        assert!((s - 2e-4).abs() < 1e-12);
        assert!(speed_crb_m_s(&p, [0.0, 1.0, 0.0], VelocityModel::Planar).is_none());
    }

    #[test]
    fn angle_noise_adds_v_tan_theta_sigma() {
        // Radar along boresight at 1 m/s, one point at 30°, known heading: the speed error of
        // an azimuth error is v·tan θ·σ_θ, i.e. a_x·σ_ux with a_x = −v·u_x/u_y.
        let th = 30f64.to_radians();
        let mut p = pt([th.sin(), th.cos(), 0.0], 1e-4);
        p.sigma_ux = 1e-3;
        let v = [0.0, 1.0, 0.0];
        let s = speed_crb_m_s(&[p], v, VelocityModel::KnownHeading(0.0)).unwrap();
        let want = (1e-4f64.powi(2) + (th.tan() * 1e-3).powi(2)).sqrt() / th.cos();
        assert!((s - want).abs() < 1e-12 * want.max(1.0), "{s} vs {want}");
    }

    #[test]
    fn direction_cosine_bounds_of_the_paper_array() {
        let cfg: egoradar_radar::RadarConfig =
            include_str!("../../../scenes/radar/iwr1843_radartrack.cfg")
                .parse()
                .unwrap();
        let layout = ArrayLayout::new(&cfg, &egoradar_radar::ArrayGeometry::iwr1843boost());
        let (sux, suz) = direction_cosine_crb(10.0, 182, &layout);
        // Σ(x − x̄)² = 42 for the 8-element row; ρ_el = 1820.
        let want_ux = (1.0f64 / (2.0 * 1820.0 * 42.0)).sqrt() / layout.kappa;
        assert!((sux - want_ux).abs() < 1e-12, "{sux} vs {want_ux}");
        let want_uz = ((0.25f64 + 0.125) / (2.0 * 1820.0)).sqrt() / layout.kappa;
        assert!((suz - want_uz).abs() < 1e-12, "{suz} vs {want_uz}");
    }
}
