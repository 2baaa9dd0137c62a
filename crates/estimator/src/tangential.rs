//! Tangential consistency of an exactly determined fit (used by `doppler-lsq`).
//!
//! Radial velocities alone cannot verify a fit with as many points as unknowns: two points
//! always fit *some* planar velocity. Their azimuths can. A static point at radar-frame
//! position `p(t)` (horizontal plane, m) moves as `ṗ = −v − ω × p` for ego velocity `v` (m/s)
//! and yaw rate `ω` (rad/s), so one frame earlier (`Δt` s) it was at `p + v·Δt` turned by the
//! common angle `ω·Δt` — the same for every static point (docs/PHYSICS.md §1 frames; rigid-body
//! kinematics). With the fitted `v`, each point's azimuth residual
//! `e_i = wrap(θ_prev,i − ∠(p_i + v·Δt))` is therefore the common rotation plus angle noise,
//! while a mover, or a fake velocity fitted to one, leaves residuals that differ by
//! `|(v̂ − v_true)_⊥|·Δt / r` (rad) — ≈ 1° per 0.1 s frame for a 1 m/s error at 5 m.
//!
//! Association: the previous frame's point nearest in azimuth to the prediction among those
//! within `range_gate_m` of its predicted horizontal range.
//!
//! Limit: the turn `ω·Δt` is unknown here, so only the *spread* of the residuals is tested.
//! A two-point fake whose mispredicted drift is nearly common to both points passes — e.g. a
//! corner at 5 m and a car approaching at 0.3 m/s: residuals −1.71° and −1.42°, spread 0.14°.
//! A gyro (or a known zero turn) would turn the absolute residual into a test as well.

use crate::frontend::Point;
use crate::segment::wrap_pi;

/// The horizontal positions of one frame's points, kept for the next frame.
#[derive(Debug, Clone, Default)]
pub(crate) struct PreviousPoints {
    /// Frame time (s).
    pub t_s: f64,
    /// `(horizontal range m, azimuth rad)` of every point.
    pub points: Vec<(f64, f64)>,
}

impl PreviousPoints {
    /// Keep `points` of the frame at `t_s`.
    pub(crate) fn set(&mut self, t_s: f64, points: &[Point]) {
        self.t_s = t_s;
        self.points.clear();
        self.points.extend(
            points
                .iter()
                .map(|p| (p.range_m * p.elevation_rad.cos(), p.azimuth_rad)),
        );
    }
}

/// Azimuth residuals `e_i` (rad) of the points `idx` of this frame (time `t_s`) under the
/// planar ego velocity `v_xy_m_s`, against `prev`; `None` where no previous point associates.
pub(crate) fn azimuth_residuals(
    now: &[Point],
    idx: &[usize],
    t_s: f64,
    v_xy_m_s: [f64; 2],
    prev: &PreviousPoints,
    range_gate_m: f64,
) -> Vec<Option<f64>> {
    let dt = t_s - prev.t_s;
    idx.iter()
        .map(|&i| {
            let p = &now[i];
            let rh = p.range_m * p.elevation_rad.cos();
            // p + v·Δt: where a static point was one frame earlier (before the common turn).
            let x = rh * p.azimuth_rad.sin() + v_xy_m_s[0] * dt;
            let y = rh * p.azimuth_rad.cos() + v_xy_m_s[1] * dt;
            let (r_pred, th_pred) = (x.hypot(y), x.atan2(y));
            prev.points
                .iter()
                .filter(|(r, _)| (r - r_pred).abs() < range_gate_m)
                .map(|&(_, th)| wrap_pi(th - th_pred))
                .min_by(|a, b| a.abs().total_cmp(&b.abs()))
        })
        .collect()
}

