//! `egoradar simulate SCENE --out DIR [--frames N] [--seed S]`: a DCA1000 capture directory
//! from a scene file.

use crate::fail::bad_input;
use anyhow::Context;
use clap::Args;
use egoradar_bench::{RunRecorder, write_capture};
use egoradar_estimator::{FrontEnd, FrontEndConfig};
use egoradar_scene::Scene;
use std::path::PathBuf;

/// Arguments of `simulate`.
#[derive(Args)]
pub struct SimulateArgs {
    /// The scene file (TOML).
    pub scene: PathBuf,
    /// Output directory (created; existing capture files in it are replaced).
    #[arg(long)]
    pub out: PathBuf,
    /// Frames to simulate (default: the scene's duration).
    #[arg(long)]
    pub frames: Option<u64>,
    /// Seed overriding the scene's.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Also write a rerun recording of the world and the radar's view (front end, no estimates).
    #[arg(long)]
    pub rerun: Option<PathBuf>,
    /// Realism profile replacing the scene's `[realism] profile`.
    #[arg(long, value_enum)]
    pub realism: Option<super::RealismArg>,
}

/// Run `simulate`.
pub fn run(a: SimulateArgs) -> anyhow::Result<()> {
    let mut scene = Scene::from_file(&a.scene)?;
    if let Some(r) = a.realism {
        scene.set_realism_profile(r.profile())?;
    }
    let seed = a.seed.unwrap_or(scene.spec.seed);
    let world = scene.build_with_seed(seed)?;
    // The one scene validation (`scene check` runs it too): no frame, or a path past v_max.
    scene.check_world(&world)?;
    let frames = scene
        .frames_to_run(&world, a.frames)
        .map_err(|e| bad_input(format!("--frames: {e}")))?;
    let bar = crate::progress::bar(frames, "simulate", "frames");
    let cfg = world.radar_config().clone();
    let mut recording = match &a.rerun {
        Some(p) => Some((
            RunRecorder::create(p, Some(&world)).map_err(bad_input)?,
            FrontEnd::new(&cfg, FrontEndConfig::default())
                .map_err(|e| anyhow::anyhow!("front end: {e}"))?,
        )),
        None => None,
    };
    let mut record_error: Option<String> = None;
    let meta = write_capture(&scene, &world, &a.out, frames, seed, &mut |frame, _| {
        bar.set_position(frame.index + 1);
        if let (Some((rec, front)), None) = (recording.as_mut(), &record_error) {
            let product = front.process(frame).ok();
            let t_s = egoradar_estimator::frame_mid_time_s(&cfg, frame.index);
            if let Err(e) =
                rec.log_frame(&cfg, frame.index, t_s, Some(&world), product.as_ref(), &[])
            {
                record_error = Some(e.to_string());
            }
        }
    })
    .with_context(|| format!("simulate {}", a.scene.display()))?;
    bar.finish_and_clear();
    if let Some(e) = record_error {
        // Dropped unfinished: the staged recording is removed (the capture is complete).
        drop(recording);
        anyhow::bail!("recording: {e}");
    }
    if let Some((rec, _)) = recording {
        rec.finish()?;
    }
    crate::note!(
        "wrote {} frames to {} ({} B/frame, {} clipped samples, strongest echo SNR {} per sample)",
        meta.frames,
        a.out.display(),
        meta.bytes_per_frame,
        meta.clipped_samples,
        meta.strongest_echo_snr_db
            .map_or("∞ (no thermal noise) or no echo".into(), |s| format!(
                "{:.1} dB",
                s[1]
            ))
    );
    Ok(())
}
