//! Angle of arrival from per-virtual-channel phasors: ML azimuth over the z = 0 ULA row
//! (grid search then Newton on the beam power), elevation from the TX2 row's phase against it.
//!
//! Phase model (docs/PHYSICS.md §3): the round trip of virtual channel v at `x_v = p_tx + p_rx` is
//! `2R − û·x_v`, so its phase is `−2π·û·x_v/λ_eff` + common. With `κ = 2π·d/λ_eff`, positions
//! in units of the board's physical spacing `d` (c/(2·77 GHz) on the IWR1843BOOST) and `ψ = κ·u_x`:
//! `S(ψ) = Σ_m z_m·e^{+jψ·x_m}` peaks at `ψ = κ·u_x`, `u_x = sin θ·cos φ`, so
//! `sin θ·cos φ = ψ·λ_eff/(2π·d)`. Elevation: `arg(S_el·S_az*) = −κ·Δz·u_z`, `u_z = sin φ`.

use egoradar_radar::{ArrayGeometry, RadarConfig, VirtualArray};
use num_complex::Complex64;
use std::f64::consts::PI;

/// One channel of an angle row: its index in the cube's virtual-channel order
/// (`chirp·n_rx + rx_slot`) and its position in units of d.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RowChannel {
    /// Virtual channel index `chirp·n_rx + rx_slot`.
    pub v: usize,
    /// x position / d.
    pub x_d: f64,
    /// z position / d.
    pub z_d: f64,
}

/// The angle-relevant geometry of a configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct ArrayLayout {
    /// Azimuth row (z = 0), sorted by x.
    pub azimuth: Vec<RowChannel>,
    /// Elevated row (TX2), sorted by x; may be empty.
    pub elevation: Vec<RowChannel>,
    /// Every single-TX virtual channel (for beamforming).
    pub all: Vec<RowChannel>,
    /// `κ = 2π·d/λ_eff` (rad per unit of u per d).
    pub kappa: f64,
}

impl ArrayLayout {
    /// From the configuration's chirp TX masks and the board geometry.
    pub fn new(cfg: &RadarConfig, geo: &ArrayGeometry) -> Self {
        let va = VirtualArray::new(cfg, geo);
        let d = geo.element_spacing_m;
        let n_rx = cfg.num_rx();
        let rc = |i: usize| {
            let ch = &va.channels[i];
            RowChannel {
                v: ch.chirp * n_rx + ch.rx_slot,
                x_d: ch.position_m.x / d,
                z_d: ch.position_m.z / d,
            }
        };
        ArrayLayout {
            azimuth: va.azimuth.iter().map(|&i| rc(i)).collect(),
            elevation: va.elevation.iter().map(|&i| rc(i)).collect(),
            all: (0..va.channels.len()).map(rc).collect(),
            kappa: 2.0 * PI * d / cfg.effective_wavelength_m(),
        }
    }

    /// Steering phasor `e^{−jκ(x·u_x + z·u_z)}` of a channel (the model phase of a unit target).
    #[inline]
    pub fn steering(&self, ch: &RowChannel, u_x: f64, u_z: f64) -> Complex64 {
        Complex64::from_polar(1.0, -self.kappa * (ch.x_d * u_x + ch.z_d * u_z))
    }
}

/// An angle estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AngleEstimate {
    /// Azimuth θ (rad, from boresight toward +x).
    pub azimuth_rad: f64,
    /// Elevation φ (rad, toward +z).
    pub elevation_rad: f64,
    /// Direction cosine `u_x = sin θ cos φ`.
    pub u_x: f64,
    /// Direction cosine `u_z = sin φ`.
    pub u_z: f64,
    /// Coherence of the azimuth row at the peak, `|S|²/(M·Σ|z|²)` ∈ [0, 1].
    pub coherence: f64,
}

#[inline]
fn row_sums(z: &[Complex64], row: &[RowChannel], psi: f64) -> (Complex64, Complex64, Complex64) {
    let (mut s, mut s1, mut s2) = (
        Complex64::default(),
        Complex64::default(),
        Complex64::default(),
    );
    for ch in row {
        let e = Complex64::from_polar(1.0, psi * ch.x_d) * z[ch.v];
        s += e;
        s1 += e * Complex64::new(0.0, ch.x_d);
        s2 -= e * (ch.x_d * ch.x_d);
    }
    (s, s1, s2)
}

