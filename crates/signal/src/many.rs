//! The many-echo synthesis path: each (chirp, RX) row as a type-1 non-uniform FFT of its
//! echoes' tones ([`crate::nufft`]), with the per-sample effects carried by a few extra grids
//! whose truncation error is bounded per chirp.
//!
//! **Expansion about the chirp centre.** Per (echo, TX, RX) the beat phase of the synthesis
//! model (`docs/PHYSICS.md`) is the exact quartic `θ(n) = Σ_k D_k·m^k` (cycles) in
//! `m = n − n_c`, `n_c = N/2` (see [`crate::fast`] for the coefficients in `u`; here they are
//! re-expanded about the centre's fast time `u_c = u0 + n_c/fs`). The sample
//! `A·e^{j(2πθ(n) + φ + τω_n)}` is split as
//!
//! `A·e^{j(2π(D0 + D2·h) + φ)} · e^{j2π D1 m} · e^{j2π D2 (m² − h)} · e^{jτ ω_n} · e^{j2π(D3 m³ + D4 m⁴)}`,
//!
//! with `h = M²/2`, `M = max|m|`, so `|m² − h| ≤ h`: the first factor is the point's complex
//! weight, the second its NUFFT frequency `D1` (cycles/sample); the third is the **chirp-rate
//! factor** (intra-chirp Doppler and the `S·τ'` term, `D2 ≈ S·L'/c·ts²`, cycles/sample²), the
//! fourth the **LO phase noise** (τ the echo's delay at the chirp centre, s; `ω_n` the LO
//! frequency noise, rad/s; [`crate::phase_noise`]). The **cubic and quartic remainder** is
//! dropped; an echo whose bound `2π(|D3|·M³ + |D4|·M⁴)` (rad) exceeds [`TOL_TERM`] goes to the
//! exact kernel instead, as does one whose delay drifts over the chirp by more than
//! `TOL_TERM/max|ω|` (τ is held at the centre).
//!
//! **Offsets from the midpoints.** Over the chirp's gridded echoes `D2 ∈ c_mid ± c_half` and
//! `τ ∈ τ_mid ± τ_half`. With the normalised offsets `s_c = (D2 − c_mid)/c_half` and
//! `s_τ = (τ − τ_mid)/τ_half`, both in [−1, 1],
//!
//! `e^{j2π D2 (m² − h)}·e^{jτω_n} = E(n)·e^{j y_c(n) s_c}·e^{j y_τ(n) s_τ}`, where
//! `E(n) = e^{j(2π c_mid (m² − h) + τ_mid ω_n)}` is common to all echoes (an output factor),
//! `y_c(n) = 2π c_half (m² − h)` (rad, `|y_c| ≤ x_c = 2π c_half h`) and `y_τ(n) = τ_half ω_n`
//! (rad, `|y_τ| ≤ x_τ = τ_half max_n|ω_n|`).
//!
//! **Separable series (Jacobi–Anger).** With `s = cos ϑ`, `e^{jy cos ϑ} = Σ_k j^k J_k(y) e^{jkϑ}`
//! (DLMF 10.12.1) gives `e^{j y s} = Σ_{k≥0} ε_k j^k J_k(y) T_k(s)` (`ε_0 = 1`, `ε_k = 2`; `T_k`
//! the Chebyshev polynomials, `J_k` the Bessel functions of the first kind). The product of the
//! two factors is the double series
//!
//! `Σ_{a,b ≥ 0} [T_a(s_c)·T_b(s_τ)] · [ε_a ε_b j^{a+b} J_a(y_c(n)) J_b(y_τ(n))]`,
//!
//! each term the product of a per-echo weight and a per-sample factor. Each kept term `(a, b)`
//! is one NUFFT grid: the echo's complex weight times `T_a(s_c)·T_b(s_τ)` is spread, and after
//! the FFT the grid is multiplied by `E(n)·ε_a ε_b j^{a+b} J_a(y_c(n)) J_b(y_τ(n))/Ψ̂`. The set
//! `S` of kept terms is chosen per chirp from their sizes (below) — not a tensor product
//! `a < K_c, b < K_τ`: e.g. for path rates up to 7.7 m/s and `|ω_n|` up to 3e5 rad/s (unit test
//! `kept_terms_meet_the_bound`) the chirp-rate corrections `(1, 0)`, `(2, 0)`, the phase-noise
//! corrections `(0, 1)`, `(0, 2)` and the cross term `(1, 1)` are kept while `(2, 1)`, `(1, 2)`,
//! `(0, 3)` are not — 6 grids where the tensor product had 3 × 3.
//!
//! **Error bound.** `|T_k(s)| ≤ 1` on [−1, 1] and `|J_k(y)| ≤ (|y|/2)^k/k!` for real `y`
//! (DLMF 10.14.4), so at sample `n` every gridded echo's truncation error, relative to its
//! amplitude, is at most `E_S(n) = Σ_{(a,b)∉S} u_a(n)·v_b(n)` (dimensionless), with
//! `u_a(n) = ε_a (|y_c(n)|/2)^a/a!` and `v_b(n) = ε_b (|y_τ(n)|/2)^b/b!` — the same for every
//! echo of the chirp. The criterion is its rms over the chirp's `N` samples,
//! `‖E_S‖ = (N⁻¹ Σ_n E_S(n)²)^{1/2} ≤ `[`TOL_RMS`]. By Minkowski's inequality
//! `‖E_S‖ ≤ Σ_{(a,b)∉S; a ≤ K_c, b ≤ K_τ} r_ab + R`, where
//! - `r_ab = ‖u_a v_b‖ = ε_a ε_b/(a!·b!)·(N⁻¹ Σ_n p_n^a q_n^b)^{1/2}`, `p_n = (y_c(n)/2)²`,
//!   `q_n = (y_τ(n)/2)²`: computed per chirp from the moments of the actual `m` and `ω_n`;
//! - `R = t(x_c, K_c)·(2e^{x_τ/2} − 1) + (2e^{x_c/2} − 1)·t(x_τ, K_τ)` bounds (pointwise, so
//!   also in rms) every term with `a > K_c` or `b > K_τ`: `t(x, K) = 2(x/2)^{K+1}/(K+1)! ·
//!   1/(1 − x/(2(K+2)))` majorises `Σ_{k>K} ε_k (x/2)^k/k!` by a geometric series (term ratio
//!   `(x/2)/(k+1) ≤ x/(2(K+2))`), and `Σ_{k≥0} ε_k (x/2)^k/k! ≤ 2e^{x/2} − 1`. `K_c`, `K_τ` are
//!   the smallest orders (≤ [`ORDER_MAX`]) whose share of `R` is ≤ `TOL_RMS/64`, so only
//!   `(K_c + 1)(K_τ + 1)` moments are formed (e.g. 4 × 4 for the paper frame with phase noise).
//!
//! `S` takes the terms in decreasing `r_ab` until the rest (with `R`) sums to `≤ TOL_RMS`; a
//! chirp that would need more than [`GRIDS_MAX`] grids (or has `max(x_c, x_τ) > 1` rad) goes to
//! the exact kernel whole.
//!
//! **Why an rms criterion.** The acceptance (`tests/many_vs_exact.rs`: the frame's rms
//! difference to the exact kernel ≤ 1e-5 of the signal's rms) is an rms. An echo `p` of
//! amplitude `A_p` errs by `e_p(n)` with `|e_p(n)| ≤ A_p·E_S(n)`, so `‖e_p‖ ≤ A_p·TOL_RMS`
//! rigorously; the errors of different echoes carry their own phases (the scatterers' `φ`,
//! independent) and add in power, `E‖Σ_p e_p‖² ≤ TOL_RMS²·Σ_p A_p²`, while the signal's mean
//! power is `Σ_p A_p²` for tones more than a bin apart — the frame error is ≈ `TOL_RMS` of the
//! signal rms, 10× inside the acceptance (the worst coherent case is `TOL_RMS·Σ_p A_p`). The
//! pointwise worst case `max_n E_S(n)` is larger than the rms: for the phase-noise terms
//! `max_n|ω_n| ≈ 3σ_ω` of a Gaussian `ω_n`, so the rms of `|ω_n|^b` is only 0.33, 0.19, 0.14 of
//! its maximum for `b = 1, 2, 3` — the tensor-product path this replaced sized both factors by
//! the maximum (1e-6 each) and carried 8–12 grids.
//!
//! Other errors, per echo relative to its amplitude: gridding ≈ 1e-7 ([`crate::nufft`]), f32
//! spreading and FFT ≈ 1e-7, the remainder and drift checks ≤ [`TOL_TERM`] each, the Bessel
//! series (truncated where the first omitted term is below 1e-15). `tests/many_vs_exact.rs`
//! measures the frame error.

