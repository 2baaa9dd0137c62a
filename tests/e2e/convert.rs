//! `egoradar convert` and `estimate --pcap`: a capture the test writes itself as a pcap (from
//! a synthetic `.bin`), reassembled into a capture directory bit-exact, with its report; bad
//! input leaves nothing behind; a `.bin` cut short is read to its last whole frame.

use std::path::Path;
use std::process::{Command, Output};

/// Two chirps (TX1, TX3), 4 RX, 16 loops × 64 samples: 32 KiB per frame.
const CFG: &str = "% Platform:xWR18xx\nchannelCfg 15 5 0\nadcCfg 2 1\nadcbufCfg -1 0 1 1 1\n\
profileCfg 0 77 19 6 53 0 0 75 1 64 5500 0 0 30\n\
chirpCfg 0 0 0 0 0 0 0 1\nchirpCfg 1 1 0 0 0 0 0 4\nframeCfg 0 1 16 0 100 1 0\n";
const BPF: usize = 16 * 2 * 4 * 64 * 4;

fn egoradar(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_egoradar"))
        .args(args)
        .output()
        .expect("run egoradar")
}

/// A deterministic stream of small int16 words (`frames` frames).
fn stream(frames: usize) -> Vec<u8> {
    (0..frames * BPF / 2)
        .flat_map(|i| (((i * 2654435761usize) >> 7) as i16 % 900).to_le_bytes())
        .collect()
}

/// DCA1000 datagrams (seq, byte count, payload) as Ethernet/IPv4/UDP records of a classic
/// little-endian µs pcap, with a command-port packet first.
fn pcap(datagrams: &[(u32, u64, &[u8])]) -> Vec<u8> {
    let rec = |port: u16, payload: &[u8]| -> Vec<u8> {
        let mut f = vec![0xff; 6];
        f.extend_from_slice(&[2, 0, 0, 0, 0, 1, 8, 0, 0x45, 0]);
        f.extend_from_slice(&((28 + payload.len()) as u16).to_be_bytes());
        f.extend_from_slice(&[
            0, 0, 0x40, 0, 64, 17, 0, 0, 192, 168, 33, 180, 192, 168, 33, 30,
        ]);
        f.extend_from_slice(&4098u16.to_be_bytes());
        f.extend_from_slice(&port.to_be_bytes());
        f.extend_from_slice(&((8 + payload.len()) as u16).to_be_bytes());
        f.extend_from_slice(&[0, 0]);
        f.extend_from_slice(payload);
        f
    };
    let mut recs = vec![rec(4096, &[0x5a, 0xa5, 9, 0, 0, 0, 0xaa, 0xee])];
    for (seq, bc, p) in datagrams {
        let mut d = seq.to_le_bytes().to_vec();
        d.extend_from_slice(&bc.to_le_bytes()[..6]);
        d.extend_from_slice(p);
        recs.push(rec(4098, &d));
    }
    let mut v = vec![0xd4, 0xc3, 0xb2, 0xa1, 2, 0, 4, 0, 0, 0, 0, 0, 0, 0, 0, 0];
    v.extend_from_slice(&[0xff, 0xff, 0, 0, 1, 0, 0, 0]);
    for r in recs {
        v.extend_from_slice(&[0; 8]);
        v.extend_from_slice(&(r.len() as u32).to_le_bytes());
        v.extend_from_slice(&(r.len() as u32).to_le_bytes());
        v.extend(r);
    }
    v
}

/// Packets of 1456 B of `s` placed as if the stream had started `base` bytes earlier.
fn packets(s: &[u8], base: u64) -> Vec<(u32, u64, &[u8])> {
    s.chunks(1456)
        .enumerate()
        .map(|(i, c)| (i as u32 + 1, base + (i * 1456) as u64, c))
        .collect()
}

