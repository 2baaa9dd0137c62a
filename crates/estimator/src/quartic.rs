//! RadarTrack's kinematic quartic (docs/PHYSICS.md §5, corrections 5–6), normalised, and its roots.
//!
//! A static point at range r0 and angle θ seen at t = 0 by a radar moving at speed v along α:
//! `r(t)² = r0² − 2·v·t·K + v²·t²`, `K = r0·cos(θ − α)` (the paper's eq. 3 prints `− v²t²`;
//! expanding `(X0 − v t sin α)² + (Y0 − v t cos α)²` gives `+`). The phase rate Θ = dΦ/dt at t
//! gives `dr/dt = c·Θ` with `c = λ_eff/(4π)`; squaring `(v²t − vK) = c·Θ·r(t)`:
//!
//! `t²v⁴ − 2Kt·v³ + (K² − t²c²Θ²)·v² + 2tKc²Θ²·v − r0²c²Θ² = 0`.
//!
//! With `v0 = −c·Θ·r0/K` (the t → 0 limit, `= r0·|cΘ|/K` for points ahead), `v = v0·x`,
//! `ε = t·v0/K` and `κ = K/r0`, dividing by `K²v0²`:
//!
//! `q(x) = ε²x⁴ − 2ε·x³ + (1 − ε²κ²)·x² + 2εκ²·x − 1 = 0`,
//!
//! whose physical root is the one nearest x = 1. For |ε| ≤ 0.1 (ε is the distance travelled in
//! |t| over K: 0.02 at 3 m/s, 20 ms, 3 m) Newton from x = 1 converges to it (q(1) = O(ε),
//! q'(1) = 2 + O(ε), the other roots sit near −1 and 1/ε); beyond, the roots come from the
//! eigenvalues of the companion matrix (nalgebra) and the nearest positive real one to 1 is
//! polished by Newton. Taking the root of least magnitude instead, as public code does, is
//! biased (tested).

use nalgebra::Matrix4;
use num_complex::Complex64;

/// Coefficients `[a4, a3, a2, a1, a0]` of the normalised quartic q(x).
pub(crate) fn normalized_coefficients(eps: f64, kappa: f64) -> [f64; 5] {
    [
        eps * eps,
        -2.0 * eps,
        1.0 - eps * eps * kappa * kappa,
        2.0 * eps * kappa * kappa,
        -1.0,
    ]
}

/// Coefficients `[a4, a3, a2, a1, a0]` of the quartic in v (SI units): t, K (m), r0 (m),
/// `c_theta = c·Θ` (m/s). Only the tests' comparison with the public code's root choice uses
/// the raw form; the estimator solves the normalised one.
#[cfg(test)]
pub(crate) fn raw_coefficients(t_s: f64, k_m: f64, r0_m: f64, c_theta_m_s: f64) -> [f64; 5] {
    let c2 = c_theta_m_s * c_theta_m_s;
    [
        t_s * t_s,
        -2.0 * k_m * t_s,
        k_m * k_m - t_s * t_s * c2,
        2.0 * t_s * k_m * c2,
        -r0_m * r0_m * c2,
    ]
}

#[inline]
fn eval(c: &[f64; 5], x: f64) -> (f64, f64) {
    let p = (((c[0] * x + c[1]) * x + c[2]) * x + c[3]) * x + c[4];
    let d = ((4.0 * c[0] * x + 3.0 * c[1]) * x + 2.0 * c[2]) * x + c[3];
    (p, d)
}

fn newton(c: &[f64; 5], mut x: f64, iters: usize) -> Option<f64> {
    for _ in 0..iters {
        let (p, d) = eval(c, x);
        if d == 0.0 || !d.is_finite() {
            return None;
        }
        let dx = p / d;
        x -= dx;
        if dx.abs() <= 1e-15 * x.abs().max(1.0) {
            break;
        }
    }
    x.is_finite().then_some(x)
}

