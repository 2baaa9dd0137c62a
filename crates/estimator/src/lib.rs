//! Ego-speed estimation from one IWR1843 frame: a DSP front end (range/Doppler FFTs, TDM-MIMO
//! compensation, CFAR, angles, point cloud) and speed estimators behind one trait.
//!
//! Architecture invariant: this crate sees only an `AdcFrame`, its `RadarConfig`, the frame's
//! time and optional IMU samples — exactly what a real capture gives. Nothing reads truth.
//!
//! Every velocity formula uses λ_eff = c/f_eff at the centre of the sampled sweep
//! (`RadarConfig::effective_wavelength_m`), never the start-frequency wavelength.

pub mod crb;
mod estimate;
pub mod fit;
mod freq;
pub mod frontend;
pub mod methods;
mod pipeline;
mod quartic;
mod registry;
mod segment;
mod stats;
mod tangential;

pub use estimate::{
    BinPhase, Diagnostics, Estimate, FrameInput, Histogram, NoEstimate, PointLabel, SpeedEstimator,
    Velocity, frame_mid_time_s,
};
pub use frontend::{FrontEnd, FrontEndConfig, FrontEndProduct, Point};
pub use pipeline::{FrameOutcome, FramePipeline, MethodOutcome};
pub use registry::{
    METHOD_NAMES, MethodListError, UnknownMethod, make_estimator, parse_method_list,
};