fn json(p: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

#[test]
fn convert_a_mid_stream_pcap_with_a_lost_packet_and_retransmissions() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("radar.cfg"), CFG).unwrap();
    let s = stream(4);
    // The capture started 100 MiB into the stream, 1000 bytes into a frame; the datagram at
    // stream offset 1000 + 5·1456 is lost; another is sent twice, one retransmitted altered.
    let base = (100u64 << 20) / BPF as u64 * BPF as u64;
    let mut pk = packets(&s[1000..], base + 1000);
    let lost = pk.remove(5);
    let dup = pk[7];
    let mut altered = pk[9].2.to_vec();
    altered[3] ^= 1;
    pk.insert(8, dup);
    pk.insert(11, (999, pk[10].1, &altered));
    std::fs::write(tmp.path().join("c.pcap"), pcap(&pk)).unwrap();
    let out_dir = tmp.path().join("out");
    let cfg_p = tmp.path().join("radar.cfg");
    let out = egoradar(&[
        "convert",
        "--pcap",
        tmp.path().join("c.pcap").to_str().unwrap(),
        "--cfg",
        cfg_p.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let bin = std::fs::read(out_dir.join("adc_data.bin")).unwrap();
    // Frames 0..4 of the capture, the first one's head and the lost datagram zero-filled.
    let mut want = s.clone();
    want[..1000].iter_mut().for_each(|b| *b = 0);
    let l0 = (lost.1 - base) as usize;
    want[l0..l0 + lost.2.len()].iter_mut().for_each(|b| *b = 0);
    assert_eq!(bin.len(), want.len());
    assert!(bin == want, "adc_data.bin bit-exact");
    assert_eq!(
        std::fs::read_to_string(out_dir.join("radar.cfg")).unwrap(),
        CFG
    );
    let r = json(&out_dir.join("capture_report.json"));
    assert_eq!(r["whole_frames"], 4);
    assert_eq!(r["origin_byte"], base);
    assert_eq!(r["first_byte_count"], base + 1000);
    assert_eq!(r["first_frame_index"], base / BPF as u64);
    assert_eq!(r["duplicate_packets"], 1);
    assert_eq!(r["conflicting_packets"], 1);
    // Missing: only the lost datagram's payload, 1456 B (the 6th chunk, a full one). The
    // 1000 B before the first packet's byte count were sent before the capture began: the
    // head, zero-filled in `adc_data.bin` but never in the capture to be lost, so reported as
    // `head_bytes`, not as missing. (The code used to count both: 2456.)
    assert_eq!(lost.2.len(), 1456);
    assert_eq!(r["missing_bytes"], 1456);
    assert_eq!(r["head_bytes"], 1000);
    assert_eq!(r["frames_with_gaps"], 1);
    assert_eq!(r["source"]["other_traffic"], 1, "the command-port packet");
    assert!(
        r["notes"][0].as_str().unwrap().contains("mid-stream"),
        "{r}"
    );
    assert!(
        r["notes"][1]
            .as_str()
            .unwrap()
            .contains("1000 bytes into its first frame"),
        "{r}"
    );
    let frames = r["frames"].as_array().unwrap();
    assert_eq!(frames.len(), 4);
    // The lost datagram starts at stream offset 1000 + 5·1456 = 8280 and ends at 9736, inside
    // frame 0 (BPF = 32 768 B): frame 0 holds all 1456 missing bytes and the 1000-byte head;
    // frames 1..4 arrived whole.
    assert_eq!(l0, 1000 + 5 * 1456);
    assert!(l0 + lost.2.len() <= BPF);
    let missing: Vec<u64> = frames
        .iter()
        .map(|f| f["missing_bytes"].as_u64().unwrap())
        .collect();
    assert_eq!(missing, [1456, 0, 0, 0]);
    let head: Vec<u64> = frames
        .iter()
        .map(|f| f["head_bytes"].as_u64().unwrap())
        .collect();
    assert_eq!(head, [1000, 0, 0, 0]);
    let per_frame_conflicts: u64 = frames
        .iter()
        .map(|f| f["conflicting_packets"].as_u64().unwrap())
        .sum();
    assert_eq!(per_frame_conflicts, 1);
    assert!(!tmp.path().join(".out.partial").exists());

    // `estimate --pcap` reads the same frames as `estimate` on the converted directory.
    let direct = egoradar(&[
        "estimate",
        "--pcap",
        tmp.path().join("c.pcap").to_str().unwrap(),
        "--cfg",
        cfg_p.to_str().unwrap(),
        "--method",
        "doppler-argmax",
    ]);
    assert!(
        direct.status.success(),
        "{}",
        String::from_utf8_lossy(&direct.stderr)
    );
    let via_dir = egoradar(&[
        "estimate",
        out_dir.to_str().unwrap(),
        "--method",
        "doppler-argmax",
    ]);
    assert!(
        via_dir.status.success(),
        "{}",
        String::from_utf8_lossy(&via_dir.stderr)
    );
    assert_eq!(direct.stdout, via_dir.stdout);
    let text = String::from_utf8(direct.stdout).unwrap();
    assert_eq!(text.lines().count(), 1 + 4, "{text}");
    assert!(!text.contains("-0.000000"), "{text}");
}

#[test]
fn convert_refuses_bad_input_and_leaves_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg_p = tmp.path().join("radar.cfg");
    std::fs::write(&cfg_p, CFG).unwrap();
    let bad = tmp.path().join("bad.pcap");
    std::fs::write(&bad, b"definitely not a capture").unwrap();
    let out_dir = tmp.path().join("out");
    let args = |input: &Path| {
        egoradar(&[
            "convert",
            "--pcap",
            input.to_str().unwrap(),
            "--cfg",
            cfg_p.to_str().unwrap(),
            "--out",
            out_dir.to_str().unwrap(),
        ])
    };
    let out = args(&bad);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains("bad.pcap") && err.contains("not a pcap or pcapng"),
        "{err}"
    );
    assert!(!out_dir.exists() && !tmp.path().join(".out.partial").exists());
    // A datagram whose byte count jumps by a terabyte: a corrupt header, named by its offset;
    // nothing is left behind although frames were already written.
    let s = stream(3);
    let mut pk = packets(&s, 0);
    pk.push((99, 1 << 40, &s[..10]));
    let good = tmp.path().join("jump.pcap");
    std::fs::write(&good, pcap(&pk)).unwrap();
    let out = args(&good);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("corrupt header"), "{err}");
    assert!(!out_dir.exists() && !tmp.path().join(".out.partial").exists());
    // An existing, non-empty --out is refused before anything is read.
    std::fs::create_dir(&out_dir).unwrap();
    std::fs::write(out_dir.join("keep.txt"), "mine").unwrap();
    let out = args(&bad);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        std::fs::read_to_string(out_dir.join("keep.txt")).unwrap(),
        "mine"
    );
}

