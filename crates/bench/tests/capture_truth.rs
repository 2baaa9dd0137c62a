//! A written capture's truth files agree with each other: `truth.csv`'s frame mean is the mean
//! of the frame's `truth_chirps.csv` rows, and the chirp quaternions carry the radar-frame
//! velocities onto the world-frame mean (paper UAV and handheld scenes, two frames each).

use egoradar_bench::{TRUTH_CHIRPS_CSV_HEADER, read_truth_csv, write_capture};
use egoradar_scene::Scene;
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

fn chirp_rows(text: &str) -> Vec<Vec<f64>> {
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some(TRUTH_CHIRPS_CSV_HEADER));
    lines
        .map(|l| l.split(',').map(|x| x.parse::<f64>().unwrap()).collect())
        .collect()
}

#[test]
fn truth_csv_is_the_mean_of_truth_chirps_csv() {
    for name in ["platform_uav_0p21.toml", "platform_handheld_0p35.toml"] {
        let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../scenes/paper")
            .join(name);
        let scene = Scene::from_file(&p).unwrap();
        let world = scene.build().unwrap();
        let dir = tempfile::tempdir().unwrap();
        let frames = 2;
        let meta = write_capture(&scene, &world, dir.path(), frames, 7, &mut |_, _| {}).unwrap();
        assert!(meta.strongest_echo_snr_db.is_some(), "{name}: {meta:?}");
        let json = std::fs::read_to_string(dir.path().join("meta.json")).unwrap();
        assert!(!json.contains("null"), "{name}: {json}");
        let f = std::fs::File::open(dir.path().join("truth.csv")).unwrap();
        let truth = read_truth_csv(std::io::BufReader::new(f), "truth.csv").unwrap();
        let chirps =
            chirp_rows(&std::fs::read_to_string(dir.path().join("truth_chirps.csv")).unwrap());
        assert_eq!(truth.len() as u64, frames);
        for (f, t) in &truth {
            let rows: Vec<&Vec<f64>> = chirps.iter().filter(|r| r[0] == *f as f64).collect();
            assert_eq!(rows.len() as u64, t.chirps, "{name} frame {f}");
            let n = rows.len() as f64;
            let (mut vr, mut vw, mut w) = (Vector3::zeros(), Vector3::zeros(), Vector3::zeros());
            for r in &rows {
                let v = Vector3::new(r[5], r[6], r[7]);
                let q = Quaternion::new(r[12], r[13], r[14], r[15]);
                assert!(
                    (q.norm() - 1.0).abs() < 1e-12 && r[12] >= 0.0,
                    "{name}: {r:?}"
                );
                vr += v;
                vw += UnitQuaternion::from_quaternion(q) * v;
                w += Vector3::new(r[16], r[17], r[18]);
            }
            let vt = Vector3::from(t.velocity_m_s);
            assert!((vr / n - vt).norm() < 1e-9, "{name} frame {f}");
            assert!(
                (vw / n - Vector3::from(t.velocity_world_m_s)).norm() < 1e-9,
                "{name} frame {f}"
            );
            assert!(
                (w / n - Vector3::from(t.angular_velocity_rad_s)).norm() < 1e-9,
                "{name} frame {f}"
            );
            assert!((t.speed_m_s - vt.norm()).abs() < 1e-12);
            assert_eq!(t.t_first_chirp_s, rows[0][3]);
            assert_eq!(t.t_last_chirp_s, rows[rows.len() - 1][3]);
        }
    }
}

#[test]
fn a_malformed_truth_csv_names_line_and_column() {
    let text = format!(
        "{}\n0,0.1,0,0.2,546,0.5,0,0.5,0,0,0,0.5,0,0,0,0,0.5,0,0.5,0,nan\n",
        egoradar_bench::TRUTH_CSV_HEADER
    );
    let e = read_truth_csv(text.as_bytes(), "t.csv")
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "t.csv: line 2: inst_heading_rad: expected a finite number, got 'nan'"
    );
    let e = read_truth_csv("frame,t_s,speed_m_s\n".as_bytes(), "t.csv")
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("t.csv: line 1: header: expected"), "{e}");
}
