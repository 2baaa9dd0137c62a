//! The real TI cfgs of `tests/data/ti_cfg/` (PROVENANCE.md there): each parses for the board it
//! was written for, or is refused with a message that says why — a table of expected outcomes.
use egoradar_radar::{ArrayGeometry, Board, RadarConfig, VirtualArray};

enum Want {
    /// Parses; the board, and a word of the evidence it was told by.
    Ok(Board, &'static str),
    /// Refused; the line and a phrase of the message.
    Err(usize, &'static str),
}
use Want::*;

const OLD_ADCBUF: &str =
    "adcbufCfg.subFrameIdx: expected 5 arguments, got 4: this is the pre-SDK-2.0 form";
const SUBFRAMES: &str =
    "advanced frame configurations (sub-frames, dfeDataOutputMode 3) are not supported";

/// Why each outcome is right:
/// - `Platform` / `virtual antennas` / `60-GHz`: the evidence the family is told by (module
///   `device`); the board follows from the family.
/// - old `adcbufCfg`: TI SDK 1.x files (xWR14xx and early xWR16xx demos) have four arguments;
///   the field they lack is `subFrameIdx`.
/// - sub-frames: `dfeDataOutputMode 3` + `advFrameCfg` interleave several chirp profiles per
///   frame; one `frameCfg` waveform per capture is what the reader supports.
/// - BPM: `bpmCfg -1 1 …` codes TX phases per chirp pair (BPM-MIMO); the estimators need TDM.
const TABLE: &[(&str, Want)] = &[
    (
        "gaoweifan__pyRadar__xWR1843_profile_3D.cfg",
        Ok(Board::Iwr1843Boost, "Platform"),
    ),
    (
        "ibaiGorordo__AWR1843-Read-Data-Python-MMWAVE-SDK-3-__1843RangeDoppler.cfg",
        Ok(Board::Iwr1843Boost, "Platform"),
    ),
    (
        "ibaiGorordo__AWR1843-Read-Data-Python-MMWAVE-SDK-3-__AWR1843config.cfg",
        Ok(Board::Iwr1843Boost, "Platform"),
    ),
    ("indtb47__100m_1024OOBex.cfg", Err(23, OLD_ADCBUF)),
    (
        "indtb47__18xx_traffic_monitoring_70m_MIMO_2D.cfg",
        Ok(Board::Iwr1843Boost, "Platform"),
    ),
    ("indtb47__Elevator_profile_cfg.cfg", Err(6, OLD_ADCBUF)),
    (
        "indtb47__ISK_6m_default.cfg",
        Ok(Board::Xwr6843Isk, "60-GHz"),
    ),
    (
        "indtb47__area_scanner_68xx_ISK.cfg",
        Ok(Board::Xwr6843Isk, "Platform"),
    ),
    ("indtb47__cliff_chirp.cfg", Ok(Board::Xwr6843Isk, "60-GHz")),
    ("indtb47__garage_door_cfg.cfg", Err(17, OLD_ADCBUF)),
    ("indtb47__mmw_TI_Design_SRR.cfg", Err(6, OLD_ADCBUF)),
    ("indtb47__mmw_tm_demo.cfg", Err(4, OLD_ADCBUF)),
    ("indtb47__mmw_tm_demo_longRange.cfg", Err(7, OLD_ADCBUF)),
    ("indtb47__robotics_agv_profile_cfg.cfg", Err(6, OLD_ADCBUF)),
    // Named for the xWR1642 but shipped in the 68xx vital-signs lab: a 60.25-GHz chirp.
    (
        "indtb47__xwr1642_profile_VitalSigns_20fps_Front.cfg",
        Ok(Board::Xwr6843Isk, "60-GHz"),
    ),
    (
        "mmwave-capture-std__mmwave-capture-std__xwr18xx_profile_2023_01_01T00_00_00_000.cfg",
        Ok(Board::Iwr1843Boost, "Platform"),
    ),
    (
        "radar-lab__ti_mmwave_rospkg__1843es1_long_range_3d.cfg",
        Ok(Board::Iwr1843Boost, "Platform"),
    ),
    ("rospkg__1443es1_mid_range_3d.cfg", Err(21, OLD_ADCBUF)),
    (
        "rospkg__1642es2_long_range.cfg",
        Ok(Board::Xwr1642Boost, "8 virtual antennas"),
    ),
    (
        "rospkg__1642es2_short_range.cfg",
        Ok(Board::Xwr1642Boost, "8 virtual antennas"),
    ),
    (
        "sdk35__xwr16xx__profile_2d.cfg",
        Ok(Board::Xwr1642Boost, "8 virtual antennas"),
    ),
    (
        "sdk35__xwr16xx__profile_2d_srr.cfg",
        Ok(Board::Xwr1642Boost, "8 virtual antennas"),
    ),
    (
        "sdk35__xwr16xx__profile_advanced_subframe.cfg",
        Err(36, SUBFRAMES),
    ),
    (
        "sdk35__xwr16xx__profile_calibration.cfg",
        Ok(Board::Xwr1642Boost, "8 virtual antennas"),
    ),
    (
        "sdk35__xwr16xx__profile_heat_map.cfg",
        Ok(Board::Xwr1642Boost, "8 virtual antennas"),
    ),
    (
        "sdk35__xwr18xx__profile_calibration.cfg",
        Ok(Board::Iwr1843Boost, "12 virtual antennas"),
    ),
    // The xWR64xx is a 60-GHz part with the ISK's antenna pattern options; the band is all the
    // file tells, so it is read with the xWR6843ISK layout.
    (
        "sdk35__xwr64xx__profile_3d.cfg",
        Ok(Board::Xwr6843Isk, "60-GHz"),
    ),
    (
        "sdk35__xwr68xx__profile_2d.cfg",
        Ok(Board::Xwr6843Isk, "60-GHz"),
    ),
    (
        "sdk35__xwr68xx__profile_2d_bpm.cfg",
        Err(63, "bpmCfg.isEnabled: BPM-MIMO is enabled"),
    ),
    (
        "sdk35__xwr68xx__profile_3d.cfg",
        Ok(Board::Xwr6843Isk, "60-GHz"),
    ),
    (
        "topnav-dev__mmwave_sdk_03_05_00_04__profile_2d.cfg",
        Ok(Board::Iwr1843Boost, "12 virtual antennas"),
    ),
    (
        "topnav-dev__mmwave_sdk_03_05_00_04__profile_3d.cfg",
        Ok(Board::Iwr1843Boost, "12 virtual antennas"),
    ),
    (
        "topnav-dev__mmwave_sdk_03_05_00_04__profile_advanced_subframe.cfg",
        Err(40, SUBFRAMES),
    ),
];

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/ti_cfg");

#[test]
fn every_real_cfg_has_its_expected_outcome() {
    let mut on_disk: Vec<String> = std::fs::read_dir(DIR)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".cfg"))
        .collect();
    on_disk.sort();
    let listed: Vec<&str> = TABLE.iter().map(|(n, _)| *n).collect();
    assert_eq!(
        on_disk, listed,
        "the table covers exactly the files on disk"
    );
    for (name, want) in TABLE {
        let p = std::path::Path::new(DIR).join(name);
        match (RadarConfig::from_file(&p), want) {
            (Result::Ok(cfg), Ok(board, why)) => {
                assert_eq!(cfg.board(), *board, "{name}");
                let ev = cfg.device().evidence.to_string();
                assert!(ev.contains(why), "{name}: {ev}");
                let again: RadarConfig = cfg.to_cfg_string().parse().unwrap();
                assert_eq!(again, cfg, "{name} round-trips");
                // Every chirp of the loop lands on the board's array.
                let va = VirtualArray::new(&cfg, &ArrayGeometry::for_cfg(&cfg));
                assert!(!va.azimuth.is_empty(), "{name}");
            }
            (Result::Err(e), Err(line, phrase)) => {
                assert_eq!(e.line, *line, "{name}: {e}");
                let msg = e.to_string();
                assert!(msg.contains(phrase), "{name}: {msg}");
                assert!(
                    msg.contains(name),
                    "{name}: the message names the file: {msg}"
                );
            }
            (Result::Ok(_), Err(..)) => panic!("{name}: parsed, but should be refused"),
            (Result::Err(e), Ok(..)) => panic!("{name}: {e}"),
        }
    }
}