#[test]
fn estimate_reads_a_bin_cut_short_to_its_last_whole_frame() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("radar.cfg"), CFG).unwrap();
    let s = stream(3);
    std::fs::write(tmp.path().join("adc_data.bin"), &s[..2 * BPF + 777]).unwrap();
    let d = tmp.path().to_str().unwrap();
    let out = egoradar(&["estimate", d, "--method", "doppler-argmax,kellner"]);
    assert_eq!(out.status.code(), Some(0));
    let rows = String::from_utf8(out.stdout).unwrap();
    assert_eq!(
        rows.lines().count(),
        1 + 2 * 2,
        "every whole frame, every method: {rows}"
    );
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.matches("warning").count(), 1, "{err}");
    assert!(
        err.contains(&format!(
            "frame 2, at byte offset {}) is cut short: 777 of {BPF} bytes",
            2 * BPF
        )),
        "{err}"
    );
    assert!(err.contains("--strict"), "{err}");
    let out = egoradar(&["estimate", d, "--strict"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("adc_data.bin") && err.contains("777"), "{err}");
}

/// `estimate` reads packets one frame ahead on a thread of its own (`ReadAhead`): under
/// `--strict` a last frame cut short is an error in its place — after the rows of the frames
/// before it on stdout, and with no `--out` file left behind.
#[test]
fn estimate_strict_packets_fail_at_the_cut_frame_after_the_frames_before_it() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = tmp.path().join("radar.cfg");
    std::fs::write(&cfg, CFG).unwrap();
    let s = stream(3);
    let cap = tmp.path().join("cut.pcap");
    std::fs::write(&cap, pcap(&packets(&s[..2 * BPF + 5000], 0))).unwrap();
    let (cap_s, cfg_s) = (cap.to_str().unwrap(), cfg.to_str().unwrap());
    let args = ["estimate", "--pcap", cap_s, "--cfg", cfg_s, "--strict"];
    let mut stdout_args = args.to_vec();
    stdout_args.extend(["--method", "doppler-argmax"]);
    let out = egoradar(&stdout_args);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains("the last frame (frame 2) is cut short") && err.contains("--strict"),
        "{err}"
    );
    let rows = String::from_utf8(out.stdout).unwrap();
    let frames: Vec<&str> = rows
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(frames, ["0", "1"], "{rows}");
    let dest = tmp.path().join("rows.csv");
    let mut file_args = args.to_vec();
    file_args.extend(["--out", dest.to_str().unwrap()]);
    assert_eq!(egoradar(&file_args).status.code(), Some(2));
    assert!(!dest.exists());
}

#[test]
fn offset_binary_data_is_flagged_and_read_with_the_option() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("radar.cfg"), CFG).unwrap();
    let s = stream(2);
    let ob: Vec<u8> = s
        .chunks(2)
        .flat_map(|c| (i16::from_le_bytes([c[0], c[1]]) as u16 ^ 0x8000).to_le_bytes())
        .collect();
    std::fs::write(tmp.path().join("adc_data.bin"), &ob).unwrap();
    let d = tmp.path().to_str().unwrap();
    let plain = egoradar(&["estimate", d, "--method", "doppler-argmax"]);
    assert!(plain.status.success());
    let err = String::from_utf8(plain.stderr).unwrap();
    assert!(
        err.contains("offset binary") && err.contains("--offset-binary"),
        "{err}"
    );
    let conv = egoradar(&[
        "estimate",
        d,
        "--method",
        "doppler-argmax",
        "--offset-binary",
    ]);
    assert!(conv.status.success());
    assert!(!String::from_utf8(conv.stderr).unwrap().contains("warning"));
    // The converted reading equals the two's-complement original.
    std::fs::write(tmp.path().join("adc_data.bin"), &s).unwrap();
    let orig = egoradar(&["estimate", d, "--method", "doppler-argmax"]);
    assert!(String::from_utf8(orig.stderr).unwrap().is_empty());
    assert_eq!(orig.stdout, conv.stdout);
}
