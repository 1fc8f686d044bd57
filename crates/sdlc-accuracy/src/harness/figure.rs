//! The figures of the harness: per scene, mean FLIP against trace and CPU time and RMSE
//! against trace time, one series per kind of setting.

use super::{Data, POV_SETTINGS, Row, SceneReport};
use crate::plot::{self, Figure, Front, Join, Marker, Panel, Point, Series};
use std::path::Path;

/// What a panel puts on an axis.
type Axis = fn(&Row) -> f64;

/// The series of the figures: kind of row, legend text, colour, marker (Okabe–Ito colours,
/// which stay apart for colour-blind readers).
const LOOKS: [(&str, &str, [u8; 3], Marker); 4] = [
    (
        "uniform",
        "sdlc uniform (label: spp)",
        [213, 94, 0],
        Marker::Circle,
    ),
    (
        "adaptive",
        "sdlc adaptive, corners (label: threshold, depth)",
        [230, 159, 0],
        Marker::Square,
    ),
    (
        "adaptive+c",
        "sdlc adaptive + pixel centres",
        [0, 158, 115],
        Marker::Diamond,
    ),
    (
        "pov",
        "POV-Ray (label: its AA flags)",
        [0, 114, 178],
        Marker::Triangle,
    ),
];

/// A point's label: the spp of a uniform setting, threshold and depth of an adaptive one,
/// POV-Ray's flags.
fn point_label(r: &Row) -> String {
    if r.kind == "pov" {
        return POV_SETTINGS
            .iter()
            .find(|(name, _)| *name == r.setting)
            .map_or(r.setting.clone(), |(_, flags)| flags.to_string());
    }
    r.setting
        .trim_end_matches(" spp")
        .trim_start_matches("adaptive ")
        .trim_end_matches(" +c")
        .to_string()
}

/// The figure of one scene: mean FLIP against trace time and against CPU time, RMSE against
/// trace time.
pub fn figure(stem: &str, report: &SceneReport) -> Figure {
    // The known kinds first, then any other (a new sampler or filter) in a colour and marker
    // of its own, so that no measured row is left out.
    let mut looks: Vec<(String, String, [u8; 3], Marker)> = LOOKS
        .iter()
        .map(|&(k, n, c, m)| (k.to_string(), n.to_string(), c, m))
        .collect();
    // As many looks as kinds the harness makes beyond LOOKS (uniform Sobol, two filters,
    // Sobol refinement with and without the neighbour test), so that no two series share one.
    let extra: [([u8; 3], Marker); 6] = [
        ([204, 121, 167], Marker::Cross),
        ([86, 180, 233], Marker::Circle),
        ([0, 0, 0], Marker::Square),
        ([140, 100, 40], Marker::Diamond),
        ([110, 110, 110], Marker::Triangle),
        ([0, 90, 60], Marker::Cross),
    ];
    for r in &report.rows {
        if !looks.iter().any(|l| l.0 == r.kind) {
            let (c, m) = extra[(looks.len() - LOOKS.len()) % extra.len()];
            looks.push((r.kind.clone(), format!("{} {}", r.engine, r.kind), c, m));
        }
    }
    let panel = |title: &str, x_label: &str, y_label: &str, x: Axis, y: Axis| Panel {
        title: format!("{stem}: {title}"),
        x_label: x_label.into(),
        y_label: y_label.into(),
        series: looks
            .iter()
            .map(|(kind, name, colour, marker)| {
                let rows: Vec<&Row> = report.rows.iter().filter(|r| r.kind == *kind).collect();
                let pov = kind == "pov";
                Series {
                    name: name.clone(),
                    colour: *colour,
                    marker: *marker,
                    // sdlc's series are sweeps of one knob, so joined; POV-Ray's are four modes.
                    line: if pov { Join::None } else { Join::ByX },
                    group: rows.first().map(|r| r.engine.clone()),
                    challenger: pov,
                    points: rows
                        .iter()
                        .map(|r| Point {
                            x: x(r),
                            y: y(r),
                            label: point_label(r),
                        })
                        .collect(),
                }
            })
            .filter(|s| !s.points.is_empty())
            .collect(),
    };
    Figure {
        panels: vec![
            panel(
                "mean FLIP against trace time",
                "trace time (s)",
                "mean FLIP (0 = identical)",
                |r| r.trace_s,
                |r| r.errors.flip,
            ),
            panel(
                "mean FLIP against CPU time",
                "CPU time, all threads (s)",
                "mean FLIP (0 = identical)",
                |r| r.cpu_s,
                |r| r.errors.flip,
            ),
            panel(
                "RMSE against trace time",
                "trace time (s)",
                "RMSE of linear colour (0–1)",
                |r| r.trace_s,
                |r| r.errors.rmse,
            ),
        ],
        fronts: vec![
            Front {
                group: "sdlc".into(),
                name: "Pareto front of sdlc".into(),
                colour: [60, 60, 60],
            },
            Front {
                group: "POV-Ray".into(),
                name: "Pareto front of POV-Ray".into(),
                colour: [0, 114, 178],
            },
        ],
        beats: Some(
            "ringed, dotted to it: the fastest sdlc point beating a POV-Ray point (less time, error no higher)"
                .into(),
        ),
        panel_width: 520,
        panel_height: 440,
    }
}

/// The file stem of a report's scene (`whitted` for `../shared/bench/whitted.sdl`).
pub fn stem(report: &SceneReport) -> String {
    Path::new(&report.scene)
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// Draws the figure of `report` into `out_dir`; returns its file name.
pub fn write_figure(out_dir: &Path, report: &SceneReport) -> Result<String, String> {
    let stem = stem(report);
    let name = format!("accuracy-{stem}.svg");
    let svg = plot::svg(&figure(&stem, report))?;
    let path = out_dir.join(&name);
    std::fs::write(&path, svg).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    Ok(name)
}

/// Redraws every figure of a data file into `out_dir`; returns the files written.
pub fn redraw(data: &Data, out_dir: &Path) -> Result<Vec<String>, String> {
    data.reports
        .iter()
        .filter(|r| !r.rows.is_empty())
        .map(|r| write_figure(out_dir, r))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::super::testing::row;
    use super::*;

    #[test]
    fn every_kind_of_row_gets_a_series() {
        let rep = SceneReport {
            scene: "scenes/a.sdl".into(),
            rows: vec![
                row("uniform", 0.2, 0.003),
                row("pov", 1.0, 0.004),
                row("mitchell", 0.3, 0.002),
            ],
            notes: vec![],
            plot: None,
        };
        assert_eq!(stem(&rep), "a");
        let fig = figure("a", &rep);
        let names: Vec<&str> = fig.panels[0]
            .series
            .iter()
            .map(|s| s.name.as_str())
            .collect();
        assert_eq!(
            names,
            [
                "sdlc uniform (label: spp)",
                "POV-Ray (label: its AA flags)",
                "sdlc mitchell"
            ]
        );
        let groups: Vec<Option<&str>> = fig.panels[0]
            .series
            .iter()
            .map(|s| s.group.as_deref())
            .collect();
        assert_eq!(groups, [Some("sdlc"), Some("POV-Ray"), Some("sdlc")]);
    }
}
