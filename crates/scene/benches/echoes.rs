//! echoes() cost per chirp: a UGV with 50 scatterers (corners, a wall grid, a car, a walker)
//! and floor multipath; the frame's path set is cached before timing. Then the same at scale
//! (issue #17): a wall grid dense enough for ≈ 1,000 and ≈ 10,000 scatterers in view, with a
//! car and a walker made of the lab world's surface samples (a mover's state is shared by
//! dozens of scatterers), per chirp for the firing TX and for the frame's path set.

use criterion::{Criterion, criterion_group, criterion_main};
use egoradar_scene::Scene;
use egoradar_signal::EchoSource;

/// Both scenes' radar, platform and multipath settings.
macro_rules! header {
    () => {
        r#"
radar_cfg = "c.cfg"
duration_s = 1.0
seed = 1
[platform]
kind = "ugv"
heading_deg = 90.0
speed_m_s = 0.5
[multipath]
max_bounces = 0
"#
    };
}

/// Both scenes' movers: a robot car and a walker crossing.
macro_rules! movers {
    () => {
        r#"
[[movers]]
kind = "car"
waypoints_m = [[1.5, 3.5], [-1.5, 3.8]]
speed_m_s = 0.3
[[movers]]
kind = "person"
waypoints_m = [[-1.2, 6.5], [1.5, 5.0]]
speed_m_s = 0.9
"#
    };
}

const SCENE: &str = concat!(
    header!(),
    r#"
[[reflectors]]
kind = "corner"
position_m = [-0.8, 4.5, 0.25]
[[reflectors]]
kind = "corner"
position_m = [0.7, 5.5, 0.25]
[[reflectors]]
kind = "box"
position_m = [1.2, 3.0, 0.0]
[[reflectors]]
kind = "wall"
start_m = [-3.0, 8.0]
end_m = [3.0, 8.0]
height_m = 1.8
scatterer_spacing_m = 0.45
"#,
    movers!()
);

/// The paper's radar configuration (scenes/radar/iwr1843_radartrack.cfg).
fn paper_cfg() -> String {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenes/radar/iwr1843_radartrack.cfg"
    ))
    .unwrap()
}

fn bench(c: &mut Criterion) {
    let cfg = paper_cfg();
    let scene = Scene::from_toml_str(SCENE, "bench.toml", &|_| Ok(cfg.clone())).unwrap();
    let w = scene.build().unwrap();
    let rc = w.radar_config().clone();
    let mut out = Vec::new();
    w.echoes(rc.chirp_ramp_start_s(2, 0, 0), &mut out);
    eprintln!("echoes per chirp: {}", out.len());
    let mut k = 0usize;
    c.bench_function("echoes_one_chirp", |b| {
        b.iter(|| {
            k = (k + 1) % 182;
            out.clear();
            w.echoes(rc.chirp_ramp_start_s(2, k, 0), &mut out);
            out.len()
        })
    });
    // What the synthesiser asks for: path lengths for the chirp's one firing TX (TDM-MIMO).
    c.bench_function("echoes_one_chirp_firing_tx1", |b| {
        b.iter(|| {
            k = (k + 1) % 182;
            out.clear();
            w.echoes_firing(rc.chirp_ramp_start_s(2, k, 0), 0b001, &mut out);
            out.len()
        })
    });
    c.bench_function("build_scene", |b| {
        b.iter(|| scene.build().unwrap().num_frames())
    });
    c.bench_function("frame_paths_uncached", |b| {
        b.iter(|| {
            let w2 = scene.build().unwrap();
            out.clear();
            w2.echoes(rc.chirp_ramp_start_s(2, 0, 0), &mut out);
            out.len()
        })
    });
}

/// The wall's half width, height and `scatterer_spacing_m` (m) for ≈ 1,000 and ≈ 10,000
/// scatterers (the spacing's lower limit is 5 cm).
const DENSE: [(&str, [f64; 3]); 2] = [("1k", [3.0, 1.8, 0.105]), ("10k", [6.0, 3.0, 0.06])];

fn dense_scene([half_m, height_m, spacing_m]: [f64; 3]) -> String {
    format!(
        r#"{}
[[reflectors]]
kind = "wall"
start_m = [-{half_m}, 8.0]
end_m = [{half_m}, 8.0]
height_m = {height_m}
scatterer_spacing_m = {spacing_m}
{}
[realism.objects]
enabled = true
"#,
        header!(),
        movers!()
    )
}

fn bench_dense(c: &mut Criterion) {
    let cfg = paper_cfg();
    for (name, spacing) in DENSE {
        let text = dense_scene(spacing);
        let scene = Scene::from_toml_str(&text, "dense.toml", &|_| Ok(cfg.clone())).unwrap();
        let w = scene.build().unwrap();
        let rc = w.radar_config().clone();
        let mut out = Vec::new();
        w.echoes_firing(rc.chirp_ramp_start_s(2, 0, 0), 0b001, &mut out);
        eprintln!(
            "{name}: {} scatterers, {} echoes per chirp",
            w.num_scatterers(),
            out.len()
        );
        let mut k = 0usize;
        c.bench_function(&format!("echoes_one_chirp_firing_tx1_{name}"), |b| {
            b.iter(|| {
                k = (k + 1) % 182;
                out.clear();
                w.echoes_firing(rc.chirp_ramp_start_s(2, k, 0), 0b001, &mut out);
                out.len()
            })
        });
        let mut f = 0u64;
        c.bench_function(&format!("frame_paths_uncached_{name}"), |b| {
            b.iter(|| {
                f = (f + 1) % w.num_frames();
                w.count_paths_uncached(rc.chirp_ramp_start_s(f, 0, 0))
            })
        });
    }
}

criterion_group!(benches, bench, bench_dense);
criterion_main!(benches);
