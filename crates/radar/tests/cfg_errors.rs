//! `.cfg` lexing and validation errors: every device limit violated names its line and field.
use egoradar_radar::{CfgError, CfgErrorKind, RadarConfig};

/// A valid base config with known line numbers (the paper's waveform).
const BASE: [&str; 14] = [
    "% base config for error tests",                    // 1
    "sensorStop",                                       // 2
    "flushCfg",                                         // 3
    "dfeDataOutputMode 1",                              // 4
    "channelCfg 15 7 0",                                // 5
    "adcCfg 2 1",                                       // 6
    "adcbufCfg -1 0 1 1 1",                             // 7
    "profileCfg 0 77 19 6 53 0 0 75 1 256 5500 0 0 30", // 8
    "chirpCfg 0 0 0 0 0 0 0 1",                         // 9
    "chirpCfg 1 1 0 0 0 0 0 4",                         // 10
    "chirpCfg 2 2 0 0 0 0 0 2",                         // 11
    "frameCfg 0 2 182 0 100 1 0",                       // 12
    "lvdsStreamCfg -1 0 1 0",                           // 13
    "sensorStart",                                      // 14
];

fn text_with(line: usize, replacement: &str) -> String {
    let mut v: Vec<String> = BASE.iter().map(|s| s.to_string()).collect();
    v[line - 1] = replacement.to_string();
    v.join("\n") + "\n"
}

fn err_with(line: usize, replacement: &str) -> CfgError {
    text_with(line, replacement)
        .parse::<RadarConfig>()
        .expect_err(&format!("line {line} = '{replacement}' must be rejected"))
}

/// Assert the error names `line`, `command.field`, and renders them in its message.
fn check(e: &CfgError, line: usize, command: &str, field: &str) {
    assert_eq!(
        (e.line, e.command.as_str(), e.field.as_str()),
        (line, command, field),
        "{e}"
    );
    let msg = e.to_string();
    assert!(msg.starts_with(&format!("{line}: {command}")), "{msg}");
    if !field.is_empty() {
        assert!(msg.contains(&format!("{command}.{field}:")), "{msg}");
    }
    assert!(!msg.contains('\n'), "{msg}");
}

#[test]
fn base_is_valid() {
    let cfg: RadarConfig = BASE.join("\n").parse().unwrap();
    assert_eq!(cfg.line_of().profiles, vec![8]);
    assert_eq!(cfg.line_of().frame, 12);
}

#[test]
fn rf_band() {
    let e = err_with(8, "profileCfg 0 75 19 6 53 0 0 75 1 256 5500 0 0 30");
    check(&e, 8, "profileCfg", "startFreq");
    // 80 GHz + 75 MHz/µs · 53 µs = 83.975 GHz > 81 GHz.
    let e = err_with(8, "profileCfg 0 80 19 6 53 0 0 75 1 256 5500 0 0 30");
    check(&e, 8, "profileCfg", "startFreq");
}

#[test]
fn sampling_window_inside_ramp() {
    // 6 µs + 512 / 5.5 Msps = 99.1 µs > 53 µs.
    let e = err_with(8, "profileCfg 0 77 19 6 53 0 0 75 1 512 5500 0 0 30");
    check(&e, 8, "profileCfg", "rampEndTime");
    // The window limit is exact: 6 + 256/5.12 = 56 µs fits a 56 µs ramp, not a 55.9 µs one.
    let ok = text_with(8, "profileCfg 0 77 19 6 56 0 0 70 1 256 5120 0 0 30");
    ok.parse::<RadarConfig>().unwrap();
    let e = err_with(8, "profileCfg 0 77 19 6 55.9 0 0 70 1 256 5120 0 0 30");
    check(&e, 8, "profileCfg", "rampEndTime");
}

#[test]
fn ramp_bandwidth() {
    // 100 MHz/µs · 41 µs = 4.1 GHz > 4 GHz (the window 6 + 256/7.2 = 41.6 µs > 41 would also
    // fail, so use fewer samples).
    let e = err_with(8, "profileCfg 0 76 19 6 41 0 0 100 1 128 7200 0 0 30");
    check(&e, 8, "profileCfg", "freqSlopeConst");
    let e = err_with(8, "profileCfg 0 77 19 6 53 0 0 0 1 256 5500 0 0 30");
    check(&e, 8, "profileCfg", "freqSlopeConst");
}

#[test]
fn sample_rate_limit() {
    let e = err_with(8, "profileCfg 0 77 19 6 53 0 0 75 1 256 13000 0 0 30");
    check(&e, 8, "profileCfg", "digOutSampleRate");
    assert!(e.to_string().contains("12500"), "{e}");
    let e = err_with(8, "profileCfg 0 77 19 6 53 0 0 75 1 256 0 0 0 30");
    check(&e, 8, "profileCfg", "digOutSampleRate");
}

