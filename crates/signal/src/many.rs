//! The many-echo synthesis path: each (chirp, RX) row as a type-1 non-uniform FFT of its
//! echoes' tones ([`crate::nufft`]), with the per-sample effects carried by interpolation in a
//! few nodes whose error is bounded per chirp.
//!
//! **Expansion about the chirp centre.** Per (echo, TX, RX) the beat phase of the synthesis model (`docs/PHYSICS.md`) is
//! the exact quartic `θ(n) = Σ_k D_k·m^k` (cycles) in `m = n − n_c`, `n_c = N/2` (see
//! [`crate::fast`] for the coefficients in `u`; here they are re-expanded about the centre's
//! fast time `u_c = u0 + n_c/fs`). The sample `A·e^{j(2πθ(n) + φ + τω_n)}` is split as
//!
//! `A·e^{j(2π(D0 + D2·h) + φ)} · e^{j2π D1 m} · e^{j2π D2 (m² − h)} · e^{jτ ω_n} · e^{j2π(D3 m³ + D4 m⁴)}`,
//!
//! with `h = M²/2`, `M = max|m|`, so `|m² − h| ≤ h`:
//! - the first factor is the point's complex weight, the second its NUFFT frequency `D1`;
//! - the **chirp-rate factor** (intra-chirp Doppler and the `S·τ'` term, `D2 ≈ S·L'/c·ts²`) is
//!   interpolated in `D2` on `K_c` Chebyshev nodes `c_a` spanning the chirp's echoes:
//!   `e^{j2π D2 (m²−h)} ≈ Σ_a ℓ_a(D2)·e^{j2π c_a (m²−h)}` — each node one NUFFT grid with
//!   weights `ℓ_a(D2_p)`, multiplied after the FFT by its own `e^{j2π c_a (m²−h)}`;
//! - the **LO phase noise** factor `e^{jτω_n}` (τ at the chirp centre; [`crate::phase_noise`]) is
//!   interpolated in τ on `K_τ` Chebyshev nodes `τ_b` spanning the chirp's delays — the
//!   echoes share `K_τ` phase-noise series instead of one each ("delay bins" with Lagrange
//!   weights);
//! - the **cubic and quartic remainder** is dropped; an echo whose bound
//!   `2π(|D3|·M³ + |D4|·M⁴)` exceeds [`TOL_TERM`] goes to the exact kernel instead, as does one
//!   whose delay drifts over the chirp by more than `TOL_TERM/max|ω|` (τ is held at the centre).
//!
//! **Error bound.** Chebyshev interpolation of `e^{jxs}` on `s ∈ [−1, 1]` with K nodes errs by at
//! most `√2·x^K/(2^{K−1}·K!)` (the interpolation remainder `max|f^{(K)}|/(2^{K−1}K!)` for the
//! real and the imaginary part); `K` is the smallest of 1..=[`K_MAX`] that brings this to
//! [`TOL_TERM`] for `x = 2π·ΔD2·h` (rate) and `x = Δτ·max_n|ω_n|` (phase noise), Δ the half
//! spread over the chirp's echoes. The tensor product of the two errs by at most the sum of
//! the two bounds times the Lebesgue constant of the other (< 2 for K ≤ 4). With the gridding
//! error (≈ 1e-7) and the f32 accumulation, every echo's contribution is within ≈ 4e-6 of its
//! amplitude of the exact kernel's model; a chirp that needs more than `K_MAX` nodes falls back
//! to the exact kernel whole. `tests/many_vs_exact.rs` measures the frame error.

use crate::fast::{self, cis_cycles};
use crate::nufft::{Gridder, W};
use crate::synth::{ChirpTiming, Prepared};
use egoradar_radar::SPEED_OF_LIGHT_M_S;
use num_complex::{Complex32, Complex64};
use std::f64::consts::PI;
use wide::f32x8;

/// Bound on each truncated expansion, relative to the echo's amplitude.
pub(crate) const TOL_TERM: f64 = 1e-6;
/// Most interpolation nodes per factor.
pub(crate) const K_MAX: usize = 4;

/// RX slots handled per job (the IWR1843 has 4).
const RX: usize = 4;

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
    /// Per grid `g = a·K_τ + b` and sample: `e^{j2π c_a(m²−h)}·e^{jτ_b ω_n}/Ψ̂`.
    post: Vec<Complex32>,
    fast: fast::Scratch,
}

/// Smallest K ≤ K_MAX with `√2·x^K/(2^{K−1}K!) ≤ TOL_TERM`, or `None`.
fn nodes_for(x: f64) -> Option<usize> {
    let mut term = std::f64::consts::SQRT_2; // √2·x^K/(2^{K−1}K!) built up in K
    for k in 1..=K_MAX {
        term *= x / if k == 1 { 1.0 } else { 2.0 * k as f64 };
        if term <= TOL_TERM {
            return Some(k);
        }
    }
    None
}

/// Chebyshev nodes on [−1, 1].
fn cheb_nodes(k: usize) -> [f64; K_MAX] {
    std::array::from_fn(|i| {
        if i < k {
            (PI * (2 * i + 1) as f64 / (2 * k) as f64).cos()
        } else {
            0.0
        }
    })
}

