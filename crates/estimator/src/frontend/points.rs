//! From the range–Doppler map to the point cloud: CFAR cells, TDM fold test, angle, refined
//! radial velocity (Aboutanios–Mulgrew on the beamformed series), range interpolation, SNR.

use super::{FrontEnd, FrontEndProduct, Point, angle::estimate_angle, cfar};
use crate::freq::{TimedSample, aboutanios_mulgrew};
use num_complex::Complex64;
use std::f64::consts::PI;

/// Everything the point refinement computes for one cell.
pub struct Refined {
    /// Angle at the refined frequency.
    pub angle: super::AngleEstimate,
    /// Refined slow-time frequency (cycles per loop), within ±½.
    pub f_cycles: f64,
    /// TDM fold hypothesis.
    pub fold: i8,
    /// Per-chirp, per-channel SNR over the range bin's noise floor (linear).
    pub chirp_snr: f64,
}

impl FrontEndProduct {
    /// Refine a cell `(k, ds)`: angle with the best TDM fold hypothesis, A&M frequency of the
    /// beamformed series, angle again at that frequency, per-chirp SNR. `None` if no angle.
    pub fn refine_cell(&self, k: usize, ds: i32, fold_test: bool) -> Option<Refined> {
        let l_n = self.n_loops();
        let nv = self.n_virtual();
        let mut z = vec![Complex64::default(); nv];
        let f0 = ds as f64 / l_n as f64;
        // Fold hypotheses: an integer n cycles per loop leaves the loop-to-loop phase unchanged
        // but changes the intra-loop TDM phase 2π·n·Δt_c/T of later slots; the right n makes
        // the azimuth row coherent.
        let hyps: &[i8] = if fold_test && self.n_chirps > 1 {
            &[0, -1, 1]
        } else {
            &[0]
        };
        let mut best: Option<(i8, super::AngleEstimate)> = None;
        self.channel_phasors(k, f0, Some(&self.doppler_window), &mut z);
        let mut zh = z.clone();
        for &n in hyps {
            // Extra intra-loop phase of hypothesis n: e^{−j2π·n·Δt_c/T} on slot c.
            for c in 0..self.n_chirps {
                let d = self.timing.chirp_offset_s[c] / self.timing.loop_period_s;
                let rot = Complex64::from_polar(1.0, -2.0 * PI * n as f64 * d);
                for r in 0..self.n_rx {
                    zh[c * self.n_rx + r] = z[c * self.n_rx + r] * rot;
                }
            }
            if let Some(a) = estimate_angle(&zh, &self.layout) {
                let better = match &best {
                    None => true,
                    Some((_, b)) => a.coherence > b.coherence * 1.1 && a.coherence > 0.5,
                };
                if better {
                    best = Some((n, a));
                }
            }
        }
        let (fold, a0) = best?;
        // Beamform all single-TX channels, combine slots at f0's TDM phase, A&M about ds.
        let mut samples: Vec<TimedSample> = Vec::with_capacity(l_n * self.n_chirps);
        let (f_fine, angle) = {
            self.beamform_slots(k, a0.u_x, a0.u_z, &self.layout.all, &mut samples);
            let y = self.combine_slots(&samples, f0 + fold as f64);
            let f1 = aboutanios_mulgrew(&y, ds as f64, 2);
            let f1 = if (f1 - f0).abs() <= 1.0 / l_n as f64 {
                f1
            } else {
                f0
            };
            self.channel_phasors(k, f1 + fold as f64, None, &mut z);
            (f1, estimate_angle(&z, &self.layout).unwrap_or(a0))
        };
        // Per-chirp SNR over the range bin's noise floor (`docs/CRB.md` eq. 2), never a fit
        // residual (which saturates at range migration): the beamformed series of all M
        // single-TX channels carries M·a per loop (a: one channel's complex amplitude per chirp
        // after the range FFT) plus noise of power M·σ² per loop, σ² = `profile_noise[k]`;
        // |DTFT/L|² = M²|a|² + M·σ²/L, so |a|² = (|amp|² − M·σ²/L)/M².
        self.beamform_slots(k, angle.u_x, angle.u_z, &self.layout.all, &mut samples);
        let y = self.combine_slots(&samples, f_fine + fold as f64);
        let amp = crate::freq::dtft(&y, f_fine) / l_n as f64;
        let m = self.layout.all.len().max(1) as f64;
        let sigma2 = (self.profile_noise[k] as f64).max(f64::MIN_POSITIVE);
        let a2 = ((amp.norm_sqr() - m * sigma2 / l_n as f64) / (m * m)).max(0.0);
        let chirp_snr = (a2 / sigma2).min(1e40);
        Some(Refined {
            angle,
            f_cycles: f_fine,
            fold,
            chirp_snr,
        })
    }
}

