//! Ego-speed estimation from one IWR1843 frame: a DSP front end (range/Doppler FFTs, TDM-MIMO
//! compensation, CFAR, angles, point cloud) and speed estimators behind one trait.
//!
//! Architecture invariant: this crate sees only an `AdcFrame`, its `RadarConfig`, the frame's
//! time and optional IMU samples — exactly what a real capture gives. Nothing reads truth.
//!
//! Every velocity formula uses λ_eff = c/f_eff at the centre of the sampled sweep
//! (`RadarConfig::effective_wavelength_m`), never the start-frequency wavelength.

#![warn(unreachable_pub, unnameable_types)]

mod crb;
mod estimate;
mod fit;
mod freq;
mod frontend;
mod methods;
mod pipeline;
mod quartic;
mod registry;
mod segment;
mod stats;
mod tangential;
mod temporal;

pub use crb::{
    FrameCrb, PointSigma, VelocityModel, direction_cosine_crb, frame_crb, radial_velocity_crb_m_s,
    speed_crb_m_s,
};
pub use estimate::{
    BinPhase, Diagnostics, Estimate, FrameInput, Histogram, LosTrack, MotionPrior, NoEstimate,
    PointLabel, SpeedEstimator, Velocity, frame_mid_time_s,
};
pub use fit::{FitOptions, VelocityFit, fit_velocity};
pub use freq::TimedSample;
pub use frontend::{
    AngleEstimate, ArrayLayout, CfarKind, CfarParams, FrontEnd, FrontEndConfig, FrontEndProduct,
    Point, RangeTest, Refined, RowChannel, Timing, Window,
};
pub use methods::imu::{ImuInit, ImuIntegration};
pub use methods::radar_inertial::{RadarInertial, RadarInertialParams};
pub use pipeline::{FrameOutcome, FramePipeline, MethodOutcome};
pub use registry::{
    METHOD_NAMES, MethodListError, MethodSettings, RENAMED_METHODS, UnknownMethod, make_estimator,
    make_estimator_with, parse_method_list,
};