#[test]
fn negative_times() {
    let e = err_with(8, "profileCfg 0 77 -1 6 53 0 0 75 1 256 5500 0 0 30");
    check(&e, 8, "profileCfg", "idleTime");
    let e = err_with(8, "profileCfg 0 77 19 -6 53 0 0 75 1 256 5500 0 0 30");
    check(&e, 8, "profileCfg", "adcStartTime");
    let e = err_with(8, "profileCfg 0 77 19 6 0 0 0 75 1 256 5500 0 0 30");
    check(&e, 8, "profileCfg", "rampEndTime");
    let e = err_with(10, "chirpCfg 1 1 0 0 0 -20 0 4");
    check(&e, 10, "chirpCfg", "idleTimeVar");
}

#[test]
fn frame_active_time() {
    // 182 loops × 216 µs = 39.3 ms > 30 ms.
    let e = err_with(12, "frameCfg 0 2 182 0 30 1 0");
    check(&e, 12, "frameCfg", "framePeriodicity");
    let e = err_with(12, "frameCfg 0 2 182 0 0 1 0");
    check(&e, 12, "frameCfg", "framePeriodicity");
}

#[test]
fn chirp_indices_defined() {
    let e = err_with(12, "frameCfg 0 3 100 0 100 1 0");
    check(&e, 12, "frameCfg", "chirpEndIndex");
    // Defined twice.
    let e = err_with(11, "chirpCfg 1 2 0 0 0 0 0 2");
    check(&e, 12, "frameCfg", "chirpEndIndex");
    let e = err_with(12, "frameCfg 2 1 100 0 100 1 0");
    check(&e, 12, "frameCfg", "chirpEndIndex");
    let e = err_with(11, "chirpCfg 2 2 1 0 0 0 0 2");
    check(&e, 11, "chirpCfg", "profileId");
}

#[test]
fn tx_per_chirp_and_enabled() {
    let e = err_with(11, "chirpCfg 2 2 0 0 0 0 0 7");
    check(&e, 11, "chirpCfg", "txEnable");
    let e = err_with(11, "chirpCfg 2 2 0 0 0 0 0 0");
    check(&e, 11, "chirpCfg", "txEnable");
    let e = err_with(5, "channelCfg 15 5 0");
    check(&e, 11, "chirpCfg", "txEnable");
}

#[test]
fn integer_and_range_fields() {
    check(
        &err_with(12, "frameCfg 0 2 256 0 100 1 0"),
        12,
        "frameCfg",
        "numLoops",
    );
    check(
        &err_with(12, "frameCfg 0 2 0 0 100 1 0"),
        12,
        "frameCfg",
        "numLoops",
    );
    check(
        &err_with(5, "channelCfg 16 7 0"),
        5,
        "channelCfg",
        "rxChannelEn",
    );
    check(&err_with(6, "adcCfg 3 1"), 6, "adcCfg", "numADCBits");
    check(
        &err_with(7, "adcbufCfg -1 1 1 1 1"),
        7,
        "adcbufCfg",
        "adcOutputFmt",
    );
    let e = err_with(8, "profileCfg 0 77 19 6 53 0 0 75 1 25x6 5500 0 0 30");
    check(&e, 8, "profileCfg", "numAdcSamples");
    assert!(matches!(e.kind, CfgErrorKind::BadNumber { .. }));
    let e = err_with(8, "profileCfg 0 nan 19 6 53 0 0 75 1 256 5500 0 0 30");
    check(&e, 8, "profileCfg", "startFreq");
}

#[test]
fn exact_argument_counts() {
    for (line, names) in [
        (
            5usize,
            ["rxChannelEn", "txChannelEn", "cascading"].as_slice(),
        ),
        (6, &["numADCBits", "adcOutputFmt"]),
        (
            7,
            &[
                "subFrameIdx",
                "adcOutputFmt",
                "SampleSwap",
                "ChanInterleave",
                "ChirpThreshold",
            ],
        ),
        (8, &["profileId"; 14]),
        (9, &["chirpStartIndex"; 8]),
        (12, &["chirpStartIndex"; 7]),
    ] {
        let toks: Vec<&str> = BASE[line - 1].split(' ').collect();
        let cmd = toks[0];
        assert_eq!(toks.len() - 1, names.len(), "{cmd}");
        // One argument short: the error names the first missing field.
        let short = toks[..toks.len() - 1].join(" ");
        let e = err_with(line, &short);
        assert_eq!(
            e.kind,
            CfgErrorKind::ArgCount {
                expected: names.len(),
                got: names.len() - 1
            },
            "{e}"
        );
        assert_eq!((e.line, e.command.as_str()), (line, cmd));
        assert!(!e.field.is_empty(), "{e}");
        if line <= 7 {
            assert_eq!(e.field, names[names.len() - 1]);
        }
        // One too many.
        let long = format!("{} 9", toks.join(" "));
        let e = err_with(line, &long);
        assert!(
            matches!(&e.kind, CfgErrorKind::ExtraArgs { expected, got, first_extra }
                if *expected == names.len() && *got == names.len() + 1 && first_extra == "9"),
            "{e}"
        );
        assert_eq!(e.line, line);
    }
    let e = err_with(8, "profileCfg 0 77 19 6 53 0 0 75 1 256 5500 0 0");
    assert_eq!(e.field, "rxGain");
}