impl FrontEndProduct {
    /// Sum per-slot samples (from [`FrontEndProduct::beamform_slots`]) of each loop after
    /// removing the intra-loop Doppler phase `2π·f·Δt_c/T` of slot offsets at frequency `f`
    /// (cycles/loop): one series at slot 0's times.
    pub fn combine_slots(&self, s: &[TimedSample], f: f64) -> Vec<Complex64> {
        let (p, l_n) = (self, self.n_loops());
        let mut y = vec![Complex64::default(); l_n];
        let t0 = p.timing.centred_time_s(0, 0);
        for (i, smp) in s.iter().enumerate() {
            let l = i % l_n;
            let slot_dt = smp.t_s - (t0 + l as f64 * p.timing.loop_period_s);
            let comp = Complex64::from_polar(1.0, -2.0 * PI * f * slot_dt / p.timing.loop_period_s);
            y[l] += smp.y * comp;
        }
        y
    }
}

impl FrontEnd {
    /// CFAR on the map, then refine each cell into a [`Point`].
    pub(super) fn detect_points(&mut self, out: &mut FrontEndProduct) {
        let l_n = self.shape.loops;
        self.cells.clear();
        cfar::detect(
            &out.rd_power,
            self.n_bins,
            l_n,
            self.bin_range.0,
            self.bin_range.1,
            &self.settings.cfar,
            Some(&out.noise_floor),
            Some(&self.range_sidelobes),
            &mut self.cfar_scratch,
            &mut self.cells,
        );
        let rd = &out.rd_power;
        self.cells
            .sort_by(|a, b| rd[b.0 * l_n + b.1].total_cmp(&rd[a.0 * l_n + a.1]));
        self.cells.truncate(self.settings.max_points);
        out.points.clear();
        for &(k, d) in &self.cells {
            let ds = out.signed_doppler(d);
            let Some(r) = out.refine_cell(k, ds, self.settings.fold_test) else {
                continue;
            };
            let mag = |kk: usize| (out.rd_power[kk * l_n + d] as f64).sqrt();
            let delta = if k >= 1 && k + 1 < self.n_bins {
                self.settings
                    .range_window
                    .interpolate_peak(mag(k - 1), mag(k), mag(k + 1))
            } else {
                0.0
            };
            let noise = (out.noise_floor[k] as f64).max(f64::MIN_POSITIVE);
            let snr = (out.rd_power[k * l_n + d] as f64 / noise - 1.0).max(1e-30);
            out.points.push(Point {
                range_bin: k,
                doppler_bin: ds,
                range_m: (k as f64 + delta) * out.timing.range_bin_m,
                azimuth_rad: r.angle.azimuth_rad,
                elevation_rad: r.angle.elevation_rad,
                radial_velocity_m_s: out.timing.velocity_of_cycles(r.f_cycles),
                snr_db: (10.0 * snr.log10()).min(400.0),
                chirp_snr_db: (10.0 * r.chirp_snr.max(1e-30).log10()).min(400.0),
                doppler_fold: r.fold,
                coherence: r.angle.coherence,
            });
        }
    }
}
