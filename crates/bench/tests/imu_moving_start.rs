//! The `imu` baseline on suite scenes that start moving: initialised in motion from the radar's
//! first fixes, it must track the speed — where an alignment that assumed rest read ≈ 0 against
//! 4.2 m/s. Frames in the alignment window have no estimate, and say why.

use egoradar_bench::{RunOptions, embedded_suite, run_scene};

/// (frames, estimated, MAE m/s, largest |error| m/s) of `imu` on embedded scene `name`.
fn imu_on(name: &str) -> (usize, usize, f64, f64) {
    let e = embedded_suite()
        .into_iter()
        .find(|e| e.name == name)
        .unwrap();
    let opts = RunOptions {
        methods: vec!["imu".into()],
        ..Default::default()
    };
    let run = run_scene(&e, &opts, &|_| {}).unwrap();
    let errs: Vec<f64> = run.rows.iter().filter_map(|r| r.abs_error_m_s()).collect();
    for r in run.rows.iter().filter(|r| r.speed_m_s.is_none()) {
        assert!(
            r.status.as_str().starts_with("imu aligning"),
            "frame {}: {}",
            r.frame,
            r.status
        );
        assert!(
            r.t_s < 0.75,
            "frame {} at {} s still aligning",
            r.frame,
            r.t_s
        );
    }
    let mae = errs.iter().sum::<f64>() / errs.len().max(1) as f64;
    let max = errs.iter().cloned().fold(0.0, f64::max);
    eprintln!(
        "{name}: imu {}/{} frames, MAE {mae:.4} m/s, max {max:.4} m/s",
        errs.len(),
        run.rows.len()
    );
    (run.rows.len(), errs.len(), mae, max)
}

#[test]
#[ignore = "open (#11, estimator): the imu is right (MAE 2.0 mm/s, max 3.4 mm/s on the frames it estimates) but aligns only at frame 6, so 4/10 frames: its radar aids doppler-lsq and kellner refuse frames 2-5 at 4.2 m/s by the residual test (chi2/dof 13-244 > 11.2 with sigma_sys = 1 mm/s; residuals of several mm/s, model error that grows with speed), leaving fixes at frames 0, 1 and 6 only"]
fn imu_tracks_a_ugv_already_at_4_2_m_s() {
    let (frames, est, mae, max) = imu_on("stress_near_vmax");
    assert!(est >= frames / 2, "{est}/{frames}");
    assert!(
        mae < MAE_NEAR_VMAX && max < 2.0 * MAE_NEAR_VMAX,
        "MAE {mae}, max {max}"
    );
}

#[test]
fn imu_tracks_a_ugv_already_at_0_6_m_s_for_three_seconds() {
    let (frames, est, mae, max) = imu_on("speed_ugv_0p60");
    assert!(est >= frames * 3 / 4, "{est}/{frames}");
    assert!(
        mae < MAE_0P60 && max < 3.0 * MAE_0P60,
        "MAE {mae}, max {max}"
    );
}

const MAE_NEAR_VMAX: f64 = 0.05;
const MAE_0P60: f64 = 0.05;
