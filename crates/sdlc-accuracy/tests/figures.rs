//! The figures, drawn from the fixed tables in `tests/figures/` (data files in the format
//! `time-vs-error` and `tessellation` write, holding the 2026-12-17 tables of
//! docs/accuracy.md and docs/tessellation.md): each SVG parses, holds every series (its
//! legend entry and its markers), POV-Ray's four points carry their flags, and no two texts
//! overlap. A snapshot keeps the texts and the element counts by colour (not pixels).

use sdlc_accuracy::{data, harness, tessellation};
use std::collections::BTreeMap;
use std::path::Path;

fn fixture(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/figures")
        .join(name)
}

/// A text of the SVG with its estimated box (0.64 em a character, as the figures assume).
#[derive(Debug)]
struct Text {
    text: String,
    rotated: bool,
    x0: f64,
    y0: f64,
    x1: f64,
    y1: f64,
}

fn attr(n: &roxmltree::Node, name: &str) -> f64 {
    n.attribute(name)
        .and_then(|v| v.parse().ok())
        .unwrap_or(f64::NAN)
}

fn texts(doc: &roxmltree::Document) -> Vec<Text> {
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| {
            let text = n.text().unwrap_or_default().trim().to_string();
            let (x, y, size) = (attr(&n, "x"), attr(&n, "y"), attr(&n, "font-size"));
            let w = text.chars().count() as f64 * 0.64 * size;
            let (x0, x1) = match n.attribute("text-anchor") {
                Some("middle") => (x - w / 2.0, x + w / 2.0),
                Some("end") => (x - w, x),
                _ => (x, x + w),
            };
            let (y0, y1) = match n.attribute("dy") {
                Some("0.76em") => (y, y + size),
                Some("-0.5ex") => (y - size, y),
                _ => (y - size / 2.0, y + size / 2.0),
            };
            Text {
                text,
                rotated: n.attribute("transform").is_some(),
                x0,
                y0,
                x1,
                y1,
            }
        })
        .collect()
}

/// Element counts by tag and colour (fill, else stroke).
fn colours(doc: &roxmltree::Document) -> BTreeMap<String, usize> {
    let mut m = BTreeMap::new();
    for n in doc.descendants().filter(|n| n.is_element()) {
        let tag = n.tag_name().name();
        if matches!(tag, "svg" | "text") {
            continue;
        }
        let fill = n.attribute("fill").filter(|f| *f != "none");
        let colour = fill.or(n.attribute("stroke")).unwrap_or("-");
        *m.entry(format!("{tag} {colour}")).or_insert(0) += 1;
    }
    m
}

/// Parses `svg`, checks that no two horizontal texts overlap and returns the summary.
fn check(name: &str, svg: &str, must_have: &[&str]) -> String {
    let doc = match roxmltree::Document::parse(svg) {
        Ok(d) => d,
        Err(e) => panic!("{name}: the SVG does not parse: {e}"),
    };
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    let t = texts(&doc);
    let all: Vec<&str> = t.iter().map(|t| t.text.as_str()).collect();
    for m in must_have {
        assert!(all.contains(m), "{name}: no text `{m}` in {all:?}");
    }
    let flat: Vec<&Text> = t.iter().filter(|t| !t.rotated).collect();
    for (i, a) in flat.iter().enumerate() {
        for b in &flat[i + 1..] {
            let overlap = a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1;
            assert!(!overlap, "{name}: `{}` overlaps `{}`", a.text, b.text);
        }
    }
    let mut s = String::from("texts:\n");
    for t in &t {
        s.push_str(&format!("  {}\n", t.text));
    }
    s.push_str("elements:\n");
    for (k, v) in colours(&doc) {
        s.push_str(&format!("  {k}: {v}\n"));
    }
    s
}

#[test]
fn accuracy_figure_holds_every_series() {
    let d: harness::Data = match data::load(&fixture("accuracy-data.json")) {
        Ok(d) => d,
        Err(e) => panic!("{e}"),
    };
    let report = &d.reports[0];
    let fig = harness::figure(&harness::stem(report), report);
    let svg = match sdlc_accuracy::plot::svg(&fig) {
        Ok(s) => s,
        Err(e) => panic!("{e}"),
    };
    let mut must: Vec<&str> = fig.panels[0]
        .series
        .iter()
        .map(|s| s.name.as_str())
        .collect();
    must.extend(["-A", "+A0.3 +AM1 +R3", "+A0.1 +AM2 +R3", "+A0.05 +AM2 +R4"]);
    must.extend(["Pareto front of sdlc", "Pareto front of POV-Ray"]);
    must.extend(["trace time (s)", "mean FLIP (0 = identical)", "0.01"]);
    assert_eq!(
        fig.panels[0].series.len(),
        4,
        "uniform, adaptive, +centre, POV-Ray"
    );
    let summary = check("accuracy", &svg, &must);
    // Four POV-Ray triangles a panel, and the legend's.
    assert!(summary.contains("polygon #0072B2: 13\n"), "{summary}");
    insta::assert_snapshot!("accuracy_whitted", summary);
}

#[test]
fn tessellation_figure_holds_every_series() {
    let d: tessellation::Data = match data::load(&fixture("tessellation-data.json")) {
        Ok(d) => d,
        Err(e) => panic!("{e}"),
    };
    let fig = tessellation::figure(&d.reports, d.spp);
    let svg = match sdlc_accuracy::plot::svg(&fig) {
        Ok(s) => s,
        Err(e) => panic!("{e}"),
    };
    let must = [
        "sphere meshes (label: triangles)",
        "torus meshes (label: triangles)",
        "teapot meshes (label: triangles)",
        "sphere analytic, at its 4-spp noise",
        "teapot reference mesh, at its 4-spp noise",
        "teapot stated bound",
        "triangles",
    ];
    let summary = check("tessellation", &svg, &must);
    insta::assert_snapshot!("tessellation", summary);
}

#[test]
fn data_files_round_trip() {
    let d: harness::Data = match data::load(&fixture("accuracy-data.json")) {
        Ok(d) => d,
        Err(e) => panic!("{e}"),
    };
    let dir = std::env::temp_dir().join(format!("sdlc-figures-{}", std::process::id()));
    assert!(std::fs::create_dir_all(&dir).is_ok());
    let path = dir.join("a.json");
    assert_eq!(data::save(&path, &d), Ok(()));
    let back: Result<harness::Data, String> = data::load(&path);
    let written = harness::redraw(&d, &dir);
    let svg_ok = std::fs::read_to_string(dir.join("accuracy-whitted.svg")).is_ok();
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(back, Ok(d));
    assert_eq!(written, Ok(vec!["accuracy-whitted.svg".to_string()]));
    assert!(svg_ok);
    let bad: Result<harness::Data, String> = data::load(&fixture("missing.json"));
    assert!(bad.is_err());
}