use crate::fast::{self, cis_cycles};
use crate::nufft::{Gridder, W};
use crate::synth::{ChirpTiming, Prepared};
use egoradar_radar::SPEED_OF_LIGHT_M_S;
use num_complex::{Complex32, Complex64};
use std::f64::consts::PI;
use wide::f32x8;

/// Bound on each dropped per-echo remainder (cubic/quartic phase, delay drift; rad), relative
/// to the echo's amplitude.
pub(crate) const TOL_TERM: f64 = 1e-6;
/// Bound on the rms over a chirp of the truncated separable series, relative to each echo's
/// amplitude (see the module docs).
pub(crate) const TOL_RMS: f64 = 1e-6;
/// Highest Chebyshev order `K` of either factor.
pub(crate) const ORDER_MAX: usize = 5;
/// Most grids per (chirp, RX).
pub(crate) const GRIDS_MAX: usize = 12;

/// Orders `0..=ORDER_MAX`.
const NO: usize = ORDER_MAX + 1;
/// RX slots handled per job (the IWR1843 has 4).
const RX: usize = 4;
const INV_2PI: f64 = 1.0 / (2.0 * PI);

/// One (echo, TX) job: its tones at the chirp centre for each RX slot.
#[derive(Clone, Copy, Default)]
struct Job {
    /// `D1` (cycles/sample).
    f: [f64; RX],
    /// Phase of the weight (cycles): `D0 + D2·h + φ/2π`.
    th: [f64; RX],
    /// `D2` (cycles/sample²).
    c: [f64; RX],
    /// τ at the centre (s).
    tau: [f64; RX],
    amp: f64,
}

