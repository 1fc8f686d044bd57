//! What `render` reports about a finished render on standard error: the summary line and
//! `--stats` (a table, or one JSON object for scripts).

use crate::args::RenderArgs;
use crate::output;
use sdlc_render::RenderOutput;
use std::path::Path;

/// `--stats json`: one object on one line (the last of stderr), with the part's region when
/// there is one, so a driver of many parts can add up rays and times. `width`/`height` are the
/// whole image's.
pub(super) fn stats_json(
    out: &RenderOutput,
    total: f64,
    args: &RenderArgs,
    threads: usize,
    region: Option<sdlc_render::Region>,
) -> String {
    let s = out.stats;
    let threads = match threads {
        0 => std::thread::available_parallelism().map_or(1, usize::from),
        n => n,
    };
    let mut v = serde_json::json!({
        "width": args.width,
        "height": args.height,
        "threads": threads,
        "samples": s.primary,
        "rays": {
            "primary": s.primary,
            "shadow": s.shadow,
            "reflected": s.reflected,
            "refracted": s.refracted,
        },
        "prepare_seconds": out.prepare_seconds,
        "trace_seconds": out.trace_seconds,
        "total_seconds": total,
    });
    if let Some(r) = region {
        v["region"] = serde_json::json!({ "x0": r.x0, "y0": r.y0, "x1": r.x1, "y1": r.y1 });
    }
    if let Some((k, n)) = args.tile {
        v["tile"] = serde_json::json!({ "index": k, "count": n });
    }
    v.to_string()
}

pub(super) fn summary_line(
    args: &RenderArgs,
    path: &Path,
    out: &RenderOutput,
    total: f64,
) -> String {
    let s = out.stats;
    format!(
        "rendered {} {}x{} {} in {total:.2} s (prepare {:.2} s, trace {:.2} s): {} primary, {} shadow, {} reflected, {} refracted rays",
        if output::is_stdout(path) {
            "<stdout>".to_string()
        } else {
            path.display().to_string()
        },
        out.image.width,
        out.image.height,
        match (args.quality, args.adaptive) {
            // Primary rays per pixel, averaged: what the adaptive sampler ended up spending.
            (Some(q), _) => format!(
                "quality {q} ({:.1} spp)",
                s.primary as f64 / (f64::from(out.image.width) * f64::from(out.image.height))
            ),
            (None, Some(t)) => format!(
                "adaptive {t} ({:.1} spp)",
                s.primary as f64 / (f64::from(out.image.width) * f64::from(out.image.height))
            ),
            (None, None) => format!("{} spp", args.spp),
        },
        out.prepare_seconds,
        out.trace_seconds,
        s.primary,
        s.shadow,
        s.reflected,
        s.refracted,
    )
}

pub(super) fn stats_table(out: &RenderOutput, total: f64) -> String {
    let s = out.stats;
    let pixels = (u64::from(out.image.width) * u64::from(out.image.height)).max(1) as f64;
    let all = s.primary + s.shadow + s.reflected + s.refracted;
    let mut t = format!("{:<10} {:>14} {:>10}\n", "rays", "count", "per pixel");
    for (name, n) in [
        ("primary", s.primary),
        ("shadow", s.shadow),
        ("reflected", s.reflected),
        ("refracted", s.refracted),
        ("total", all),
    ] {
        t.push_str(&format!("{name:<10} {n:>14} {:>10.2}\n", n as f64 / pixels));
    }
    let rate = if out.trace_seconds > 0.0 {
        format!(", {:.0} rays/s", all as f64 / out.trace_seconds)
    } else {
        String::new()
    };
    t.push_str(&format!(
        "time: prepare {:.2} s, trace {:.2} s, total {total:.2} s{rate}\n",
        out.prepare_seconds, out.trace_seconds
    ));
    t
}