#[test]
fn device_override_and_mismatch() {
    let p = std::path::Path::new(DIR).join("sdk35__xwr16xx__profile_2d.cfg");
    // The 16xx demo on a 1843 board: allowed (same band, TX1/TX2 exist), its layout used.
    let cfg = RadarConfig::from_file_for(&p, Some(Board::Iwr1843Boost)).unwrap();
    assert_eq!(cfg.board(), Board::Iwr1843Boost);
    assert_eq!(cfg.device().evidence.to_string(), "given by --device");
    // A 77-GHz chirp on the 60-GHz ISK: refused, naming the band.
    let e = RadarConfig::from_file_for(&p, Some(Board::Xwr6843Isk)).unwrap_err();
    assert!(
        e.to_string()
            .contains("leaves the xWR6843ISK's 60–64 GHz band"),
        "{e}"
    );
    // A 3-TX cfg on the 2-TX xWR1642BOOST: refused, naming TX3.
    let p3 = std::path::Path::new(DIR).join("topnav-dev__mmwave_sdk_03_05_00_04__profile_3d.cfg");
    let e = RadarConfig::from_file_for(&p3, Some(Board::Xwr1642Boost)).unwrap_err();
    assert!(
        e.to_string()
            .contains("enables TX3, which the xWR1642BOOST does not have"),
        "{e}"
    );
}

#[test]
fn board_layouts() {
    let d77 = 299_792_458.0 / (2.0 * 77e9);
    let d62 = 299_792_458.0 / (2.0 * 62e9);
    let g = ArrayGeometry::for_board(Board::Xwr1642Boost);
    assert_eq!(g.num_tx, 2);
    assert!((g.tx_m[1].x - 4.0 * d77).abs() < 1e-12 && g.tx_m[1].z == 0.0);
    let g = ArrayGeometry::for_board(Board::Xwr6843Isk);
    assert_eq!(g.num_tx, 3);
    assert!((g.element_spacing_m - d62).abs() < 1e-15);
    assert!((g.tx_m[1].x - 2.0 * d62).abs() < 1e-12 && (g.tx_m[1].z - d62).abs() < 1e-12);
    assert!((g.tx_m[2].x - 4.0 * d62).abs() < 1e-12 && g.tx_m[2].z == 0.0);
    // The xWR16xx demo (TX1, TX2): an 8-element azimuth row, no elevation.
    let p = std::path::Path::new(DIR).join("sdk35__xwr16xx__profile_2d.cfg");
    let cfg = RadarConfig::from_file(&p).unwrap();
    let va = VirtualArray::new(&cfg, &ArrayGeometry::for_cfg(&cfg));
    assert_eq!(va.azimuth.len(), 8);
    assert!(va.elevation.is_empty());
    // The ISK 3D demo: 8 in azimuth, 4 raised.
    let p = std::path::Path::new(DIR).join("sdk35__xwr68xx__profile_3d.cfg");
    let cfg = RadarConfig::from_file(&p).unwrap();
    let va = VirtualArray::new(&cfg, &ArrayGeometry::for_cfg(&cfg));
    assert_eq!((va.azimuth.len(), va.elevation.len()), (8, 4));
}
