//! `PointTargets`: an [`EchoSource`] of point scatterers in uniform motion relative to a radar in
//! uniform motion, with exact per-(TX, RX) path lengths and their time derivatives. For tests,
//! examples and closed-loop estimator checks (no rapier, no occlusion, no multipath).
//!
//! Geometry, radar frame (x right, y boresight, z up), radar not rotating: scatterer i at
//! `q_i(t) = p_i + (v_i − v_radar)·t`; antenna a at its fixed phase centre `p_a`. For a leg
//! `r(t) = q(t) − p_a` with `ṙ = v` constant: `|r|' = r̂·v`, `|r|'' = (|v|² − (r̂·v)²)/|r|`.
//! The path length `L = |q − p_tx| + |q − p_rx|` and its derivatives are sums of two legs.

use crate::echo::{Echo, EchoSource, PathLength, fires};
use egoradar_radar::ArrayGeometry;
use nalgebra::Vector3;

/// One point scatterer.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PointTarget {
    /// Position in the radar frame at t = 0 (m).
    pub position_m: Vector3<f64>,
    /// Velocity in the radar frame's axes (world-fixed orientation) (m/s); `0` for static.
    pub velocity_m_s: Vector3<f64>,
    /// Radar cross-section (m²).
    pub rcs_m2: f64,
    /// Constant scattering phase (rad).
    pub phase_rad: f64,
}

impl PointTarget {
    /// A scatterer at `position_m` moving at `velocity_m_s`, RCS `rcs_m2`, zero phase.
    pub fn new(position_m: Vector3<f64>, velocity_m_s: Vector3<f64>, rcs_m2: f64) -> Self {
        PointTarget {
            position_m,
            velocity_m_s,
            rcs_m2,
            phase_rad: 0.0,
        }
    }

    /// A static scatterer at range `range_m`, azimuth `azimuth_deg` (from boresight toward +x)
    /// and elevation `elevation_deg` (toward +z), RCS `rcs_m2`.
    pub fn at_range_angles(
        range_m: f64,
        azimuth_deg: f64,
        elevation_deg: f64,
        rcs_m2: f64,
    ) -> Self {
        let (az, el) = (azimuth_deg.to_radians(), elevation_deg.to_radians());
        let dir = Vector3::new(az.sin() * el.cos(), az.cos() * el.cos(), el.sin());
        PointTarget::new(dir * range_m, Vector3::zeros(), rcs_m2)
    }
}

/// Point scatterers seen by a radar that translates at a constant velocity.
#[derive(Debug, Clone, PartialEq)]
pub struct PointTargets {
    /// Antenna phase centres.
    pub geometry: ArrayGeometry,
    /// Radar velocity in its own frame (m/s).
    pub radar_velocity_m_s: Vector3<f64>,
    /// The scatterers.
    pub targets: Vec<PointTarget>,
}

impl PointTargets {
    /// A scene of `targets` for a radar with antennas `geometry` moving at `radar_velocity_m_s`.
    pub fn new(
        geometry: ArrayGeometry,
        radar_velocity_m_s: Vector3<f64>,
        targets: Vec<PointTarget>,
    ) -> Self {
        PointTargets {
            geometry,
            radar_velocity_m_s,
            targets,
        }
    }

    /// Position of target `i` relative to the array reference at time `t_s` (m).
    pub fn relative_position_m(&self, i: usize, t_s: f64) -> Vector3<f64> {
        let tg = &self.targets[i];
        tg.position_m + (tg.velocity_m_s - self.radar_velocity_m_s) * t_s
    }

    /// Truth radial velocity of target `i` as seen from the array reference at `t_s`:
    /// `d|q|/dt = q̂·(v_i − v_radar)` (m/s, > 0 receding).
    pub fn radial_velocity_m_s(&self, i: usize, t_s: f64) -> f64 {
        let q = self.relative_position_m(i, t_s);
        let v = self.targets[i].velocity_m_s - self.radar_velocity_m_s;
        q.normalize().dot(&v)
    }

