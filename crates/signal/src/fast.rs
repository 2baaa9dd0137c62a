//! The fast echo-summing kernel: a second-order phasor recurrence in f32 lanes, anchored in f64.
//!
//! **Phase polynomial.** With the echo seam's expansion `L(u) = L0 + L1·u + ½L2·u²` we have
//! `τ(u) = a + b·u + d·u²` (`a = L0/c`, `b = L1/c`, `d = L2/(2c)`), and the beat phase of
//! docs/PHYSICS.md §3, `θ(u) = f0·τ + S·τ·u − S·τ²/2` (cycles), is *exactly* the quartic
//!
//! `θ = c0 + c1·u + c2·u² + c3·u³ + c4·u⁴`, with
//! `c0 = f0·a − S·a²/2`, `c1 = f0·b + S·a − S·a·b`, `c2 = f0·d + S·b − S·(b² + 2ad)/2`,
//! `c3 = S·d − S·b·d`, `c4 = −S·d²/2`,
//!
//! re-expanded in the sample index n (`u = u0 + n/fs`) as `θ(n) = Σ C_k·n^k` (f64).
//!
//! **Lanes.** Each RX row of `n_tot` samples is cut into [`SEGMENTS`] = 2 segments of
//! `M = ⌈n_tot/2⌉` samples (142 for the paper cfg with its HPF pre-roll); one (echo, TX) job
//! fills `n_rx·2` lanes, and 16/(n_rx·2) jobs run side by side in one pass of 16 f32 lanes —
//! two `wide::f32x8` vectors (explicit: LLVM vectorised the scalar lane loop poorly, 1.7×
//! slower). Two segments rather than four halve the f64 anchor work (−15 % frame time) for twice
//! the f32 drift below. The anchor computation is a plain lane loop that the compiler
//! vectorises. Per lane, at its first sample `n0`, the anchors come from f64: the phasor
//! `z = A·e^{j(2π·frac θ(n0) + phase)}` (θ reduced mod 1 cycle *before* leaving f64), the first
//! and second forward differences `α = Δθ(n0)`, `β = Δ²θ(n0)` (rad). The exact step is
//! `z_{m+1}/z_m = e^{j(α + β·m)}`; the kernel writes it as
//!
//! `z_{m+1} = y + j·x_m·y`,  `y = z_m·w`,  `w = e^{j(α + β·c)}`,  `x_m = β·(m − c)`,
//! `c = (M − 1)/2`,
//!
//! i.e. `e^{jx} ≈ 1 + jx` for the small chirp-rate term (|x| ≤ β·M/2 ≈ 3e-5 rad at 4 m/s). Why
//! not `w ← w·q`: the per-step change of w is ~10 f32 ulps, so its rounding is a systematic
//! ~4 % error of β and a quadratic phase drift (measured 2.4e-5 rad over 64 samples). Here the
//! small term is added to the fast-rotating `y`, whose rounding errors decorrelate.
//!
//! **Error budget** (tested against [`crate::reference`] in `tests/fast_vs_reference.rs`;
//! figures for M = 142): the cubic residual of the quadratic model, `C3·m(m−1)(m−2)` (≈ 3e-7 rad
//! for 20 m/s² path acceleration); `|1 + jx| − 1`, a magnitude bump ≤ β²M³/24 (8e-8 at 4 m/s);
//! `atan x − x` (odd in m − c, cancels); the f32 rounding of `w`, a phase/magnitude error growing
//! linearly over the segment (≤ 6e-8 per step) — the anchor is pre-shifted by half of it, so it
//! runs from −½ to +½ of `M·6e-8` ≈ ±4e-6 and averages to zero over a segment (the range-FFT
//! phase is a weighted mean); per-step f32 rounding of z, a random walk ≈ √(2M)·6e-8 ≈ 1e-6.
//! Test bound: `|fast − reference| ≤ 1e-5·Σ A` per sample (measured 2.1e-6). Slow time: the
//! 1 mm/s velocity test (tests/velocity.rs) recovers the truth to 1.85e-5, the physical `S·τ/f_eff`
//! = 1.89e-5 of the phase rate, so the kernel adds < 1e-6 relative.
//!
//! **Phase noise** `e^{jτω_n}` multiplies each lane's phasor before it is summed, by its
//! second-order expansion `1 − ½r² + j·r`, `r = τ·ω_n` (f32, ω_n transposed into the lane layout
//! once per chirp) — exact to `|r|³/6` per echo (≈ 1e-7 at 3 m and 6e-6 at 10 m for the default
//! PSD at 1σ; far below the thermal noise that always comes with phase noise in realistic
//! settings). τ per lane is taken at the lane's first sample.
//!
//! Validity: the magnitude bump β²M³/24 stays below 1e-6 for path rates up to ≈ 15 m/s (β ∝ rate);
//! faster paths lose accuracy as (rate/15 m/s)².