/// Per-thread buffers of the many-echo path.
#[derive(Default)]
pub(crate) struct Scratch {
    jobs: Vec<Job>,
    exact: Vec<Prepared>,
    re: Vec<f32>,
    im: Vec<f32>,
    spec: Vec<Complex32>,
    fft_scratch: Vec<Complex32>,
    /// `y_c(n)/2`, `y_τ(n)/2` (rad) per sample.
    yc: Vec<f64>,
    yt: Vec<f64>,
    /// `J_a(y_c(n))` per order in use and sample; `J_b(y_τ(n))` likewise.
    jc: Vec<f64>,
    jt: Vec<f64>,
    /// Per grid and sample: `E(n)·ε_a ε_b j^{a+b} J_a(y_c(n)) J_b(y_τ(n))/Ψ̂`.
    post: Vec<Complex32>,
    /// `E(n)/Ψ̂` per sample.
    mid: Vec<Complex64>,
    /// One RX row's sum over the grids.
    acc: Vec<Complex32>,
    fast: fast::Scratch,
}

/// `1/k!` for `k = 0..=ORDER_MAX + 1`.
const INV_FACT: [f64; NO + 1] = {
    let mut t = [1.0; NO + 1];
    let mut k = 1;
    while k <= NO {
        t[k] = t[k - 1] / k as f64;
        k += 1;
    }
    t
};

/// `ε_k`: 1 for `k = 0`, 2 otherwise (Jacobi–Anger).
#[inline(always)]
fn eps(k: usize) -> f64 {
    if k == 0 { 1.0 } else { 2.0 }
}

/// `t(x, K)`: majorant of `Σ_{k>K} ε_k (x/2)^k/k!` (module docs); `∞` when the geometric
/// majorant does not converge.
fn tail(x: f64, k: usize) -> f64 {
    let ratio = x / (2.0 * (k + 2) as f64);
    if ratio >= 1.0 {
        return f64::INFINITY;
    }
    2.0 * (0.5 * x).powi(k as i32 + 1) * INV_FACT[k + 1] / (1.0 - ratio)
}

/// Smallest order `K ≤ ORDER_MAX` of a factor whose tail, times the other factor's whole
/// series `other` (≤ `2e^{x/2} − 1`), is within `TOL_RMS/64`; `ORDER_MAX` if none is.
fn order_for(x: f64, other: f64) -> usize {
    (0..=ORDER_MAX)
        .find(|&k| tail(x, k) * other <= TOL_RMS / 64.0)
        .unwrap_or(ORDER_MAX)
}