    /// The echo of target `i` at `t_s`.
    pub fn echo(&self, i: usize, t_s: f64) -> Echo {
        self.echo_firing(i, t_s, 0b111)
    }

    /// The echo of target `i` at `t_s` with the path rows of the transmitters in `tx_mask`
    /// only (the others zero; [`EchoSource::echoes_firing`]).
    pub fn echo_firing(&self, i: usize, t_s: f64, tx_mask: u8) -> Echo {
        let tg = &self.targets[i];
        let q = self.relative_position_m(i, t_s);
        let v = tg.velocity_m_s - self.radar_velocity_m_s;
        let leg = |p_a: &Vector3<f64>| -> (f64, f64, f64) {
            let r = q - p_a;
            let d = r.norm();
            let rate = r.dot(&v) / d;
            let accel = (v.norm_squared() - rate * rate) / d;
            (d, rate, accel)
        };
        let rx_legs = self.geometry.rx_m.map(|p| leg(&p));
        let mut path = [[PathLength::default(); 4]; 3];
        for (t, p_tx) in self.geometry.tx_m.iter().enumerate() {
            if !fires(tx_mask, t) {
                continue;
            }
            let a = leg(p_tx);
            for (r, b) in rx_legs.iter().enumerate() {
                path[t][r] = PathLength {
                    length_m: a.0 + b.0,
                    rate_m_s: a.1 + b.1,
                    accel_m_s2: a.2 + b.2,
                };
            }
        }
        let range = q.norm();
        let dir = q / range;
        Echo {
            path,
            rcs_m2: tg.rcs_m2,
            departure_dir: dir,
            arrival_dir: dir,
            tx_leg_m: range,
            rx_leg_m: range,
            reflection_gain: 1.0,
            phase_rad: tg.phase_rad,
            scatterer_id: i as u32,
            bounces: 0,
        }
    }
}

impl EchoSource for PointTargets {
    fn echoes(&self, t_ramp_s: f64, out: &mut Vec<Echo>) {
        self.echoes_firing(t_ramp_s, 0b111, out);
    }

    fn echoes_firing(&self, t_ramp_s: f64, tx_mask: u8, out: &mut Vec<Echo>) {
        for i in 0..self.targets.len() {
            out.push(self.echo_firing(i, t_ramp_s, tx_mask));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn path_derivatives_match_finite_differences() {
        let g = ArrayGeometry::iwr1843boost();
        let src = PointTargets::new(
            g,
            Vector3::new(0.3, 1.2, -0.1),
            vec![PointTarget::new(
                Vector3::new(0.7, 2.5, 0.4),
                Vector3::new(-0.5, 0.2, 0.0),
                1.0,
            )],
        );
        let h = 1e-3;
        let (e0, ep, em) = (src.echo(0, 0.1), src.echo(0, 0.1 + h), src.echo(0, 0.1 - h));
        for t in 0..3 {
            for r in 0..4 {
                let (p, pp, pm) = (e0.path[t][r], ep.path[t][r], em.path[t][r]);
                let rate = (pp.length_m - pm.length_m) / (2.0 * h);
                let acc = (pp.length_m - 2.0 * p.length_m + pm.length_m) / (h * h);
                assert!((rate - p.rate_m_s).abs() < 1e-7, "{rate} {}", p.rate_m_s);
                assert!((acc - p.accel_m_s2).abs() < 1e-4, "{acc} {}", p.accel_m_s2);
                // The expansion itself predicts the length h later to O(h³).
                assert!((p.at(h) - pp.length_m).abs() < 1e-8);
            }
        }
    }

    #[test]
    fn radial_velocity_sign_convention() {
        // Radar moving toward a static target on boresight: range shrinks, v_r < 0.
        let src = PointTargets::new(
            ArrayGeometry::iwr1843boost(),
            Vector3::new(0.0, 1.0, 0.0),
            vec![PointTarget::at_range_angles(5.0, 0.0, 0.0, 1.0)],
        );
        assert!((src.radial_velocity_m_s(0, 0.0) + 1.0).abs() < 1e-12);
    }
}