use crate::synth::{ChirpTiming, Prepared};
use egoradar_radar::SPEED_OF_LIGHT_M_S;
use num_complex::Complex64;
use std::f64::consts::PI;
use wide::f32x8;

/// Lanes of the recurrence.
pub(crate) const LANES: usize = 16;

/// Segments per RX row: each lane runs `⌈n_tot/SEGMENTS⌉` steps; the remaining lanes take
/// further (echo, TX) jobs in the same pass.
pub(crate) const SEGMENTS: usize = 2;

type Lane = [f32; LANES];

/// Groups of eight lanes (two SSE2 vectors, one AVX vector when built for it).
const G: usize = LANES / 8;

/// The 16 lanes as explicit 8-wide vectors (LLVM does not vectorise the scalar form well).
type V = [f32x8; G];

#[inline(always)]
fn load(l: &Lane) -> V {
    std::array::from_fn(|g| {
        let mut a = [0.0f32; 8];
        a.copy_from_slice(&l[8 * g..8 * g + 8]);
        f32x8::new(a)
    })
}

/// Per-thread buffers of the fast kernel.
#[derive(Default)]
pub(crate) struct Scratch {
    /// Accumulators, `M` rows each: Σ.re, Σ.im.
    acc: [Vec<V>; 2],
    /// LO frequency noise ω (rad/s) at each lane's sample, `M` rows (phase noise only).
    omega: Vec<V>,
}

/// Round to nearest (ties to even) for |x| < 2^51 by the 1.5·2^52 trick: without SSE4.1
/// `f64::round` is a libm call, 5 % of a frame's time.
#[inline(always)]
pub(crate) fn round_ne(x: f64) -> f64 {
    const MAGIC: f64 = 6_755_399_441_055_744.0;
    (x + MAGIC) - MAGIC
}

/// `(cos 2πx, sin 2πx)` for |x| < 2^50 cycles, to ≈ 1e-16, branch-free (vectorisable):
/// reduction mod 1 and to a quadrant `q ∈ {−2, …, 2}`, Taylor series of degree 16/15 on
/// |a| ≤ π/4 (remainder < 5e-17), then rotation by `q` quarter turns with the exact
/// `cos(qπ/2) = 1 − |q|`, `sin(qπ/2) = q·(2 − |q|)` (valid for q ∈ {−2, …, 2}).
#[inline(always)]
pub(crate) fn cis_cycles(x: f64) -> (f64, f64) {
    let r = x - round_ne(x);
    let q = round_ne(4.0 * r);
    let a = 2.0 * PI * (r - 0.25 * q);
    let a2 = a * a;
    let s = a
        * (1.0
            + a2 * (-1.0 / 6.0
                + a2 * (1.0 / 120.0
                    + a2 * (-1.0 / 5040.0
                        + a2 * (1.0 / 362_880.0
                            + a2 * (-1.0 / 39_916_800.0
                                + a2 * (1.0 / 6_227_020_800.0
                                    + a2 * (-1.0 / 1_307_674_368_000.0))))))));
    let c = 1.0
        + a2 * (-0.5
            + a2 * (1.0 / 24.0
                + a2 * (-1.0 / 720.0
                    + a2 * (1.0 / 40_320.0
                        + a2 * (-1.0 / 3_628_800.0
                            + a2 * (1.0 / 479_001_600.0
                                + a2 * (-1.0 / 87_178_291_200.0
                                    + a2 * (1.0 / 20_922_789_888_000.0))))))));
    let qa = q.abs();
    let cq = 1.0 - qa;
    let sq = q * (2.0 - qa);
    (c * cq - s * sq, c * sq + s * cq)
}