/// Lagrange basis `ℓ_i(s)` of the `k` nodes.
#[inline(always)]
fn lagrange(nodes: &[f64; K_MAX], k: usize, s: f64) -> [f64; K_MAX] {
    std::array::from_fn(|i| {
        if i >= k {
            return 0.0;
        }
        let mut l = 1.0;
        for (j, &sj) in nodes.iter().enumerate().take(k) {
            if j != i {
                l *= (s - sj) / (nodes[i] - sj);
            }
        }
        l
    })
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
    let nc = g.centre;
    let m_max = nc.max(n_tot - 1 - nc) as f64;
    let h = 0.5 * m_max * m_max;
    let u_c = t.u0_s + nc as f64 * t.ts_s;
    let om_max = omega.map_or(0.0, |w| w.iter().fold(0.0f64, |a, v| a.max(v.abs())));
    let half_chirp_s = m_max * t.ts_s;
    const INV_2PI: f64 = 1.0 / (2.0 * PI);

    // 1. Tones at the centre; echoes with a large remainder go to the exact kernel.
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

    // 2. Node counts from the spreads.
    let (c_mid, c_half) = (0.5 * (c_lo + c_hi), 0.5 * (c_hi - c_lo));
    let (tau_mid, tau_half) = if omega.is_some() {
        (0.5 * (t_lo + t_hi), 0.5 * (t_hi - t_lo))
    } else {
        (0.0, 0.0)
    };
    let plan = if scr.jobs.is_empty() {
        None
    } else {
        nodes_for(2.0 * PI * c_half * h).zip(nodes_for(tau_half * om_max))
    };
    let Some((kc, kt)) = plan else {
        // Too much spread for K_MAX nodes (or nothing gridded): the exact kernel for all.
        fast::accumulate(t, rx, echoes, omega, &mut scr.fast, rows);
        return;
    };
    let n_grid = kc * kt;
    let sc = cheb_nodes(kc);
    let st = cheb_nodes(kt);

    // 3. Output-side factors per grid, deconvolution included.
    scr.post.clear();
    scr.post.resize(n_grid * n_tot, Complex32::new(0.0, 0.0));
    for (a, &sa) in sc.iter().enumerate().take(kc) {
        let ca = c_mid + c_half * sa;
        for (b, &sb) in st.iter().enumerate().take(kt) {
            let tb = tau_mid + tau_half * sb;
            let dst = &mut scr.post[(a * kt + b) * n_tot..(a * kt + b + 1) * n_tot];
            for (n, v) in dst.iter_mut().enumerate() {
                let m = n as f64 - nc as f64;
                let mut cyc = ca * (m * m - h);
                if let Some(w) = omega {
                    cyc += tb * w[n] * INV_2PI;
                }
                let dc = g.deconv[n] as f64;
                let (co, si) = if cyc == 0.0 {
                    (1.0, 0.0)
                } else {
                    cis_cycles(cyc)
                };
                *v = Complex32::new((co * dc) as f32, (si * dc) as f32);
            }
        }
    }

    // 4. Spread every job into its RX slots' grids, then per RX and grid fold and FFT, and
    //    combine into the rows.
    let lp = g.padded_len();
    let ng = g.ng;
    let per_rx = n_grid * lp;
    scr.re.clear();
    scr.re.resize(n_rx * per_rx, 0.0);
    scr.im.clear();
    scr.im.resize(n_rx * per_rx, 0.0);
    for job in &scr.jobs {
        let mut zr = [0.0; RX];
        let mut zi = [0.0; RX];
        for k in 0..RX {
            let (co, si) = cis_cycles(job.th[k]);
            zr[k] = job.amp * co;
            zi[k] = job.amp * si;
        }
        for k in 0..n_rx {
            let (i0, w) = g.taps(job.f[k]);
            let base = k * per_rx + i0;
            if n_grid == 1 {
                spread(&mut scr.re[base..base + W], w, zr[k] as f32);
                spread(&mut scr.im[base..base + W], w, zi[k] as f32);
                continue;
            }
            let la = if kc > 1 {
                lagrange(&sc, kc, (job.c[k] - c_mid) / c_half)
            } else {
                [1.0; K_MAX]
            };
            let lt = if kt > 1 {
                lagrange(&st, kt, (job.tau[k] - tau_mid) / tau_half)
            } else {
                [1.0; K_MAX]
            };
            for (a, &wa) in la.iter().enumerate().take(kc) {
                for (b, &wb) in lt.iter().enumerate().take(kt) {
                    let l = wa * wb;
                    let gi = base + (a * kt + b) * lp;
                    spread(&mut scr.re[gi..gi + W], w, (zr[k] * l) as f32);
                    spread(&mut scr.im[gi..gi + W], w, (zi[k] * l) as f32);
                }
            }
        }
    }
    scr.spec.resize(n_grid * ng, Complex32::new(0.0, 0.0));
    scr.fft_scratch
        .resize(g.fft_scratch_len(), Complex32::new(0.0, 0.0));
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
        let row = &mut rows[slot * n_tot..(slot + 1) * n_tot];
        for (n, v) in row.iter_mut().enumerate() {
            let k = g.bin(n);
            let mut acc = Complex32::new(0.0, 0.0);
            for gi in 0..n_grid {
                acc += scr.spec[gi * ng + k] * scr.post[gi * n_tot + n];
            }
            *v += Complex64::new(acc.re as f64, acc.im as f64);
        }
    }

    // 5. Echoes outside the expansion's validity: the exact kernel.
    if !scr.exact.is_empty() {
        fast::accumulate(t, rx, &scr.exact, omega, &mut scr.fast, rows);
    }
}

/// `dst[i] += w[i]·v` for the 8 taps.
#[inline(always)]
fn spread(dst: &mut [f32], w: f32x8, v: f32) {
    let cur: [f32; W] = dst[..W].try_into().expect("8 taps");
    let r = f32x8::new(cur) + w * f32x8::splat(v);
    dst[..W].copy_from_slice(&r.to_array());
}
