//! Compiles an SDL file and renders it (for profiling the renderer without the CLI):
//! `cargo run --release -p sdlc-render --example render_sdl -- scene.sdl out.png [W H]`;
//! `THREADS` (default 2) and `REPS` (extra timed runs, best reported) from the environment.

use std::path::Path;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let Some(input) = args.get(1) else {
        eprintln!("usage: render_sdl SCENE.sdl OUT.png [W H]");
        return;
    };
    let out = args.get(2).cloned().unwrap_or_else(|| "out.png".into());
    let w = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(640);
    let h = args.get(4).and_then(|s| s.parse().ok()).unwrap_or(480);
    let Ok(bytes) = std::fs::read(input) else {
        eprintln!("cannot read {input}");
        return;
    };
    let mut map = sdlc_span::SourceMap::new();
    let id = map.add(input.clone(), bytes);
    let base = Path::new(input).parent().unwrap_or(Path::new("."));
    let (scene, diags) = sdlc_lower::compile(&map, id, base);
    if diags.iter().any(|d| d.is_error()) {
        eprintln!("{input}: {diags:?}");
        return;
    }
    let threads = std::env::var("THREADS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(2);
    let reps: usize = std::env::var("REPS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    let opts = sdlc_render::RenderOptions {
        width: w,
        height: h,
        threads,
        ..Default::default()
    };
    let mut best = f64::INFINITY;
    for _ in 0..reps {
        if let Ok(r) = sdlc_render::render(&scene, &opts, base, &|_| {}) {
            best = best.min(r.trace_seconds);
        }
    }
    match sdlc_render::render(&scene, &opts, base, &|_| {}) {
        Ok(r) => {
            println!(
                "trace {:.3}s (best of more: {best:.3}s) prepare {:.3}s  primary {} shadow {} reflected {} refracted {}",
                r.trace_seconds,
                r.prepare_seconds,
                r.stats.primary,
                r.stats.shadow,
                r.stats.reflected,
                r.stats.refracted
            );
            if let Err(e) =
                image::save_buffer(&out, &r.image.rgb, w, h, image::ExtendedColorType::Rgb8)
            {
                eprintln!("cannot write {out}: {e}");
            }
        }
        Err(d) => eprintln!("{d:?}"),
    }
}