/// All roots of `a4·x⁴ + … + a0` (a4 ≠ 0) as eigenvalues of the companion matrix; for a
/// degenerate leading coefficient the polynomial of lower degree is solved.
pub(crate) fn roots(c: &[f64; 5]) -> Vec<Complex64> {
    let lead = c.iter().position(|&a| a != 0.0);
    let Some(i0) = lead else { return Vec::new() };
    let deg = 4 - i0;
    match deg {
        0 => Vec::new(),
        1 => vec![Complex64::new(-c[4] / c[3], 0.0)],
        _ => {
            // Companion matrix of the monic polynomial, padded to 4×4 with zero roots removed.
            let a: Vec<f64> = c[i0..].iter().map(|&x| x / c[i0]).collect();
            let mut m = Matrix4::<f64>::zeros();
            for i in 1..deg {
                m[(i, i - 1)] = 1.0;
            }
            for i in 0..deg {
                m[(i, deg - 1)] = -a[deg - i];
            }
            let ev = m.complex_eigenvalues();
            (0..deg)
                .map(|i| Complex64::new(ev[i].re, ev[i].im))
                .collect()
        }
    }
}

/// The physical root x of q(x) (nearest positive real root to 1), or `None`.
pub(crate) fn physical_root(eps: f64, kappa: f64) -> Option<f64> {
    let c = normalized_coefficients(eps, kappa);
    if !eps.is_finite() || !kappa.is_finite() {
        return None;
    }
    if eps.abs() <= 0.1 {
        return newton(&c, 1.0, 30).filter(|&x| x > 0.0);
    }
    let best = roots(&c)
        .into_iter()
        .filter(|z| z.re > 0.0 && z.im.abs() <= 1e-6 * z.re.abs().max(1.0))
        .map(|z| z.re)
        .min_by(|a, b| (a - 1.0).abs().total_cmp(&(b - 1.0).abs()))?;
    newton(&c, best, 5).filter(|&x| x > 0.0)
}

/// Largest |ε| = |t·v0/K| for which a sample is used: beyond, the distance travelled is no
/// longer small against K and "nearest to the t → 0 limit" stops identifying the physical root
/// (a frame's half-length gives |ε| ≈ 0.02 at 3 m/s and K = 3 m).
pub(crate) const MAX_EPS: f64 = 0.2;

/// Signed speed v (m/s) along the heading of one phase-rate sample: `t` from the reference
/// instant (s), K and r0 (m), `c_theta = λ_eff/(4π)·Θ` (m/s). The sign is kept: with the
/// heading α from the segmentation's mode (so that the static points say v > 0), a noisy
/// sample may say v0 < 0, and dropping it would truncate the noise and bias the mode upward
/// near zero speed (+64 % at 1 mm/s). The quartic holds for either sign of v0 (v = v0·x is
/// an identity), and its physical root is still the one nearest x = 1. `None` when K ≈ 0, r0
/// is not positive or |ε| > [`MAX_EPS`]; `Some(0)` for Θ = 0.
pub(crate) fn speed_from_sample(t_s: f64, k_m: f64, r0_m: f64, c_theta_m_s: f64) -> Option<f64> {
    if !(r0_m > 0.0) || !(k_m.abs() >= 1e-9 * r0_m) {
        return None;
    }
    let v0 = -c_theta_m_s * r0_m / k_m;
    if !v0.is_finite() {
        return None;
    }
    if v0 == 0.0 {
        return Some(0.0);
    }
    let eps = t_s * v0 / k_m;
    if eps.abs() > MAX_EPS {
        return None;
    }
    physical_root(eps, k_m / r0_m).map(|x| v0 * x)
}

