//! Tests of the figures: they render, and the conventions they share hold.

use super::*;

fn rows() -> Vec<ResultRow> {
    let mut v = Vec::new();
    for f in 0..20u64 {
        for (m, err) in [("doppler-argmax", 0.012), ("radartrack", 0.002)] {
            let est =
                (m == "doppler-argmax" || f % 7 != 3).then_some(0.2 + err * ((f % 5) as f64 - 2.0));
            v.push(ResultRow {
                scene: "demo".into(),
                category: "speed".into(),
                label: "demo".into(),
                platform: "ugv".into(),
                frame: f,
                t_s: 0.1 * f as f64,
                truth_speed_m_s: 0.2,
                truth_vx_m_s: 0.0,
                truth_vy_m_s: 0.2,
                truth_vz_m_s: 0.0,
                truth_heading_rad: 0.0,
                method: m.into(),
                speed_m_s: est,
                vx_m_s: None,
                vy_m_s: None,
                vz_m_s: None,
                heading_rad: None,
                n_static: Some(3),
                status: if est.is_some() {
                    crate::results::RowStatus::Ok
                } else {
                    crate::results::RowStatus::NoEstimate("no".into())
                },
                crb_speed_m_s: Some(1e-4),
                sigma_speed_m_s: None,
                snr_db: Some(20.0),
                mocap_speed_m_s: None,
                dspeed_dvz: None,
            });
        }
    }
    // One wild estimate: it must be marked at the edge, not stretch the axis.
    v[5].speed_m_s = Some(20.0);
    v
}

/// The text elements of an SVG as (x, width of the figure, content). plotters' SVG backend
/// writes each text as `<text x=".." …>` + newline + the escaped content + newline + `</text>`,
/// so the content is taken between the tags and trimmed (not matched as `>name<`).
fn svg_texts(svg: &str) -> (f64, Vec<(f64, String)>) {
    let attr = |tag: &str, name: &str| -> f64 {
        let key = format!(" {name}=\"");
        let i = tag.find(&key).unwrap_or_else(|| panic!("{name} in {tag}")) + key.len();
        tag[i..i + tag[i..].find('"').unwrap()].parse().unwrap()
    };
    let head = &svg[..svg.find('>').unwrap()];
    let width = attr(head, "width");
    let mut out = Vec::new();
    let mut rest = svg;
    while let Some(i) = rest.find("<text ") {
        rest = &rest[i..];
        let open = rest.find('>').unwrap();
        let close = rest.find("</text>").unwrap();
        out.push((
            attr(&rest[..open], "x"),
            rest[open + 1..close].trim().to_string(),
        ));
        rest = &rest[close..];
    }
    (width, out)
}

#[test]
fn figures_render_to_svg_and_png() {
    let dir = tempfile::tempdir().unwrap();
    let rows = rows();
    let methods = crate::report::methods(&rows);
    let mut files = error_boxplot(dir.path(), &rows, &methods).unwrap();
    let groups: Vec<RowGroup> = vec![("all".into(), Box::new(|_: &ResultRow| true))];
    files.extend(mae_bars(dir.path(), "bars", "MAE", "group", &rows, &methods, &groups).unwrap());
    files.extend(time_series(dir.path(), "demo", &rows, &methods).unwrap());
    assert_eq!(files.len(), 6);
    for f in files {
        let bytes = std::fs::read(&f).unwrap();
        assert!(
            bytes.len() > 1000,
            "{} is {} bytes",
            f.display(),
            bytes.len()
        );
        if f.extension().unwrap() == "svg" {
            let s = String::from_utf8(bytes).unwrap();
            assert!(s.contains("<svg"), "{}", f.display());
            let (width, texts) = svg_texts(&s);
            let legend_x0 = width - f64::from(LEGEND_W);
            let boxplot = f.to_string_lossy().contains("error_boxplot");
            for m in &methods {
                let named: Vec<f64> = texts
                    .iter()
                    .filter(|(_, t)| t == m)
                    .map(|&(x, _)| x)
                    .collect();
                // The legend names each method once, in its own column right of the data.
                let in_legend = named.iter().filter(|&&x| x >= legend_x0).count();
                assert_eq!(in_legend, 1, "{m} in the legend of {}", f.display());
                // Elsewhere a method is named only by the box plot, once, under its box on the
                // axis; the bars are labelled by group and the series by the legend alone.
                let elsewhere = named.len() - in_legend;
                assert_eq!(
                    elsewhere,
                    usize::from(boxplot),
                    "{m} outside the legend of {}",
                    f.display()
                );
            }
        } else {
            assert_eq!(&bytes[1..4], b"PNG");
        }
    }
}

#[test]
fn bars_of_groups_without_frames_are_not_drawn() {
    let dir = tempfile::tempdir().unwrap();
    let rows = rows();
    let methods = crate::report::methods(&rows);
    let groups: Vec<RowGroup> = vec![("none".into(), Box::new(|_: &ResultRow| false))];
    let files = mae_bars(dir.path(), "bars", "MAE", "group", &rows, &methods, &groups).unwrap();
    assert!(files.is_empty());
}

#[test]
fn every_built_in_method_has_its_own_colour_and_marker() {
    let names = egoradar_estimator::METHOD_NAMES;
    for (i, a) in names.iter().enumerate() {
        for b in &names[i + 1..] {
            assert_ne!(method_colour(a), method_colour(b), "{a} and {b}");
            assert_ne!(method_marker(a), method_marker(b), "{a} and {b}");
        }
    }
    // Stable for external names too.
    assert_eq!(method_colour("my-ext"), method_colour("my-ext"));
}

#[test]
fn log_ranges_hold_their_values_with_room() {
    let (lo, hi) = log_range([2e-4, 3e-2]).unwrap();
    assert!(lo <= 1e-4 && hi >= 6e-2, "{lo} {hi}");
    assert!(log_range([0.0, f64::NAN]).is_none());
    assert_eq!(speed_tick(&1e-4), "1e-4");
    assert_eq!(speed_tick(&0.01), "0.01");
}

/// A method with no estimate in a scene is named "(none)" in the time series' legend;
/// the others keep their plain names.
#[test]
fn a_method_without_an_estimate_says_so_in_the_series_legend() {
    let dir = tempfile::tempdir().unwrap();
    let mut rows = rows();
    let methods = crate::report::methods(&rows);
    let silent = methods[0].clone();
    for r in rows.iter_mut().filter(|r| r.method == silent) {
        r.speed_m_s = None;
        r.status = crate::results::RowStatus::NoEstimate("too few static points".into());
    }
    let files = time_series(dir.path(), "demo", &rows, &methods).unwrap();
    let svg = files
        .iter()
        .find(|f| f.extension().unwrap() == "svg")
        .unwrap();
    let (_, texts) = svg_texts(&std::fs::read_to_string(svg).unwrap());
    let has = |t: &str| texts.iter().filter(|(_, x)| x == t).count();
    assert_eq!(has(&format!("{silent} (none)")), 1, "{texts:?}");
    assert_eq!(has(&silent), 0);
    for m in &methods[1..] {
        assert_eq!(has(m), 1, "{m}");
    }
}