/// ML azimuth (and elevation) from channel phasors `z` (indexed by virtual channel).
/// Returns `None` when the azimuth row has fewer than 2 channels or `z` carries no power.
pub(crate) fn estimate_angle(z: &[Complex64], layout: &ArrayLayout) -> Option<AngleEstimate> {
    let row = &layout.azimuth;
    if row.len() < 2 || row.iter().any(|c| c.v >= z.len()) {
        return None;
    }
    let energy: f64 = row.iter().map(|c| z[c.v].norm_sqr()).sum();
    if !(energy > 0.0) || !energy.is_finite() {
        return None;
    }
    // Coarse grid over ψ ∈ [−π, π) (64 points ≈ 8× the ULA's resolution), then Newton on
    // B(ψ) = |S|²: B' = 2Re(S'S*), B'' = 2Re(S''S*) + 2|S'|².
    const GRID: usize = 64;
    let mut best = (0.0, -1.0);
    for g in 0..GRID {
        let psi = -PI + 2.0 * PI * g as f64 / GRID as f64;
        let b = row_sums(z, row, psi).0.norm_sqr();
        if b > best.1 {
            best = (psi, b);
        }
    }
    let step = 2.0 * PI / GRID as f64;
    let mut psi = best.0;
    for _ in 0..12 {
        let (s, s1, s2) = row_sums(z, row, psi);
        let g = 2.0 * (s1 * s.conj()).re;
        let h = 2.0 * (s2 * s.conj()).re + 2.0 * s1.norm_sqr();
        let dpsi = if h < 0.0 {
            -g / h
        } else {
            g.signum() * step / 4.0
        };
        let dpsi = dpsi.clamp(-step, step);
        psi += dpsi;
        if dpsi.abs() < 1e-13 {
            break;
        }
    }
    let (s_az, _, _) = row_sums(z, row, psi);
    let coherence = s_az.norm_sqr() / (row.len() as f64 * energy);
    let u_x = (psi / layout.kappa).clamp(-1.0, 1.0);
    // Elevation: steer the elevated row with the same u_x, compare phases.
    let mut u_z = 0.0;
    if !layout.elevation.is_empty() && layout.elevation.iter().all(|c| c.v < z.len()) {
        let s_el: Complex64 = layout
            .elevation
            .iter()
            .map(|c| Complex64::from_polar(1.0, psi * c.x_d) * z[c.v])
            .sum();
        let dz =
            layout.elevation.iter().map(|c| c.z_d).sum::<f64>() / layout.elevation.len() as f64;
        if s_el.norm_sqr() > 0.0 && dz.abs() > 1e-9 {
            let dphi = (s_el * s_az.conj()).arg();
            u_z = (-dphi / (layout.kappa * dz)).clamp(-1.0, 1.0);
        }
    }
    let cos_el = (1.0 - u_z * u_z).max(0.0).sqrt();
    let sin_az = if cos_el > 1e-12 {
        (u_x / cos_el).clamp(-1.0, 1.0)
    } else {
        0.0
    };
    Some(AngleEstimate {
        azimuth_rad: sin_az.asin(),
        elevation_rad: u_z.asin(),
        u_x,
        u_z,
        coherence: coherence.clamp(0.0, 1.0),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_cfg() -> RadarConfig {
        include_str!("../../../../scenes/radar/iwr1843_radartrack.cfg")
            .parse()
            .unwrap()
    }

    #[test]
    fn recovers_azimuth_and_elevation_of_a_plane_wave() {
        let cfg = paper_cfg();
        let layout = ArrayLayout::new(&cfg, &ArrayGeometry::iwr1843boost());
        assert_eq!(layout.azimuth.len(), 8);
        assert_eq!(layout.elevation.len(), 4);
        for &(az_deg, el_deg) in &[(0.0, 0.0), (30.0, 0.0), (-47.0, 5.0), (12.0, -10.0)] {
            let (az, el): (f64, f64) = (f64::to_radians(az_deg), f64::to_radians(el_deg));
            let (ux, uz) = (az.sin() * el.cos(), el.sin());
            let mut z = vec![Complex64::default(); 12];
            for ch in &layout.all {
                z[ch.v] = layout.steering(ch, ux, uz) * Complex64::from_polar(2.0, 0.7);
            }
            let a = estimate_angle(&z, &layout).unwrap();
            assert!(
                (a.azimuth_rad - az).abs() < 1e-9,
                "az {az_deg}: {}",
                a.azimuth_rad.to_degrees()
            );
            assert!(
                (a.elevation_rad - el).abs() < 1e-9,
                "el {el_deg}: {}",
                a.elevation_rad.to_degrees()
            );
            assert!(a.coherence > 0.999999);
        }
    }
}