/// Coefficients `C0..C4` (cycles per sample^k) of `θ(n)` for one path and chirp.
#[inline]
fn phase_poly(t: &ChirpTiming, l0: f64, l1: f64, l2: f64) -> [f64; 5] {
    let (f0, s) = (t.f0_hz, t.slope_hz_per_s);
    let a = l0 / SPEED_OF_LIGHT_M_S;
    let b = l1 / SPEED_OF_LIGHT_M_S;
    let d = 0.5 * l2 / SPEED_OF_LIGHT_M_S;
    let c0 = f0 * a - 0.5 * s * a * a;
    let c1 = f0 * b + s * a - s * a * b;
    let c2 = f0 * d + s * b - 0.5 * s * (b * b + 2.0 * a * d);
    let c3 = s * d - s * b * d;
    let c4 = -0.5 * s * d * d;
    let u = t.u0_s;
    let ts = t.ts_s;
    let th0 = c0 + u * (c1 + u * (c2 + u * (c3 + u * c4)));
    let th1 = c1 + u * (2.0 * c2 + u * (3.0 * c3 + u * 4.0 * c4));
    let th2 = c2 + u * (3.0 * c3 + u * 6.0 * c4);
    let th3 = c3 + u * 4.0 * c4;
    [
        th0,
        th1 * ts,
        th2 * ts * ts,
        th3 * ts * ts * ts,
        c4 * ts * ts * ts * ts,
    ]
}

/// Lane state of one (echo, TX).
struct Lanes {
    zr: Lane,
    zi: Lane,
    wr: Lane,
    wi: Lane,
    /// `x_m = β·(m − c)` (rad), advanced by `b` per step.
    x: Lane,
    b: Lane,
    tau: Lane,
}

impl Lanes {
    fn zero() -> Self {
        Lanes {
            zr: [0.0; LANES],
            zi: [0.0; LANES],
            wr: [1.0; LANES],
            wi: [0.0; LANES],
            x: [0.0; LANES],
            b: [0.0; LANES],
            tau: [0.0; LANES],
        }
    }
}

