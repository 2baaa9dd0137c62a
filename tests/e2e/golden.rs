//! Golden SHA-256s: a 2-frame capture and a 3-scene bench report, byte for byte, pinned on the
//! platform they were measured on (docs/DETERMINISM.md says what holds where). A change that
//! moves one byte of a capture or a report fails here and must say why in the CHANGELOG, with
//! the new hashes. The pinned values were produced identically by the landing before the
//! refactor that added this test (d7c9dd6) and by the one after it.
use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .unwrap()
}

/// SHA-256 (FIPS 180-4), hex.
fn sha256_hex(data: &[u8]) -> String {
    const K: [u32; 64] = [
        0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4,
        0xab1c5ed5, 0xd807aa98, 0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe,
        0x9bdc06a7, 0xc19bf174, 0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc, 0x2de92c6f,
        0x4a7484aa, 0x5cb0a9dc, 0x76f988da, 0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7,
        0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967, 0x27b70a85, 0x2e1b2138, 0x4d2c6dfc,
        0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85, 0xa2bfe8a1, 0xa81a664b,
        0xc24b8b70, 0xc76c51a3, 0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070, 0x19a4c116,
        0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f, 0x682e6ff3,
        0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7,
        0xc67178f2,
    ];
    let mut h: [u32; 8] = [
        0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a, 0x510e527f, 0x9b05688c, 0x1f83d9ab,
        0x5be0cd19,
    ];
    let mut msg = data.to_vec();
    let bits = (data.len() as u64).wrapping_mul(8);
    msg.push(0x80);
    while msg.len() % 64 != 56 {
        msg.push(0);
    }
    msg.extend_from_slice(&bits.to_be_bytes());
    for block in msg.chunks_exact(64) {
        let mut w = [0u32; 64];
        for (i, word) in block.chunks_exact(4).enumerate() {
            w[i] = u32::from_be_bytes([word[0], word[1], word[2], word[3]]);
        }
        for i in 16..64 {
            let s0 = w[i - 15].rotate_right(7) ^ w[i - 15].rotate_right(18) ^ (w[i - 15] >> 3);
            let s1 = w[i - 2].rotate_right(17) ^ w[i - 2].rotate_right(19) ^ (w[i - 2] >> 10);
            w[i] = w[i - 16]
                .wrapping_add(s0)
                .wrapping_add(w[i - 7])
                .wrapping_add(s1);
        }
        let [mut a, mut b, mut c, mut d, mut e, mut f, mut g, mut hh] = h;
        for i in 0..64 {
            let s1 = e.rotate_right(6) ^ e.rotate_right(11) ^ e.rotate_right(25);
            let ch = (e & f) ^ (!e & g);
            let t1 = hh
                .wrapping_add(s1)
                .wrapping_add(ch)
                .wrapping_add(K[i])
                .wrapping_add(w[i]);
            let s0 = a.rotate_right(2) ^ a.rotate_right(13) ^ a.rotate_right(22);
            let maj = (a & b) ^ (a & c) ^ (b & c);
            let t2 = s0.wrapping_add(maj);
            hh = g;
            g = f;
            f = e;
            e = d.wrapping_add(t1);
            d = c;
            c = b;
            b = a;
            a = t1.wrapping_add(t2);
        }
        for (x, y) in h.iter_mut().zip([a, b, c, d, e, f, g, hh]) {
            *x = x.wrapping_add(y);
        }
    }
    h.iter().map(|x| format!("{x:08x}")).collect()
}