/// Kept terms `(a, b)` of the separable series, largest first, or `None` when more than
/// [`GRIDS_MAX`] are needed. `yc`, `yt` hold `y/2` per sample (`yt` empty without phase noise);
/// `x_c`, `x_τ` (rad) are the factors' maxima.
fn choose_terms(yc: &[f64], yt: &[f64], x_c: f64, x_t: f64) -> Option<Vec<(usize, usize)>> {
    if x_c.max(x_t) > 1.0 {
        return None;
    }
    // Whole-series majorants Σ_k ε_k (x/2)^k/k! ≤ 2e^{x/2} − 1 of each factor.
    let (whole_c, whole_t) = (2.0 * (0.5 * x_c).exp() - 1.0, 2.0 * (0.5 * x_t).exp() - 1.0);
    let ka = order_for(x_c, whole_t);
    let kb = if yt.is_empty() {
        0
    } else {
        order_for(x_t, whole_c)
    };
    // Every term with a > K_c or b > K_τ, pointwise (so also in rms).
    let r_tail =
        tail(x_c, ka) * whole_t + whole_c * if yt.is_empty() { 0.0 } else { tail(x_t, kb) };
    // Moments N⁻¹ Σ_n p^a q^b, p = (y_c/2)², q = (y_τ/2)², for a ≤ K_c, b ≤ K_τ.
    let mut mom = [[0.0f64; NO]; NO];
    for (n, &c) in yc.iter().enumerate() {
        let p = c * c;
        let q = yt.get(n).map_or(0.0, |t| t * t);
        let mut pa = 1.0;
        for row in mom.iter_mut().take(ka + 1) {
            let mut qb = pa;
            for v in row.iter_mut().take(kb + 1) {
                *v += qb;
                qb *= q;
            }
            pa *= p;
        }
    }
    let inv_n = 1.0 / yc.len().max(1) as f64;
    let mut terms: Vec<(f64, usize, usize)> = Vec::with_capacity(NO * NO);
    for (a, row) in mom.iter().enumerate().take(ka + 1) {
        for (b, &m) in row.iter().enumerate().take(kb + 1) {
            let r = eps(a) * eps(b) * INV_FACT[a] * INV_FACT[b] * (m * inv_n).sqrt();
            terms.push((r, a, b));
        }
    }
    // Largest first; ties by (a, b) so the order is fully determined.
    terms.sort_by(|x, y| y.0.total_cmp(&x.0).then((x.1, x.2).cmp(&(y.1, y.2))));
    // Smallest prefix whose complement (Minkowski, with the tail) stays within TOL_RMS; the
    // suffix sums are formed from the small end so that no cancellation enters.
    let mut rest = [r_tail; NO * NO + 1];
    for k in (0..terms.len()).rev() {
        rest[k] = rest[k + 1] + terms[k].0;
    }
    let k = (1..=terms.len()).find(|&k| rest[k] <= TOL_RMS)?;
    (k <= GRIDS_MAX).then(|| terms[..k].iter().map(|t| (t.1, t.2)).collect())
}

/// `J_k(2·y2)` for `k = 0..=k_max` and each `y2 = y/2` of `ys`, into `out[k·len + n]`, by the
/// power series `J_k(y) = Σ_i (−1)^i (y/2)^{2i+k}/(i!(i+k)!)` (DLMF 10.2.2) with `terms` terms
/// (alternating with decreasing terms for |y| ≤ 2: the error is below the first omitted term).
fn bessel_table(ys: &[f64], k_max: usize, terms: usize, out: &mut Vec<f64>) {
    let len = ys.len();
    let terms = terms.min(SERIES_MAX);
    out.clear();
    out.resize((k_max + 1) * len, 0.0);
    for k in 0..=k_max {
        let inv = &INV_SERIES[k][..terms];
        let dst = &mut out[k * len..(k + 1) * len];
        for (o, &h) in dst.iter_mut().zip(ys) {
            let q = -h * h;
            // lead = (y/2)^k/k!
            let mut lead = INV_FACT[k];
            for _ in 0..k {
                lead *= h;
            }
            let mut term = lead;
            let mut sum = lead;
            for &c in &inv[1..] {
                term *= q * c;
                sum += term;
            }
            *o = sum;
        }
    }
}

/// Most terms of the Bessel series.
const SERIES_MAX: usize = 12;

/// `1/(i·(i + k))` for the series' term ratio (index 0 unused).
const INV_SERIES: [[f64; SERIES_MAX]; NO] = {
    let mut t = [[0.0; SERIES_MAX]; NO];
    let mut k = 0;
    while k < NO {
        let mut i = 1;
        while i < SERIES_MAX {
            t[k][i] = 1.0 / (i * (i + k)) as f64;
            i += 1;
        }
        k += 1;
    }
    t
};

/// Series terms for `|y| ≤ x`: the first omitted term `(x/2)^{2i}/(i!)²` below 1e-15.
fn series_terms(x: f64) -> usize {
    let q = 0.25 * x * x;
    let mut t = 1.0;
    for i in 1..SERIES_MAX {
        t *= q / (i * i) as f64;
        if t < 1e-15 {
            return i;
        }
    }
    SERIES_MAX
}

/// `T_0..T_k_max(s)` by `T_{k+1} = 2s·T_k − T_{k−1}`.
#[inline(always)]
fn cheb(s: f64, k_max: usize) -> [f64; NO] {
    let mut t = [0.0; NO];
    t[0] = 1.0;
    if k_max >= 1 {
        t[1] = s;
    }
    for k in 2..=k_max {
        t[k] = 2.0 * s * t[k - 1] - t[k - 2];
    }
    t
}