#[test]
fn crlf_and_multiple_spaces() {
    let lf: RadarConfig = BASE.join("\n").parse().unwrap();
    let crlf: RadarConfig = (BASE.join("\r\n") + "\r\n").parse().unwrap();
    assert_eq!(lf, crlf);
    let spaced = text_with(
        8,
        "profileCfg   0    77  19   6 53 0 0 75 1 256 5500 0 0 30   ",
    );
    let spaced: RadarConfig = spaced.parse().unwrap();
    assert_eq!(spaced, lf);
    // Errors in a CRLF file name the same line.
    let bad = text_with(12, "frameCfg 0 2 182 0 30 1 0").replace('\n', "\r\n");
    let e = bad.parse::<RadarConfig>().unwrap_err();
    check(&e, 12, "frameCfg", "framePeriodicity");
}

#[test]
fn tab_is_not_a_separator() {
    let e = err_with(5, "channelCfg 15\t7 0");
    assert_eq!(e.kind, CfgErrorKind::Tab { column: 14 });
    assert_eq!((e.line, e.command.as_str()), (5, "channelCfg"));
    let e = err_with(5, "channelCfg\t15 7 0");
    assert_eq!(e.kind, CfgErrorKind::Tab { column: 11 });
    assert_eq!((e.line, e.command.as_str()), (5, "channelCfg"));
    assert!(e.to_string().contains("tab at column 11"), "{e}");
    // A tab in a comment is harmless.
    text_with(1, "%\tcomment with\ttabs")
        .parse::<RadarConfig>()
        .unwrap();
}

#[test]
fn line_and_token_limits() {
    // 256 bytes is accepted, 257 is not (trailing spaces count: the device reads bytes).
    let pad = |s: &str, n: usize| format!("{s}{}", " ".repeat(n - s.len()));
    let ok = text_with(13, &pad("lvdsStreamCfg -1 0 1 0", 256));
    ok.parse::<RadarConfig>().unwrap();
    let e = err_with(13, &pad("lvdsStreamCfg -1 0 1 0", 257));
    assert!(matches!(e.kind, CfgErrorKind::LineTooLong(_)), "{e}");
    assert_eq!((e.line, e.command.as_str()), (13, "lvdsStreamCfg"));
    // A long comment is an error too: the device would read its tail as a command.
    let e = err_with(1, &format!("%{}", "x".repeat(300)));
    assert!(matches!(e.kind, CfgErrorKind::LineTooLong(_)), "{e}");
    assert_eq!(e.line, 1);
    // 40 tokens are accepted, 41 are not.
    let tokens = |n: usize| {
        std::iter::once("guiMonitor".to_string())
            .chain((1..n).map(|i| (i % 10).to_string()))
            .collect::<Vec<_>>()
            .join(" ")
    };
    text_with(13, &tokens(40)).parse::<RadarConfig>().unwrap();
    let e = err_with(13, &tokens(41));
    assert!(matches!(e.kind, CfgErrorKind::LineTooLong(_)), "{e}");
    assert!(e.to_string().contains("41 tokens"), "{e}");
}

#[test]
fn duplicates_missing_and_unsupported() {
    let e = err_with(3, "adcCfg 2 1");
    // The second occurrence (line 6) is the one reported.
    assert_eq!((e.line, e.command.as_str()), (6, "adcCfg"));
    let e = err_with(11, "profileCfg 0 77 19 6 53 0 0 75 1 256 5500 0 0 30");
    check(&e, 11, "profileCfg", "profileId");
    let e = err_with(12, "% no frame");
    assert_eq!(
        (e.line, e.command.as_str(), &e.kind),
        (0, "frameCfg", &CfgErrorKind::Missing)
    );
    let e = err_with(13, "advFrameCfg 1 0 0 1 0");
    assert!(matches!(e.kind, CfgErrorKind::Unsupported(_)), "{e}");
    assert_eq!(e.line, 13);
    let e = err_with(4, "dfeDataOutputMode 3");
    check(&e, 4, "dfeDataOutputMode", "modeType");
}

#[test]
fn file_errors_name_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("bad.cfg");
    std::fs::write(&p, text_with(12, "frameCfg 0 2 182 0 30 1 0")).unwrap();
    let e = RadarConfig::from_file(&p).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.starts_with(&format!("{}:12: frameCfg.framePeriodicity:", p.display())),
        "{msg}"
    );
    std::fs::write(&p, b"sensorStop\n\xff\xfe\n").unwrap();
    let e = RadarConfig::from_file(&p).unwrap_err();
    assert_eq!(e.line, 2, "{e}");
    let e = RadarConfig::from_file(dir.path().join("absent.cfg")).unwrap_err();
    assert!(e.to_string().contains("absent.cfg"), "{e}");
}
