//! One frame through the shared front end and every method, as every consumer runs it: the
//! bench (`bench::run::run_world`), `egoradar estimate` and the Python package's `estimate`.
//!
//! Per frame: the front end once (its product shared by the methods that use it); the
//! [`FrameInput`] with the frame's time, the heading prior and the IMU samples a capture holds
//! once the frame is done ([`crate::methods::imu::imu_up_to_frame_end`]); then every method in
//! order, each carrying its own state from frame to frame. A front end that fails on a frame
//! does not skip the methods: each one is still called (one that needs detections then runs the
//! front end itself and meets the same reason; the IMU keeps integrating).

use crate::estimate::{Estimate, FrameInput, MotionPrior, NoEstimate, SpeedEstimator};
use crate::frontend::{FrontEnd, FrontEndConfig, FrontEndProduct};
use egoradar_radar::{AdcFrame, ImuSample, RadarConfig};
use std::time::Instant;

/// The front end and the methods of a run, with their state.
pub struct FramePipeline {
    front: FrontEnd,
    methods: Vec<Box<dyn SpeedEstimator>>,
}

/// One method's outcome on one frame.
#[derive(Debug, Clone)]
pub struct MethodOutcome {
    /// The method's registry name.
    pub method: &'static str,
    /// Its estimate, or why there is none.
    pub result: Result<Estimate, NoEstimate>,
    /// The heading prior this method used (rad): the frame's, unless the method ignores
    /// priors ([`SpeedEstimator::uses_motion_prior`]); the model of its estimate's bound.
    pub heading_prior_rad: Option<f64>,
    /// Wall time of the method's own estimate (s); not a result (it differs run to run).
    pub latency_s: f64,
}

/// One frame's outcome.
#[derive(Debug, Clone)]
pub struct FrameOutcome {
    /// The frame's time (s, [`crate::frame_mid_time_s`]).
    pub t_s: f64,
    /// The heading prior the methods were given (rad).
    pub heading_prior_rad: Option<f64>,
    /// The shared front end's product, or why it has none.
    pub product: Result<FrontEndProduct, NoEstimate>,
    /// Wall time of the shared front end (s).
    pub front_s: f64,
    /// Every method's outcome, in the pipeline's order.
    pub methods: Vec<MethodOutcome>,
}

impl FramePipeline {
    /// A pipeline for `cfg`'s frames: the front end with `front` settings, then `methods`.
    pub fn new(
        cfg: &RadarConfig,
        front: FrontEndConfig,
        methods: Vec<Box<dyn SpeedEstimator>>,
    ) -> Result<Self, NoEstimate> {
        Ok(FramePipeline {
            front: FrontEnd::new(cfg, front)?,
            methods,
        })
    }

    /// The methods' names, in order.
    pub fn method_names(&self) -> Vec<&'static str> {
        self.methods.iter().map(|m| m.name()).collect()
    }

    /// Run `frame` (of `cfg`) through the front end and every method; `imu` is the whole
    /// capture's IMU record (each frame sees the samples up to its last chirp).
    pub fn run(
        &mut self,
        frame: &AdcFrame,
        cfg: &RadarConfig,
        imu: &[ImuSample],
        prior: Option<MotionPrior>,
    ) -> FrameOutcome {
        let heading_prior_rad = prior.map(|p| p.angle_rad());
        let t_front = Instant::now();
        let product = self.front.process(frame);
        let front_s = t_front.elapsed().as_secs_f64();
        let mut input = FrameInput::new(frame, cfg)
            .with_motion_prior(prior)
            .with_imu(crate::methods::imu::imu_up_to_frame_end(
                cfg,
                frame.index,
                imu,
            ));
        input.front = product.as_ref().ok();
        let methods = self
            .methods
            .iter_mut()
            .map(|m| {
                let t = Instant::now();
                let result = m.estimate(&input);
                MethodOutcome {
                    method: m.name(),
                    result,
                    heading_prior_rad: heading_prior_rad.filter(|_| m.uses_motion_prior()),
                    latency_s: t.elapsed().as_secs_f64(),
                }
            })
            .collect();
        FrameOutcome {
            t_s: input.t_s,
            heading_prior_rad,
            product,
            front_s,
            methods,
        }
    }
}
