//! The start of a capture among movers, in the lab world (issue #13: no "ok" estimate off by
//! more than 1 m/s). Before the temporal segmentation's window can confirm anything, one frame
//! of `stress_movers_outnumber` (one corner, two cars, two people) held two groups of points
//! with the same support that shared a point: the one with an extra inlier — a chance
//! agreement of movers' points — won, and `doppler-argmax` returned 2.09 m/s against
//! 0.25 m/s as "ok" — before the window spans 0.25 s, when the confirmation counts in the score
//! but does not yet decide the static set. Such a tie is now `Ambiguous` (docs/PHYSICS.md §5,
//! score). The tie arose with the cell-averaging detector (`--cfar ca`, the default then),
//! which saw the frame's few points; the default detector sees more of the corner's and the
//! movers' points, and its rows are held to the same bound (10 σ, at least 0.1 m/s).

use egoradar_bench::{RunOptions, embedded_suite, run_scene};
use egoradar_estimator::{CfarParams, FrontEndConfig, NoEstimate};
use egoradar_scene::RealismProfile;

/// The first four frames of the lab world's `stress_movers_outnumber` with `cfar`.
fn first_frames(cfar: CfarParams) -> Vec<egoradar_bench::ResultRow> {
    let mut entry = embedded_suite()
        .into_iter()
        .find(|e| e.name == "stress_movers_outnumber")
        .expect("the embedded suite holds stress_movers_outnumber");
    entry.realism = Some(RealismProfile::Lab);
    let methods = ["doppler-argmax", "doppler-interp", "radartrack"];
    let opts = RunOptions {
        methods: methods.iter().map(|m| m.to_string()).collect(),
        // The window spans 0.25 s from the fourth frame on (10 frames/s).
        max_frames: Some(4),
        front_end: FrontEndConfig {
            cfar,
            ..FrontEndConfig::default()
        },
        ..Default::default()
    };
    let run = run_scene(&entry, &opts, &|_| {}).unwrap();
    assert_eq!(run.rows.len(), 4 * methods.len());
    run.rows
}

#[test]
fn a_tie_between_overlapping_groups_before_any_confirmation_is_ambiguous_not_guessed() {
    let rows = first_frames(CfarParams::named("ca").unwrap());
    let default_rows = first_frames(CfarParams::default());
    for r in rows.iter().chain(&default_rows) {
        eprintln!(
            "frame {} {:15} {:?} {}",
            r.frame, r.method, r.speed_m_s, r.status
        );
        if let Some(err) = r.estimand_abs_error_m_s() {
            assert!(
                err <= 10.0 * r.sigma_speed_m_s.unwrap_or(0.0).max(0.01),
                "frame {} {}: {:?} m/s, {err:.3} m/s off",
                r.frame,
                r.method,
                r.speed_m_s
            );
        }
    }
    let ambiguous = NoEstimate::Ambiguous {
        groups: 2,
        scores: [0, 0],
        shared: 0,
        speeds_m_s: [0.0; 2],
        headings_deg: [0.0; 2],
    }
    .to_string();
    let prefix = &ambiguous[..ambiguous.find(':').unwrap()];
    let frame2 = rows
        .iter()
        .find(|r| r.frame == 2 && r.method == "doppler-argmax")
        .unwrap();
    assert!(
        frame2.status.as_str().starts_with(prefix) && frame2.status.as_str().contains("shared"),
        "{}",
        frame2.status
    );
}
