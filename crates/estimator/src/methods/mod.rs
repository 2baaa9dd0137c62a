//! The speed estimators behind [`crate::SpeedEstimator`], and what they share.

pub(crate) mod doppler;
pub(crate) mod doppler_lsq;
pub(crate) mod imu;
pub(crate) mod kellner;
pub(crate) mod phase_track;
pub(crate) mod radar_inertial;
pub(crate) mod radartrack;

use crate::estimate::{FrameInput, MotionPrior, NoEstimate};
use crate::frontend::{FrontEnd, FrontEndConfig, FrontEndProduct};

/// How a method labels its points static or dynamic.
#[derive(Debug, Clone)]
pub(crate) enum Segmenter {
    /// The temporal segmentation ([`crate::temporal`]), the default.
    Temporal(Box<crate::temporal::TemporalSegmenter>),
    /// The single-frame segmentation of the paper ([`crate::segment::segment`]).
    SingleFrame,
}

impl Default for Segmenter {
    fn default() -> Self {
        Segmenter::Temporal(Box::default())
    }
}

impl Segmenter {
    /// Segment the frame at `t_s` whose front-end product is `front`.
    pub(crate) fn segment(
        &mut self,
        front: &FrontEndProduct,
        t_s: f64,
        prior: Option<MotionPrior>,
        params: &crate::segment::SegmentParams,
    ) -> Result<crate::segment::Segmentation, NoEstimate> {
        match self {
            Segmenter::Temporal(t) => t.segment(front, t_s, prior, params),
            Segmenter::SingleFrame => crate::segment::segment(
                &front.points,
                &front.timing,
                prior.map(|p| p.angle_rad()),
                params,
            ),
        }
    }
}

/// A method's own front end, used when the caller shares none.
#[derive(Debug, Default)]
pub(crate) struct FrontEndCache {
    settings: FrontEndConfig,
    fe: Option<FrontEnd>,
    product: Option<FrontEndProduct>,
}

impl FrontEndCache {
    /// A cache that will plan a front end with these settings on first use.
    pub(crate) fn new(settings: FrontEndConfig) -> Self {
        FrontEndCache {
            settings,
            fe: None,
            product: None,
        }
    }

    /// The shared product of the input, or this cache's own run of the front end on it.
    pub(crate) fn product<'b>(
        &'b mut self,
        input: &FrameInput<'b>,
    ) -> Result<&'b FrontEndProduct, NoEstimate> {
        if let Some(p) = input.front {
            return Ok(p);
        }
        let stale = match &self.fe {
            Some(fe) => fe.config() != input.cfg,
            None => true,
        };
        if stale {
            self.fe = Some(FrontEnd::new(input.cfg, self.settings.clone())?);
            self.product = None;
        }
        let fe = self.fe.as_mut().expect("planned above");
        let out = self.product.get_or_insert_with(|| fe.empty_product());
        fe.process_into(input.frame, out)?;
        Ok(out)
    }
}

/// Unit vector of heading α in the radar frame's x–y plane: `(sin α, cos α, 0)`.
pub(crate) fn heading_unit(alpha: f64) -> [f64; 3] {
    [alpha.sin(), alpha.cos(), 0.0]
}

/// Unit direction of a point: `(sin θ cos φ, cos θ cos φ, sin φ)`.
pub(crate) fn direction(az: f64, el: f64) -> [f64; 3] {
    [az.sin() * el.cos(), az.cos() * el.cos(), el.sin()]
}