/// Spread of residuals about their mean (the common rotation): `max_i |e_i − ē|` (rad), over
/// the associated ones; `None` with fewer than two.
pub(crate) fn residual_spread(res: &[Option<f64>]) -> Option<f64> {
    let e: Vec<f64> = res.iter().flatten().copied().collect();
    if e.len() < 2 {
        return None;
    }
    let mean = e.iter().sum::<f64>() / e.len() as f64;
    e.iter().map(|x| (x - mean).abs()).reduce(f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A point at radar-frame horizontal position `p` (m) moving at `pdot` (m/s).
    fn pt(p: [f64; 2], pdot: [f64; 2]) -> Point {
        let r = p[0].hypot(p[1]);
        Point {
            range_bin: 0,
            doppler_bin: 0,
            range_m: r,
            azimuth_rad: p[0].atan2(p[1]),
            elevation_rad: 0.0,
            radial_velocity_m_s: (p[0] * pdot[0] + p[1] * pdot[1]) / r,
            snr_db: 40.0,
            chirp_snr_db: 20.0,
            doppler_fold: 0,
            coherence: 1.0,
        }
    }

    /// Radar at 0.25 m/s along boresight; static points S1, S2 and a car M at 0.3 m/s toward
    /// the radar, seen at t = 0 and t = 0.1 s.
    fn frames() -> (Vec<Point>, PreviousPoints, [f64; 2]) {
        let v = [0.0, 0.25];
        let (s1, s2, m, vm) = ([-0.5, 5.0], [0.8, 4.0], [0.6, 6.0], [0.0, -0.3]);
        let at = |t: f64| {
            let st = |w: [f64; 2]| pt([w[0] - v[0] * t, w[1] - v[1] * t], [-v[0], -v[1]]);
            let mv = pt(
                [m[0] + (vm[0] - v[0]) * t, m[1] + (vm[1] - v[1]) * t],
                [vm[0] - v[0], vm[1] - v[1]],
            );
            vec![st(s1), st(s2), mv]
        };
        let mut prev = PreviousPoints::default();
        prev.set(0.0, &at(0.0));
        (at(0.1), prev, v)
    }

    #[test]
    fn the_true_velocity_leaves_no_spread_and_a_fake_exact_fit_mispredicts_the_drift() {
        let (now, prev, v) = frames();
        let res = azimuth_residuals(&now, &[0, 1], 0.1, v, &prev, 0.09);
        let spread = residual_spread(&res).unwrap();
        assert!(spread < 1e-9, "static pair, true velocity: {spread:e} rad");
        // The exact fit of S1 and the car: −û_i·v' = v_r,i for i ∈ {S1, M}.
        let (a, b) = (&now[0], &now[2]);
        let (ua, ub) = (
            [a.azimuth_rad.sin(), a.azimuth_rad.cos()],
            [b.azimuth_rad.sin(), b.azimuth_rad.cos()],
        );
        let det = ua[0] * ub[1] - ua[1] * ub[0];
        let (ra, rb) = (-a.radial_velocity_m_s, -b.radial_velocity_m_s);
        let fake = [
            (ra * ub[1] - rb * ua[1]) / det,
            (ua[0] * rb - ub[0] * ra) / det,
        ];
        // It explains both radial velocities exactly and is far from the truth …
        for (u, p) in [(ua, a), (ub, b)] {
            assert!((-(u[0] * fake[0] + u[1] * fake[1]) - p.radial_velocity_m_s).abs() < 1e-12);
        }
        assert!((fake[0] - v[0]).hypot(fake[1] - v[1]) > 0.2, "{fake:?}");
        // … but not the azimuth drift: both points are off by more than a degree …
        let res = azimuth_residuals(&now, &[0, 2], 0.1, fake, &prev, 0.09);
        for e in &res {
            assert!(e.unwrap().abs() > 1f64.to_radians(), "{res:?}");
        }
        // … nearly alike, though, so with the turn left free the spread is only 0.14°, under
        // the default 0.2° gate: the limit of the check (module docs).
        let spread = residual_spread(&res).unwrap().to_degrees();
        assert!((spread - 0.142).abs() < 0.005, "fake fit spread {spread}°");
    }

    #[test]
    fn a_common_turn_is_not_a_spread_and_unassociated_points_are_none() {
        let (now, mut prev, v) = frames();
        // The platform also turned by 2° between the frames: every previous azimuth shifts alike.
        for p in &mut prev.points {
            p.1 += 2f64.to_radians();
        }
        let res = azimuth_residuals(&now, &[0, 1], 0.1, v, &prev, 0.09);
        assert!(residual_spread(&res).unwrap() < 1e-9);
        assert!((res[0].unwrap() - 2f64.to_radians()).abs() < 1e-9);
        // Nothing within the range gate: no residual, and no spread from one.
        prev.points.retain(|(r, _)| *r > 4.5);
        let res = azimuth_residuals(&now, &[1], 0.1, v, &prev, 0.09);
        assert_eq!(res, vec![None]);
        assert_eq!(residual_spread(&[Some(0.1)]), None);
    }
}