/// Same contract as [`crate::reference::accumulate`].
pub(crate) fn accumulate(
    t: &ChirpTiming,
    rx: &[usize],
    echoes: &[Prepared],
    omega: Option<&[f64]>,
    scratch: &mut Scratch,
    rows: &mut [Complex64],
) {
    let n_rx = rx.len();
    let n_tot = t.n_total();
    if n_rx == 0 || n_tot == 0 || echoes.is_empty() {
        return;
    }
    let seg = SEGMENTS.min(LANES / n_rx).max(1);
    let per_job = n_rx * seg;
    let jobs_per_pass = (LANES / per_job).max(1);
    let m_len = n_tot.div_ceil(seg);
    let pn = omega.is_some();
    for a in scratch.acc.iter_mut() {
        a.clear();
        a.resize(m_len, [f32x8::splat(0.0); G]);
    }
    if let Some(w) = omega {
        scratch.omega.clear();
        scratch.omega.extend((0..m_len).map(|m| {
            let mut row = [0.0f32; LANES];
            for (lane, v) in row.iter_mut().enumerate().take(jobs_per_pass * per_job) {
                let n = (lane % seg) * m_len + m;
                *v = if n < n_tot { w[n] as f32 } else { 0.0 };
            }
            load(&row)
        }));
    }
    let centre = 0.5 * (m_len as f64 - 1.0);
    // Lane = (job slot, RX slot, segment), segment fastest.
    let mut n0 = [0.0f64; LANES];
    for (lane, v) in n0.iter_mut().enumerate().take(jobs_per_pass * per_job) {
        *v = ((lane % seg) * m_len) as f64;
    }
    let mut st = Lanes::zero();
    let mut cc = [[0.0f64; LANES]; 5];
    let mut tau = [0.0f64; LANES];
    let mut phase_l = [0.0f64; LANES];
    let mut jobs = echoes
        .iter()
        .flat_map(|e| t.tx.iter().map(move |&tx| (e, tx)))
        .peekable();
    while jobs.peek().is_some() {
        // Lanes without a job this pass keep amplitude 0.
        let mut amp_l = [0.0f64; LANES];
        for j in 0..jobs_per_pass {
            let Some((e, tx)) = jobs.next() else { break };
            for (slot, &r) in rx.iter().enumerate() {
                let p = e.path[tx][r];
                let c = phase_poly(t, p.length_m, p.rate_m_s, p.accel_m_s2);
                let first = j * per_job + slot * seg;
                for lane in first..first + seg {
                    for k in 0..5 {
                        cc[k][lane] = c[k];
                    }
                    amp_l[lane] = e.amp_counts;
                    phase_l[lane] = e.phase_rad;
                    if pn {
                        tau[lane] = p.at(t.u0_s + n0[lane] * t.ts_s) / SPEED_OF_LIGHT_M_S;
                    }
                }
            }
        }
        setup_lanes(&cc, &n0, &amp_l, &phase_l, centre, &mut st);
        if pn {
            for (t1, &tv) in st.tau.iter_mut().zip(&tau) {
                *t1 = tv as f32;
            }
            run_pn(&st, &mut scratch.acc, &scratch.omega, m_len);
        } else {
            run(&st, &mut scratch.acc, m_len);
        }
    }
    // Transpose the lanes back into rows, summing the job slots.
    let acc = &scratch.acc;
    let get = |q: usize, m: usize, lane: usize| acc[q][m][lane / 8].as_array()[lane % 8] as f64;
    for slot in 0..n_rx {
        let row = &mut rows[slot * n_tot..(slot + 1) * n_tot];
        for s in 0..seg {
            let start = s * m_len;
            for m in 0..m_len.min(n_tot.saturating_sub(start)) {
                let mut v = Complex64::new(0.0, 0.0);
                for j in 0..jobs_per_pass {
                    let lane = j * per_job + slot * seg + s;
                    v += Complex64::new(get(0, m, lane), get(1, m, lane));
                }
                row[start + m] += v;
            }
        }
    }
}