/// (speed, heading) of a fitted velocity vector `v` (m/s, radar frame) under `model`, refused
/// past v_max (effective λ). Under a known heading α the fit's speed along it is
/// `s = v_x sin α + v_y cos α` (signed, resolved by [`resolve_signed`]); otherwise the speed is
/// `|v|` and the heading `atan2(v_x, v_y)` (from boresight toward +x).
pub(crate) fn speed_and_heading(
    v: [f64; 3],
    model: crate::crb::VelocityModel,
    prior: Option<MotionPrior>,
    timing: &crate::frontend::Timing,
) -> Result<(f64, f64), NoEstimate> {
    let (speed, heading) = match model {
        crate::crb::VelocityModel::KnownHeading(a) => {
            resolve_signed(v[0] * a.sin() + v[1] * a.cos(), a, prior, timing)?
        }
        _ => (
            (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt(),
            v[0].atan2(v[1]),
        ),
    };
    crate::fit::check_aliasing(speed, timing.max_velocity_m_s)?;
    Ok((speed, heading))
}

/// The estimate of an LS velocity fit: speed and heading by [`speed_and_heading`] (v_max and
/// the prior's sign checked there), the fit's velocity with its covariance, `n_static` points
/// and the segmentation's `labels`.
pub(crate) fn estimate_of_fit(
    fit: &crate::fit::VelocityFit,
    prior: Option<MotionPrior>,
    timing: &crate::frontend::Timing,
    n_static: usize,
    labels: Vec<crate::estimate::PointLabel>,
) -> Result<crate::estimate::Estimate, NoEstimate> {
    let (speed, heading) = speed_and_heading(fit.velocity_m_s, fit.model, prior, timing)?;
    let vel = fit.velocity();
    let sigma = vel.sigma_speed_m_s();
    check_precision(sigma, timing)?;
    Ok(crate::estimate::Estimate {
        speed_m_s: speed,
        sigma_speed_m_s: sigma,
        velocity: Some(vel),
        heading_rad: Some(heading),
        n_static,
        diagnostics: crate::estimate::Diagnostics {
            labels,
            chi2_per_dof: Some(fit.chi2_per_dof),
            ..Default::default()
        },
    })
}

/// The widest speed σ a frame fit may report, in Doppler bins `λ_eff/(2·L·T)` (the bin:
/// docs/PHYSICS.md §2): 3 bins, 0.145 m/s in the paper's configuration. A choice, not a
/// derived figure; its measured effect (docs/PHYSICS.md §5, *Precision*): in the
/// ideal world with the default detector it refuses the exactly determined `doppler-argmax`
/// pairs at σ 0.76–0.96 m/s that were 1.5 m/s off, while one bin refused accurate frames of a
/// stop-and-reverse run (σ 0.054–0.08 m/s, 18 mm/s MAE).
pub(crate) const MAX_SIGMA_BINS: f64 = 3.0;

/// A frame fit's speed σ (m/s) must not exceed [`MAX_SIGMA_BINS`] Doppler bins
/// ([`NoEstimate::TooUncertain`]). A σ that is not a number (no covariance) passes: the fit's
/// other tests decide.
pub(crate) fn check_precision(
    sigma_speed_m_s: f64,
    timing: &crate::frontend::Timing,
) -> Result<(), NoEstimate> {
    let limit = MAX_SIGMA_BINS * timing.velocity_bin_m_s;
    if sigma_speed_m_s > limit {
        return Err(NoEstimate::TooUncertain {
            sigma_m_s: sigma_speed_m_s,
            limit_m_s: limit,
        });
    }
    Ok(())
}

/// Turn a signed speed `s` along heading `alpha` into (speed ≥ 0, heading). A negative `s`
/// means motion along `alpha + π`; against a heading prior, more than one Doppler bin of it
/// contradicts the prior (typically a folded Doppler) and is refused — unless the prior is an
/// axis ([`MotionPrior::Axis`]), along which either sign is motion.
pub(crate) fn resolve_signed(
    s: f64,
    alpha: f64,
    prior: Option<MotionPrior>,
    timing: &crate::frontend::Timing,
) -> Result<(f64, f64), NoEstimate> {
    if !s.is_finite() || !alpha.is_finite() {
        return Err(NoEstimate::IllConditioned {
            cond: f64::INFINITY,
            limit: 0.0,
        });
    }
    if s >= 0.0 {
        return Ok((s, alpha));
    }
    if matches!(prior, Some(MotionPrior::Heading(_))) && -s > timing.velocity_bin_m_s {
        return Err(NoEstimate::AgainstHeadingPrior { speed_m_s: s });
    }
    Ok((-s, crate::segment::wrap_pi(alpha + std::f64::consts::PI)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn timing() -> crate::frontend::Timing {
        let cfg: egoradar_radar::RadarConfig =
            include_str!("../../../../scenes/radar/iwr1843_radartrack.cfg")
                .parse()
                .unwrap();
        crate::frontend::Timing::new(&cfg)
    }

    #[test]
    fn an_axis_prior_accepts_reversing_and_a_heading_prior_refuses_it() {
        let t = timing();
        let a = 0.3;
        // Forward along the prior: the same answer for both kinds.
        let (heading, axis) = (Some(MotionPrior::Heading(a)), Some(MotionPrior::Axis(a)));
        assert_eq!(resolve_signed(0.2, a, heading, &t), Ok((0.2, a)));
        assert_eq!(resolve_signed(0.2, a, axis, &t), Ok((0.2, a)));
        // Reversing at 0.3 m/s (several Doppler bins): against a heading it is refused, along
        // an axis it is motion at α + π.
        assert!(matches!(
            resolve_signed(-0.3, a, heading, &t),
            Err(NoEstimate::AgainstHeadingPrior { .. })
        ));
        let (s, h) = resolve_signed(-0.3, a, axis, &t).unwrap();
        assert_eq!(s, 0.3);
        assert!((h - (a - std::f64::consts::PI)).abs() < 1e-12, "{h}");
    }
}