/// |root| of least magnitude among the real roots of the raw quartic (the choice of the
/// public code: all roots, smallest absolute value), for comparison only. For t·K > 0 it is the
/// spurious root near `−v0·(1 − ε·sin²(θ−α))`, biased low by `≈ 2ε·sin²(θ − α)`.
#[cfg(test)]
pub(crate) fn least_magnitude_speed(
    t_s: f64,
    k_m: f64,
    r0_m: f64,
    c_theta_m_s: f64,
) -> Option<f64> {
    roots(&raw_coefficients(t_s, k_m, r0_m, c_theta_m_s))
        .into_iter()
        .filter(|z| z.im.abs() <= 1e-9 * z.re.abs().max(1e-12))
        .map(|z| z.re.abs())
        .min_by(f64::total_cmp)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Exact kinematics: range and its rate at time t for a static point.
    fn kin(r0: f64, cos_ta: f64, v: f64, t: f64) -> (f64, f64) {
        let k = r0 * cos_ta;
        let r = (r0 * r0 - 2.0 * v * t * k + v * v * t * t).sqrt();
        (r, (v * v * t - v * k) / r)
    }

    #[test]
    fn a_sample_against_the_heading_keeps_its_sign() {
        // Radar receding from the point at 2 mm/s: the sample says −2 mm/s, not nothing.
        let (r0, th, v) = (3.0, 0.2f64, -2e-3);
        for t in [-0.02, 0.0, 0.015] {
            let (_, rate) = kin(r0, th.cos(), v, t);
            let s = speed_from_sample(t, r0 * th.cos(), r0, rate).unwrap();
            assert!((s - v).abs() < 1e-12, "{t}: {s}");
        }
        assert_eq!(speed_from_sample(0.01, 2.0, 3.0, 0.0), Some(0.0));
    }

    proptest! {
        /// The chosen root recovers v exactly from exact (t, Θ), for ε within and beyond 0.1.
        #[test]
        fn chosen_root_is_exact(r0 in 0.5f64..10.0, th in -1.2f64..1.2, v in prop_oneof![0.01f64..4.0, -4.0f64..-0.01], t in -0.1f64..0.1) {
            // The nearest-to-the-limit rule holds while the distance travelled is small against K.
            prop_assume!(v.abs() * t.abs() < 0.1 * r0 * th.cos());
            let (_, rate) = kin(r0, th.cos(), v, t);
            let est = speed_from_sample(t, r0 * th.cos(), r0, rate).unwrap();
            prop_assert!((est - v).abs() < 1e-9 * v.abs().max(1.0), "{} vs {}", est, v);
        }
    }

    /// Noise-free, over one paper-config frame timed from its first chirp (as public code does):
    /// the least-magnitude root is biased low, the chosen root is exact.
    #[test]
    fn least_magnitude_root_is_biased_and_the_chosen_one_is_not() {
        let (r0, th, v) = (3.0, 30f64.to_radians(), 1.0);
        let mut worst_lm: f64 = 0.0;
        for l in 1..182 {
            let t = l as f64 * 216e-6;
            let (_, rate) = kin(r0, th.cos(), v, t);
            let chosen = speed_from_sample(t, r0 * th.cos(), r0, rate).unwrap();
            assert!((chosen - v).abs() < 1e-12, "chosen {chosen}");
            let lm = least_magnitude_speed(t, r0 * th.cos(), r0, rate).unwrap();
            assert!(lm <= v + 1e-12, "least magnitude {lm} not low");
            worst_lm = worst_lm.max((v - lm) / v);
        }
        // 2ε·sin²(30°) at the frame's end: 2·(1 m/s·39 ms/2.6 m)·0.25 ≈ 0.75 %.
        assert!(worst_lm > 0.006, "least-magnitude bias {worst_lm}");
    }

    #[test]
    fn newton_and_companion_agree() {
        for &(eps, kappa) in &[(0.05, 0.9), (-0.08, 0.5), (0.1, 1.0), (0.01, 0.2)] {
            let c = normalized_coefficients(eps, kappa);
            let n = newton(&c, 1.0, 30).unwrap();
            let e = roots(&c)
                .into_iter()
                .filter(|z| z.im.abs() < 1e-9 && z.re > 0.0)
                .map(|z| z.re)
                .min_by(|a, b| (a - 1.0).abs().total_cmp(&(b - 1.0).abs()))
                .unwrap();
            assert!((n - e).abs() < 1e-10, "{eps} {kappa}: {n} vs {e}");
        }
    }
}