/// `D0..D4` of `θ(n_c + m)` (cycles per sample^k) for the paths of one (echo, TX) to each RX
/// slot: the quartic of [`crate::fast`]'s module docs re-expanded about `u_c` (plain lane
/// loops over the slots, which the compiler vectorises).
#[inline]
fn centre_poly(t: &ChirpTiming, u_c: f64, l: &[[f64; RX]; 3]) -> [[f64; RX]; 5] {
    let (f0, s) = (t.f0_hz, t.slope_hz_per_s);
    let u = u_c;
    let ts = t.ts_s;
    let mut out = [[0.0; RX]; 5];
    for k in 0..RX {
        let a = l[0][k] / SPEED_OF_LIGHT_M_S;
        let b = l[1][k] / SPEED_OF_LIGHT_M_S;
        let d = 0.5 * l[2][k] / SPEED_OF_LIGHT_M_S;
        let c0 = f0 * a - 0.5 * s * a * a;
        let c1 = f0 * b + s * a - s * a * b;
        let c2 = f0 * d + s * b - 0.5 * s * (b * b + 2.0 * a * d);
        let c3 = s * d - s * b * d;
        let c4 = -0.5 * s * d * d;
        out[0][k] = c0 + u * (c1 + u * (c2 + u * (c3 + u * c4)));
        out[1][k] = (c1 + u * (2.0 * c2 + u * (3.0 * c3 + u * 4.0 * c4))) * ts;
        out[2][k] = (c2 + u * (3.0 * c3 + u * 6.0 * c4)) * ts * ts;
        out[3][k] = (c3 + u * 4.0 * c4) * ts * ts * ts;
        out[4][k] = c4 * ts * ts * ts * ts;
    }
    out
}

/// Same contract as [`crate::reference::accumulate`], for the chirp planned by `g`.
pub(crate) fn accumulate(
    g: &Gridder,
    t: &ChirpTiming,
    rx: &[usize],
    echoes: &[Prepared],
    omega: Option<&[f64]>,
    scr: &mut Scratch,
    rows: &mut [Complex64],
) {
    let n_rx = rx.len();
    let n_tot = t.n_total();
    debug_assert_eq!(n_tot, g.n_out);
    if n_rx == 0 || n_tot == 0 || echoes.is_empty() {
        return;
    }
    if n_rx > RX {
        fast::accumulate(t, rx, echoes, omega, &mut scr.fast, rows);
        return;
    }
    let om_max = omega.map_or(0.0, |w| w.iter().fold(0.0f64, |a, v| a.max(v.abs())));
    let spread = setup_jobs(g, t, rx, echoes, om_max, scr);
    let terms = spread.and_then(|s| plan(g, omega, om_max, &s, scr).map(|t| (s, t)));
    let Some((sp, terms)) = terms else {
        // Too much spread for the series (or nothing gridded): the exact kernel for all.
        fast::accumulate(t, rx, echoes, omega, &mut scr.fast, rows);
        return;
    };
    spread_jobs(g, n_rx, &sp, &terms, scr);
    fft_combine(g, n_rx, terms.len(), scr, rows);
    // Echoes outside the expansion's validity: the exact kernel.
    if !scr.exact.is_empty() {
        fast::accumulate(t, rx, &scr.exact, omega, &mut scr.fast, rows);
    }
}

/// Midpoints and half-spreads of `D2` (cycles/sample²) and τ (s) over the gridded jobs.
#[derive(Clone, Copy)]
struct Spread {
    c_mid: f64,
    c_half: f64,
    tau_mid: f64,
    tau_half: f64,
}

