//! Rerun recordings of a run: the true world, the radar's view and every estimate on the
//! `frame` and `sim_time` timelines.
//!
//! Architecture invariant: this is the only crate that imports rerun. Its input is the plain
//! data of [`model`]; the CLI converts scene and estimator types into it, so recording stays an
//! optional side path that costs nothing when no [`Recorder`] is created.
//!
//! ```no_run
//! # fn main() -> Result<(), egoradar_viz::VizError> {
//! use egoradar_viz::{Recorder, model::*};
//! let mut rec = Recorder::create(std::path::Path::new("run.rrd"), "egoradar")?;
//! rec.log_static_world(&WorldStatic::default())?;
//! let world = WorldFrame { platform: Pose::IDENTITY, radar: Pose::IDENTITY,
//!                          scatterers: vec![], rays: vec![] };
//! rec.log_frame(0, 0.05, &world, None, &SeriesView::default())?;
//! rec.finish()?; // footer written (dropping the recorder does the same)
//! # Ok(()) }
//! ```
#![warn(unreachable_pub, unnameable_types)]

mod convert;
mod error;
mod frame_log;
mod layout;
pub mod model;
pub mod paths;
mod recorder;
mod rr;
mod validate;

pub use convert::{
    DYNAMIC_RGB, Quantised, STATIC_RGB, UNLABELED_RGB, bounce_rgb, decimate_path, label_rgb,
    quantise_db, radar_xyz,
};
pub use error::VizError;
pub use recorder::{FRAME_TIMELINE, Recorder, RecorderOptions, SIM_TIME_TIMELINE};