/// Anchors of all lanes from their f64 phase polynomials (independent lanes: the compiler
/// interleaves or vectorises them). See the module docs for `z`, `w`, `x`, `β`.
#[inline(never)]
fn setup_lanes(
    cc: &[[f64; LANES]; 5],
    n0: &[f64; LANES],
    amp: &[f64; LANES],
    phase_rad: &[f64; LANES],
    centre: f64,
    st: &mut Lanes,
) {
    const INV_2PI: f64 = 1.0 / (2.0 * PI);
    for k in 0..LANES {
        let n = n0[k];
        let (c0, c1, c2, c3, c4) = (cc[0][k], cc[1][k], cc[2][k], cc[3][k], cc[4][k]);
        let th = c0 + n * (c1 + n * (c2 + n * (c3 + n * c4)));
        let nsq = n * n;
        let alpha = c1
            + c2 * (2.0 * n + 1.0)
            + c3 * (3.0 * nsq + 3.0 * n + 1.0)
            + c4 * (4.0 * nsq * n + 6.0 * nsq + 4.0 * n + 1.0);
        let beta_cyc = 2.0 * c2 + c3 * (6.0 * n + 6.0) + c4 * (12.0 * nsq + 24.0 * n + 14.0);
        let (wr, wi) = cis_cycles(alpha + beta_cyc * centre);
        let (wr32, wi32) = (wr as f32, wi as f32);
        // Rounding error of w: phase δ and magnitude ε per step; pre-shift the anchor by half
        // the segment's accumulated error.
        let delta = wi32 as f64 * wr - wr32 as f64 * wi;
        let eps = wr32 as f64 * wr + wi32 as f64 * wi - 1.0;
        let (zr, zi) = cis_cycles(th + (phase_rad[k] - delta * centre) * INV_2PI);
        let a = amp[k] * (1.0 - eps * centre);
        let beta = 2.0 * PI * beta_cyc;
        st.zr[k] = (a * zr) as f32;
        st.zi[k] = (a * zi) as f32;
        st.wr[k] = wr32;
        st.wi[k] = wi32;
        st.x[k] = (-beta * centre) as f32;
        st.b[k] = beta as f32;
    }
}

/// `M` recurrence steps without phase noise: `Σ += z; y = z·w; z = y + j·x·y; x += β`.
#[inline(never)]
fn run(st: &Lanes, acc: &mut [Vec<V>; 2], m_len: usize) {
    let [a0r, a0i] = acc;
    let (mut zr, mut zi, mut x) = (load(&st.zr), load(&st.zi), load(&st.x));
    let (wr, wi, b) = (load(&st.wr), load(&st.wi), load(&st.b));
    for (sr, si) in a0r[..m_len].iter_mut().zip(a0i[..m_len].iter_mut()) {
        for g in 0..G {
            sr[g] += zr[g];
            si[g] += zi[g];
            let yr = zr[g] * wr[g] - zi[g] * wi[g];
            let yi = zr[g] * wi[g] + zi[g] * wr[g];
            zr[g] = yr - x[g] * yi;
            zi[g] = yi + x[g] * yr;
            x[g] += b[g];
        }
    }
}

/// As [`run`] with phase noise: `Σ += z·(1 − ½r² + j·r)`, `r = τ·ω` (second-order expansion of
/// `e^{jτω}`).
#[inline(never)]
fn run_pn(st: &Lanes, acc: &mut [Vec<V>; 2], omega: &[V], m_len: usize) {
    let [a0r, a0i] = acc;
    let (mut zr, mut zi, mut x) = (load(&st.zr), load(&st.zi), load(&st.x));
    let (wr, wi, b, tau) = (load(&st.wr), load(&st.wi), load(&st.b), load(&st.tau));
    let half = f32x8::splat(0.5);
    let rows = a0r[..m_len]
        .iter_mut()
        .zip(a0i[..m_len].iter_mut())
        .zip(omega[..m_len].iter());
    for ((sr, si), om) in rows {
        for g in 0..G {
            let r = tau[g] * om[g];
            let q = half * r * r;
            sr[g] += zr[g] - q * zr[g] - r * zi[g];
            si[g] += zi[g] - q * zi[g] + r * zr[g];
            let yr = zr[g] * wr[g] - zi[g] * wi[g];
            let yi = zr[g] * wi[g] + zi[g] * wr[g];
            zr[g] = yr - x[g] * yi;
            zi[g] = yi + x[g] * yr;
            x[g] += b[g];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cis_cycles_matches_std() {
        let mut worst = 0.0f64;
        for i in -20_000..20_000 {
            let x = i as f64 * 0.000_731_3 + 1234.0;
            let (c, s) = cis_cycles(x);
            let frac = x - x.round();
            let (ss, cs) = (2.0 * PI * frac).sin_cos();
            worst = worst.max((c - cs).abs()).max((s - ss).abs());
        }
        assert!(worst < 1e-15, "{worst}");
    }
}