/// Stage 1: the tones at the chirp centre of every (echo, TX) into `scr.jobs`; echoes with a
/// large remainder into `scr.exact`. Returns the spreads, or `None` if nothing is gridded.
#[inline(never)]
fn setup_jobs(
    g: &Gridder,
    t: &ChirpTiming,
    rx: &[usize],
    echoes: &[Prepared],
    om_max: f64,
    scr: &mut Scratch,
) -> Option<Spread> {
    let n_rx = rx.len();
    let n_tot = t.n_total();
    let nc = g.centre;
    let m_max = nc.max(n_tot - 1 - nc) as f64;
    let h = 0.5 * m_max * m_max;
    let u_c = t.u0_s + nc as f64 * t.ts_s;
    let half_chirp_s = m_max * t.ts_s;
    scr.jobs.clear();
    scr.exact.clear();
    let m3 = m_max.powi(3);
    let m4 = m_max.powi(4);
    let pn_drift = half_chirp_s / SPEED_OF_LIGHT_M_S * om_max;
    let (mut c_lo, mut c_hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let (mut t_lo, mut t_hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for e in echoes {
        let start = scr.jobs.len();
        let mut ok = true;
        for &tx in &t.tx {
            let mut l = [[0.0; RX]; 3];
            for (k, &r) in rx.iter().enumerate() {
                let p = e.path[tx][r];
                l[0][k] = p.length_m;
                l[1][k] = p.rate_m_s;
                l[2][k] = p.accel_m_s2;
            }
            // Unused slots repeat slot 0 (their results are never spread).
            for k in n_rx..RX {
                for q in &mut l {
                    q[k] = q[0];
                }
            }
            let d = centre_poly(t, u_c, &l);
            let mut job = Job {
                amp: e.amp_counts,
                ..Job::default()
            };
            for k in 0..RX {
                let rem = 2.0 * PI * (d[3][k].abs() * m3 + d[4][k].abs() * m4);
                let drift = (l[1][k].abs() + l[2][k].abs() * half_chirp_s) * pn_drift;
                ok &= (rem <= TOL_TERM) & (drift <= TOL_TERM);
                job.f[k] = d[1][k];
                job.th[k] =
                    (d[0][k] - fast::round_ne(d[0][k])) + d[2][k] * h + e.phase_rad * INV_2PI;
                job.c[k] = d[2][k];
                job.tau[k] = (l[0][k] + u_c * (l[1][k] + 0.5 * l[2][k] * u_c)) / SPEED_OF_LIGHT_M_S;
            }
            scr.jobs.push(job);
        }
        if ok {
            for job in &scr.jobs[start..] {
                for k in 0..n_rx {
                    c_lo = c_lo.min(job.c[k]);
                    c_hi = c_hi.max(job.c[k]);
                    t_lo = t_lo.min(job.tau[k]);
                    t_hi = t_hi.max(job.tau[k]);
                }
            }
        } else {
            scr.jobs.truncate(start);
            scr.exact.push(e.clone());
        }
    }
    (!scr.jobs.is_empty()).then_some(Spread {
        c_mid: 0.5 * (c_lo + c_hi),
        c_half: 0.5 * (c_hi - c_lo),
        tau_mid: 0.5 * (t_lo + t_hi),
        tau_half: 0.5 * (t_hi - t_lo),
    })
}

/// Stage 2: the kept terms (module docs) and their output factors `scr.post`; `None` when the
/// chirp needs more than [`GRIDS_MAX`] grids.
#[inline(never)]
fn plan(
    g: &Gridder,
    omega: Option<&[f64]>,
    om_max: f64,
    sp: &Spread,
    scr: &mut Scratch,
) -> Option<Vec<(usize, usize)>> {
    let n_tot = g.n_out;
    let nc = g.centre as f64;
    let m_max = (g.centre as f64).max((n_tot - 1) as f64 - nc);
    let h = 0.5 * m_max * m_max;
    // Per-sample y/2 of both factors.
    scr.yc.clear();
    scr.yc
        .extend((0..n_tot).map(|n| PI * sp.c_half * ((n as f64 - nc).powi(2) - h)));
    scr.yt.clear();
    if let Some(w) = omega {
        scr.yt.extend(w.iter().map(|&v| 0.5 * sp.tau_half * v));
    }
    let x_c = 2.0 * PI * sp.c_half * h;
    let x_t = sp.tau_half * om_max;
    let terms = choose_terms(&scr.yc, &scr.yt, x_c, x_t)?;
    let a_max = terms.iter().map(|t| t.0).max().unwrap_or(0);
    let b_max = terms.iter().map(|t| t.1).max().unwrap_or(0);
    bessel_table(&scr.yc, a_max, series_terms(x_c), &mut scr.jc);
    if omega.is_some() {
        bessel_table(&scr.yt, b_max, series_terms(x_t), &mut scr.jt);
    } else {
        scr.jt.clear();
        scr.jt.resize(n_tot, 1.0); // J_0(0)
    }
    // E(n)/Ψ̂ = e^{j(2π c_mid (m² − h) + τ_mid ω_n)}/Ψ̂((n − n_c)/Ng).
    // Two passes (phase, then a tight branch-free `cis` loop the compiler vectorises).
    scr.mid.clear();
    scr.mid.extend((0..n_tot).map(|n| {
        let m = n as f64 - nc;
        let cyc = sp.c_mid * (m * m - h);
        Complex64::new(
            omega.map_or(cyc, |w| cyc + sp.tau_mid * w[n] * INV_2PI),
            0.0,
        )
    }));
    for (v, &dc) in scr.mid.iter_mut().zip(&g.deconv) {
        let (co, si) = cis_cycles(v.re);
        let dc = dc as f64;
        *v = Complex64::new(co * dc, si * dc);
    }
    scr.post.clear();
    scr.post.reserve(terms.len() * n_tot);
    for &(a, b) in &terms {
        let e = eps(a) * eps(b);
        let jc = &scr.jc[a * n_tot..(a + 1) * n_tot];
        let jt = &scr.jt[b * n_tot..(b + 1) * n_tot];
        // j^{a+b}: (re, im) → (re, im), (−im, re), (−re, −im), (im, −re).
        let (sr, si, swap) = match (a + b) % 4 {
            0 => (1.0, 1.0, false),
            1 => (-1.0, 1.0, true),
            2 => (-1.0, -1.0, false),
            _ => (1.0, -1.0, true),
        };
        scr.post
            .extend(scr.mid.iter().zip(jc).zip(jt).map(|((&m, &u), &v)| {
                let f = e * u * v;
                let (re, im) = if swap { (m.im, m.re) } else { (m.re, m.im) };
                Complex32::new((sr * f * re) as f32, (si * f * im) as f32)
            }));
    }
    Some(terms)
}

/// Stage 3: every job into its RX slots' grids, weight `T_a(s_c)·T_b(s_τ)` per kept term.
#[inline(never)]
fn spread_jobs(g: &Gridder, n_rx: usize, sp: &Spread, terms: &[(usize, usize)], scr: &mut Scratch) {
    let lp = g.padded_len();
    let n_grid = terms.len();
    let per_rx = n_grid * lp;
    let a_max = terms.iter().map(|t| t.0).max().unwrap_or(0);
    let b_max = terms.iter().map(|t| t.1).max().unwrap_or(0);
    let inv_c = if sp.c_half > 0.0 {
        1.0 / sp.c_half
    } else {
        0.0
    };
    let inv_t = if sp.tau_half > 0.0 {
        1.0 / sp.tau_half
    } else {
        0.0
    };
    scr.re.clear();
    scr.re.resize(n_rx * per_rx, 0.0);
    scr.im.clear();
    scr.im.resize(n_rx * per_rx, 0.0);
    let (re, im) = (&mut scr.re[..], &mut scr.im[..]);
    for job in &scr.jobs {
        let mut zr = [0.0; RX];
        let mut zi = [0.0; RX];
        for k in 0..RX {
            let (co, si) = cis_cycles(job.th[k]);
            zr[k] = job.amp * co;
            zi[k] = job.amp * si;
        }
        // All slots' taps first: independent polynomial chains the CPU overlaps.
        let taps: [(usize, f32x8); RX] = std::array::from_fn(|k| g.taps(job.f[k]));
        for (k, &(i0, w)) in taps.iter().enumerate().take(n_rx) {
            let w = w.to_array();
            let tc = cheb((job.c[k] - sp.c_mid) * inv_c, a_max);
            let tt = cheb((job.tau[k] - sp.tau_mid) * inv_t, b_max);
            let mut o = k * per_rx + i0;
            for &(a, b) in terms {
                let l = tc[a] * tt[b];
                spread8(&mut re[o..o + W], &w, (zr[k] * l) as f32);
                spread8(&mut im[o..o + W], &w, (zi[k] * l) as f32);
                o += lp;
            }
        }
    }
}

/// Stage 4: per RX slot, fold and FFT each grid, then `row(n) += Σ_grids spec(bin n)·post(n)`.
#[inline(never)]
fn fft_combine(g: &Gridder, n_rx: usize, n_grid: usize, scr: &mut Scratch, rows: &mut [Complex64]) {
    let n_tot = g.n_out;
    let lp = g.padded_len();
    let ng = g.ng;
    let per_rx = n_grid * lp;
    scr.spec.resize(n_grid * ng, Complex32::new(0.0, 0.0));
    scr.fft_scratch
        .resize(g.fft_scratch_len(), Complex32::new(0.0, 0.0));
    let nc = g.centre;
    for slot in 0..n_rx {
        for gi in 0..n_grid {
            let o = slot * per_rx + gi * lp;
            g.fold_fft(
                &scr.re[o..o + lp],
                &scr.im[o..o + lp],
                &mut scr.spec[gi * ng..(gi + 1) * ng],
                &mut scr.fft_scratch,
            );
        }
        // acc(n) = Σ_grids spec(bin n)·post(n), grid by grid over the two contiguous runs of
        // bins (n < n_c: bins Ng − n_c.., then bins 0..).
        scr.acc.clear();
        scr.acc.resize(n_tot, Complex32::new(0.0, 0.0));
        for gi in 0..n_grid {
            let spec = &scr.spec[gi * ng..(gi + 1) * ng];
            let post = &scr.post[gi * n_tot..(gi + 1) * n_tot];
            let (lo, hi) = scr.acc.split_at_mut(nc);
            for ((a, &s), &p) in lo.iter_mut().zip(&spec[ng - nc..]).zip(&post[..nc]) {
                *a += s * p;
            }
            for ((a, &s), &p) in hi.iter_mut().zip(&spec[..n_tot - nc]).zip(&post[nc..]) {
                *a += s * p;
            }
        }
        let row = &mut rows[slot * n_tot..(slot + 1) * n_tot];
        for (v, a) in row.iter_mut().zip(&scr.acc) {
            *v += Complex64::new(a.re as f64, a.im as f64);
        }
    }
}

/// `dst[i] += w[i]·v` for the 8 taps (a plain lane loop the compiler vectorises).
#[inline(always)]
fn spread8(dst: &mut [f32], w: &[f32; W], v: f32) {
    for (d, &wi) in dst[..W].iter_mut().zip(w) {
        *d += wi * v;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bessel_series_matches_tabulated_values() {
        // DLMF / Abramowitz & Stegun Table 9.1.
        let mut out = Vec::new();
        bessel_table(&[0.5, 0.25], 3, series_terms(1.0), &mut out);
        let want = [
            (0, 0, 0.765_197_686_557_966_6),
            (1, 0, 0.440_050_585_744_933_5),
            (2, 0, 0.114_903_484_931_900_5),
            (3, 0, 0.019_563_353_982_668_4),
            (0, 1, 0.938_469_807_240_812_9),
            (3, 1, 0.002_563_729_994_587_2),
        ];
        for (k, n, v) in want {
            let got = out[k * 2 + n];
            assert!((got - v).abs() < 1e-15, "J_{k}: {got} vs {v}");
        }
    }

    /// The kept terms reproduce `e^{j y_c s_c}·e^{j y_τ s_τ}` within the module's bound: per
    /// sample below `E_S(n)`, in rms over the chirp below `TOL_RMS`.
    #[test]
    #[allow(clippy::needless_range_loop)] // n, a, b index several tables at once
    fn kept_terms_meet_the_bound() {
        let n_tot = 284usize;
        let nc = 142.0;
        let h = 0.5 * nc * nc;
        for (c_half, om) in [(1.3e-7, 1.0e6), (6e-8, 3e5), (2e-7, 0.0), (1e-9, 2e6)] {
            let tau_half = 34e-9;
            let yc: Vec<f64> = (0..n_tot)
                .map(|n| PI * c_half * ((n as f64 - nc).powi(2) - h))
                .collect();
            // A deterministic "noise" sequence reaching ±om.
            let yt: Vec<f64> = if om > 0.0 {
                (0..n_tot)
                    .map(|n| {
                        0.5 * tau_half * om * ((n as f64 * 0.737).sin() * (n as f64 * 0.1).cos())
                    })
                    .collect()
            } else {
                Vec::new()
            };
            let x_c = 2.0 * PI * c_half * h;
            let x_t = 2.0 * yt.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            let terms = choose_terms(&yc, &yt, x_c, x_t).unwrap();
            let mut sum_sq = [0.0f64; 3];
            for (k, &(sc, st)) in [(1.0, -1.0), (-0.3, 0.8), (0.77, 0.05)].iter().enumerate() {
                for n in 0..n_tot {
                    let yt_n = yt.get(n).copied().unwrap_or(0.0);
                    let exact = Complex64::from_polar(1.0, 2.0 * yc[n] * sc + 2.0 * yt_n * st);
                    let mut jc = Vec::new();
                    let mut jt = Vec::new();
                    bessel_table(&[yc[n]], ORDER_MAX, 12, &mut jc);
                    bessel_table(&[yt_n], ORDER_MAX, 12, &mut jt);
                    let tc = cheb(sc, ORDER_MAX);
                    let tt = cheb(st, ORDER_MAX);
                    let mut approx = Complex64::new(0.0, 0.0);
                    for &(a, b) in &terms {
                        let v = eps(a) * eps(b) * jc[a] * jt[b] * tc[a] * tt[b];
                        approx += Complex64::new(0.0, 1.0).powu((a + b) as u32) * v;
                    }
                    // E_S(n) over a, b ≤ ORDER_MAX (the tail is far smaller here).
                    let mut bound = 0.0;
                    for a in 0..NO {
                        for b in 0..NO {
                            if !terms.contains(&(a, b)) {
                                bound += eps(a)
                                    * eps(b)
                                    * yc[n].abs().powi(a as i32)
                                    * INV_FACT[a]
                                    * yt_n.abs().powi(b as i32)
                                    * INV_FACT[b];
                            }
                        }
                    }
                    let err = (approx - exact).norm();
                    assert!(err <= bound + 1e-15, "n {n}: {err:e} > {bound:e}");
                    sum_sq[k] += err * err;
                }
            }
            for s in sum_sq {
                let rms = (s / n_tot as f64).sqrt();
                assert!(
                    rms <= TOL_RMS,
                    "{c_half:e}, {om:e}: rms {rms:e} ({terms:?})"
                );
            }
            eprintln!("c_half {c_half:e}, ω {om:e}: x_c {x_c:.2e}, x_τ {x_t:.2e}, terms {terms:?}");
        }
    }
}