#[test]
fn sha256_matches_the_fips_examples() {
    assert_eq!(
        sha256_hex(b"abc"),
        "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
    );
    assert_eq!(
        sha256_hex(b""),
        "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855"
    );
    assert_eq!(
        sha256_hex(b"abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
        "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1"
    );
}

/// The hashes are pinned where they were measured: x86_64 Linux with glibc (its libm's
/// transcendental functions), this workspace's pinned dependencies. Elsewhere the test prints
/// the hashes it got and checks only that two runs agree (docs/DETERMINISM.md).
const PINNED: bool = cfg!(all(
    target_arch = "x86_64",
    target_os = "linux",
    target_env = "gnu"
));

fn run(cwd: &Path, args: &[&str]) {
    let o = Command::new(env!("CARGO_BIN_EXE_egoradar"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("run egoradar");
    assert!(
        o.status.success(),
        "egoradar {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

fn hashes(dir: &Path, files: &[&str]) -> Vec<(String, String)> {
    files
        .iter()
        .map(|f| {
            let bytes = std::fs::read(dir.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
            (f.to_string(), sha256_hex(&bytes))
        })
        .collect()
}

fn check(what: &str, got: &[(String, String)], again: &[(String, String)], want: &[(&str, &str)]) {
    assert_eq!(got, again, "{what}: two runs differ");
    let printed: Vec<String> = got
        .iter()
        .map(|(f, h)| format!("(\"{f}\", \"{h}\")"))
        .collect();
    if !PINNED {
        eprintln!(
            "{what}: not pinned on this platform; got {}",
            printed.join(", ")
        );
        return;
    }
    let want: Vec<(String, String)> = want
        .iter()
        .map(|(f, h)| (f.to_string(), h.to_string()))
        .collect();
    assert_eq!(
        got,
        want,
        "{what}: golden hashes moved; now {}",
        printed.join(", ")
    );
}

#[test]
fn a_two_frame_capture_is_byte_for_byte_the_golden_one() {
    let files = [
        "adc_data.bin",
        "radar.cfg",
        "truth.csv",
        "truth_chirps.csv",
        "imu.csv",
    ];
    let tmp = tempfile::tempdir().unwrap();
    let scene = repo().join("scenes/paper/refl_2static_1dynamic.toml");
    let mut runs = Vec::new();
    for (out, jobs) in [("a", "1"), ("b", "2")] {
        let o = Command::new(env!("CARGO_BIN_EXE_egoradar"))
            .args([
                "simulate",
                scene.to_str().unwrap(),
                "--frames",
                "2",
                "--seed",
                "1",
            ])
            .args(["--out", out])
            .env("RAYON_NUM_THREADS", jobs)
            .current_dir(tmp.path())
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        runs.push(hashes(&tmp.path().join(out), &files));
    }
    check(
        "capture",
        &runs[0],
        &runs[1],
        &[
            (
                "adc_data.bin",
                "570ee40568a66b171cf798696b7b327172c0e3add1a1f61b8ce378e490ee20ef",
            ),
            (
                "radar.cfg",
                "e7e439725ecc64898efc233ada5140461ed1da16f1820352fce07ee00c4940e5",
            ),
            (
                "truth.csv",
                "49977fcb99a39f7b6d547f27e20eb0dfc78ed8a9e99937a3cfafb106a00156d9",
            ),
            (
                "truth_chirps.csv",
                "f744f7601295a7e0b1d70392d566f5c6ae456fdb1964e83034223b0107e8de55",
            ),
            (
                "imu.csv",
                "1ed497dad4f69789a626cd55504729bcd8183dbe3f071a272c7c12be038d5ae3",
            ),
        ],
    );
}

#[test]
fn a_three_scene_report_is_byte_for_byte_the_golden_one() {
    let tmp = tempfile::tempdir().unwrap();
    let suite = tmp.path().join("suite/paper");
    std::fs::create_dir_all(&suite).unwrap();
    std::fs::create_dir_all(tmp.path().join("suite/radar")).unwrap();
    std::fs::copy(
        repo().join("scenes/radar/iwr1843_radartrack.cfg"),
        tmp.path().join("suite/radar/iwr1843_radartrack.cfg"),
    )
    .unwrap();
    for s in [
        "speed_ugv_0p015",
        "platform_uav_0p21",
        "refl_1static_1dynamic",
    ] {
        std::fs::copy(
            repo().join(format!("scenes/paper/{s}.toml")),
            suite.join(format!("{s}.toml")),
        )
        .unwrap();
    }
    let files = ["results.csv", "results.json", "report.md", "run.json"];
    let mut runs = Vec::new();
    for (out, jobs) in [("a", "1"), ("b", "2")] {
        run(
            tmp.path(),
            &[
                "bench",
                "suite/paper",
                "--frames",
                "2",
                "--seed",
                "3",
                "--jobs",
                jobs,
                "--out",
                out,
            ],
        );
        runs.push(hashes(&tmp.path().join(out), &files));
    }
    check(
        "report",
        &runs[0],
        &runs[1],
        &[
            (
                "results.csv",
                "15ec304111d87d394c77beff48354edb80280833d4dde1a8256a92fd22c77118",
            ),
            (
                "results.json",
                "0bfcb0e1d0ce1d0bb80e8ba5b28b47cfc69acd60243225dc23a5fcca6e285908",
            ),
            (
                "report.md",
                "1044172a79babcf2ac08c094e6f2d3980782b8d095b952a8a8ff36d865efb0d9",
            ),
            (
                "run.json",
                "e30302434986bd362bcf67344c856b0c77a78338ab67126aa899d3d0e75a75cf",
            ),
        ],
    );
}
