//! The point cloud of `scenes/example_office.toml` in the lab world against the ideal one
//! (issue #12): the cell-averaging detector's (`ca`) detections per frame, uncapped and at the front
//! end's default cap, and their spread in range and azimuth. Printed for docs/REALISM.md;
//! asserted: the lab world shows its clutter — the range–Doppler map's typical cell holds more
//! power, and detections reach ranges the ideal world has no scatterer at.

use egoradar_estimator::{CfarParams, FrontEnd, FrontEndConfig};
use egoradar_radar::AdcFrame;
use egoradar_scene::{RealismProfile, Scene};
use egoradar_signal::Synthesizer;

struct Cloud {
    /// Detections per frame, uncapped.
    counts: Vec<usize>,
    /// Detections per frame at the default cap.
    capped: Vec<usize>,
    /// (min, max) range of all detections (m).
    range_m: (f64, f64),
    /// (min, max) azimuth (deg).
    azimuth_deg: (f64, f64),
    /// Median over frames of the range–Doppler map's median cell power.
    rd_median: f64,
}

/// The cloud with the cell-averaging detector along both axes (`--cfar ca`).
fn cloud(profile: RealismProfile, frames: u64) -> Cloud {
    cloud_with(profile, frames, CfarParams::named("ca").unwrap())
}

fn cloud_with(profile: RealismProfile, frames: u64, cfar: CfarParams) -> Cloud {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenes/example_office.toml"
    );
    let mut scene = Scene::from_file(path).unwrap();
    scene.set_realism_profile(profile).unwrap();
    let world = scene.build().unwrap();
    let cfg = world.radar_config().clone();
    let synth = Synthesizer::new(&cfg, &scene.signal_settings()).unwrap();
    let capped = FrontEndConfig {
        cfar,
        ..FrontEndConfig::default()
    };
    let uncapped = FrontEndConfig {
        max_points: 100_000,
        ..capped.clone()
    };
    let mut fe = FrontEnd::new(&cfg, uncapped).unwrap();
    let mut fe_capped = FrontEnd::new(&cfg, capped).unwrap();
    let mut out = AdcFrame::zeros(0, synth.shape());
    let mut c = Cloud {
        counts: Vec::new(),
        capped: Vec::new(),
        range_m: (f64::INFINITY, 0.0),
        azimuth_deg: (f64::INFINITY, f64::NEG_INFINITY),
        rd_median: 0.0,
    };
    let mut medians = Vec::new();
    // Frames 10.. (the person and the car have come into view).
    for f in 10..10 + frames {
        synth
            .synthesize_frame(f, &world, scene.spec.seed, &mut out)
            .unwrap();
        let p = fe.process(&out).unwrap();
        c.counts.push(p.points.len());
        c.capped.push(fe_capped.process(&out).unwrap().points.len());
        for q in &p.points {
            c.range_m = (c.range_m.0.min(q.range_m), c.range_m.1.max(q.range_m));
            let a = q.azimuth_rad.to_degrees();
            c.azimuth_deg = (c.azimuth_deg.0.min(a), c.azimuth_deg.1.max(a));
        }
        let mut rd = p.rd_power.clone();
        rd.sort_by(f32::total_cmp);
        medians.push(rd[rd.len() / 2] as f64);
    }
    medians.sort_by(f64::total_cmp);
    c.rd_median = medians[medians.len() / 2];
    c
}

#[test]
fn the_lab_office_shows_its_clutter() {
    let ideal = cloud(RealismProfile::Ideal, 3);
    let lab = cloud(RealismProfile::Lab, 3);
    for (name, c) in [("ideal", &ideal), ("lab", &lab)] {
        eprintln!(
            "{name}: detections per frame {:?} (at the default cap of {}: {:?}), range {:.2}–{:.2} m, azimuth {:.0}…{:.0}°, median RD cell power {:.3e}",
            c.counts,
            FrontEndConfig::default().max_points,
            c.capped,
            c.range_m.0,
            c.range_m.1,
            c.azimuth_deg.0,
            c.azimuth_deg.1,
            c.rd_median
        );
    }
    // The clutter carpet doubles the range–Doppler map's typical cell (measured 2.0×) and the
    // detections reach ranges where the ideal world has no scatterer (floor and wall
    // samples); the count of detections per frame does not grow (measured 5–6 against 4–7):
    // the CA range window at a static point's Doppler holds the other static scatterers, which
    // mask each other (docs/REALISM.md, "The point cloud"; the next test).
    assert!(
        lab.rd_median > 1.5 * ideal.rd_median,
        "{} vs {}",
        lab.rd_median,
        ideal.rd_median
    );
    assert!(
        lab.range_m.0 < ideal.range_m.0 - 0.5 || lab.range_m.1 > ideal.range_m.1 + 0.5,
        "lab {:?} vs ideal {:?}",
        lab.range_m,
        ideal.range_m
    );
}

/// `--cfar doppler` (the default: the range bin's noise floor instead of a range window) on the same frames:
/// the lab office's static scatterers are detected instead of masking each other — measured
/// 38–43 per frame uncapped (41–45 before the range-sidelobe test of Stop 21) against `ca`'s 6, 16–20 in the ideal world. A real
/// IWR1843 indoors shows tens of points (TI's out-of-box demo caps its output at 100; a user
/// reports 64 with two people in a room, TI E2E 1114543; docs/REALISM.md).
#[test]
fn the_noise_floor_detector_sees_the_lab_office_s_static_world() {
    let doppler = CfarParams::named("doppler").unwrap();
    let ca = cloud(RealismProfile::Lab, 3);
    let lab = cloud_with(RealismProfile::Lab, 3, doppler);
    let ideal = cloud_with(RealismProfile::Ideal, 3, doppler);
    for (name, c) in [("lab, doppler", &lab), ("ideal, doppler", &ideal)] {
        eprintln!(
            "{name}: detections per frame {:?} (capped {:?}), range {:.2}–{:.2} m, azimuth {:.0}…{:.0}°",
            c.counts, c.capped, c.range_m.0, c.range_m.1, c.azimuth_deg.0, c.azimuth_deg.1
        );
    }
    for f in 0..3 {
        assert!(lab.counts[f] >= 30, "{:?}", lab.counts);
        assert!(
            lab.counts[f] >= 3 * ca.counts[f],
            "{:?} vs CA {:?}",
            lab.counts,
            ca.counts
        );
        assert!(
            lab.counts[f] > ideal.counts[f],
            "{:?} vs ideal {:?}",
            lab.counts,
            ideal.counts
        );
        assert_eq!(lab.capped[f], FrontEndConfig::default().max_points);
    }
}
