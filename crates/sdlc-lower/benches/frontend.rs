//! The whole front end (`sdlc_lower::compile`: lex, parse, expand, lower) on generated scenes
//! (`sdlc-benchgen`):
//!
//! - `many_N`: the statement mix of `shared/bench/gen_many.py N 16` (N = 512 gives about
//!   35 MB and 262k objects);
//! - `macro_G`: a macro-heavy scene, a few kilobytes of three-deep `use`s that expand to
//!   G × 1,024 objects, and its flat twin (`macro_heavy_flat`: the same statements written
//!   out, G × 75 KB).
//!
//! Before criterion runs, a table shows each stage (and the whole) from 1k to 1M objects, to
//! show that time and memory grow linearly. Each row runs in a fresh child process (this
//! binary, with `SDLC_BENCH_MEASURE` set), which first times the baseline over the row's
//! bytes and then the stage, and reports the stage's time, its ratio to the baseline's, and
//! VmHWM from `/proc/self/status` above the resident size before the stage (so no row
//! inherits another's heap, and the source itself is not counted). The baseline is the raw
//! logos lexer (`sdlc_lexer::Lexer`, logos plus the number reader) over the scene, and for a
//! macro row over its flat twin: the bytes the expansion stands for, so `MB/s` and `x lex`
//! of a macro row compare expanding the macros with reading the same statements written out.
//!
//! Stages: `lex` (the baseline itself), `parse` (the statements pulled one at a time and
//! dropped), `tree` (the parser collecting the whole AST, as `sdlc_parser::parse` does),
//! `lower` (expansion and lowering of an AST parsed before the clock starts), `compile` (the
//! whole front end, streaming), `check` (the same without origins, as `sdlc check`
//! compiles); for macro rows `expand` (the expander alone over an AST parsed before the
//! clock starts: what issue 12's "expands at ≥ 5 M objects/s" means), `compile`, `check`,
//! and `flat` (the whole front end over the flat twin). After the table, the goals' lines
//! say which row each goal reads. `SDLC_BENCH_N` sets the side of the main
//! scene (default 512); `SDLC_BENCH_QUICK=1` skips the 1M-object rows,
//! `SDLC_BENCH_TABLE_ONLY=1` skips criterion.
//!
//! Run: `cargo bench -p sdlc-lower --bench frontend`.

use criterion::{Criterion, Throughput, criterion_group};
use sdlc_benchgen::{macro_heavy, macro_heavy_flat, many};
use sdlc_span::SourceMap;
use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

fn sources(src: &[u8]) -> SourceMap {
    let mut sources = SourceMap::new();
    sources.add("bench.sdl", src.to_vec());
    sources
}

fn compile(sources: &SourceMap) -> (sdlc_ir::Scene, usize) {
    let (scene, diags) = sdlc_lower::compile(sources, sdlc_span::FileId(0), Path::new("."));
    (scene, diags.len())
}

/// `(VmRSS, VmHWM)` in bytes, when `/proc` has them.
fn memory() -> Option<(u64, u64)> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let field = |name: &str| -> Option<u64> {
        let line = status.lines().find(|l| l.starts_with(name))?;
        let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
        Some(kb * 1024)
    };
    Some((field("VmRSS:")?, field("VmHWM:")?))
}

/// The lexer alone over `src`: the baseline every stage is compared with.
fn lex_only(src: &[u8]) -> usize {
    sdlc_lexer::Lexer::new(black_box(src)).count()
}

/// Measures one case in this (fresh) process and prints one line: `spec` is
/// `many:SIDE:STAGE` or `macro:GRIDS:STAGE`.
fn child(spec: &str) {
    let mut parts = spec.split(':');
    let kind = parts.next().unwrap_or("");
    let size: usize = parts.next().and_then(|v| v.parse().ok()).unwrap_or(1);
    let stage = parts.next().unwrap_or("compile");
    // `flat`: the bytes the stage reads; `src`: the scene (the macro source for a macro row,
    // whose stage `flat` reads the flat twin instead).
    let (src, flat) = if kind == "macro" {
        (macro_heavy(size), macro_heavy_flat(size))
    } else {
        let s = many(size, 16);
        (s.clone(), s)
    };
    let input = if stage == "flat" { &flat } else { &src };
    let map = sources(input);
    let file = map.get(sdlc_span::FileId(0)).expect("the file");
    // `lower`, `expand`: on an AST parsed before the clock starts.
    let ast = matches!(stage, "lower" | "expand")
        .then(|| sdlc_parser::parse(sdlc_span::FileId(0), &src).0);
    // The baseline, best of three (it allocates nothing, so it leaves VmHWM alone).
    let mut base = f64::INFINITY;
    for _ in 0..3 {
        let t = Instant::now();
        black_box(lex_only(&flat));
        base = base.min(t.elapsed().as_secs_f64());
    }
    let before = memory().map_or(0, |m| m.0);
    let t = Instant::now();
    let items = match stage {
        "lex" => lex_only(&src),
        "parse" => {
            let mut it =
                sdlc_parser::statements_in(sdlc_span::FileId(0), &src, sdlc_parser::Dialect::Hill);
            let n = it.by_ref().count();
            black_box(it.finish());
            n
        }
        "tree" => {
            let (ast, diags) = sdlc_parser::parse(sdlc_span::FileId(0), &src);
            black_box(diags);
            let n = ast.stmts.len();
            std::mem::forget(ast);
            n
        }
        "lower" => {
            let ast = ast.as_ref().expect("parsed");
            let opts = sdlc_lower::Options::default();
            let (scene, diags) = sdlc_lower::lower_ast(ast, file, Path::new("."), &opts);
            black_box(diags);
            let n = scene.objects.len();
            std::mem::forget(scene);
            n
        }
        "expand" => {
            let ast = ast.as_ref().expect("parsed");
            let mut ex = sdlc_expand::Expander::new(ast, sdlc_expand::Limits::default());
            let mut objects = 0;
            for s in ex.by_ref() {
                if s.command().is_some_and(|c| c.keyword.is_object()) {
                    objects += 1;
                }
            }
            let (frames, diags) = ex.finish();
            assert!(diags.is_empty(), "{spec}: the scene must expand");
            std::mem::forget(frames);
            objects
        }
        _ => {
            // `check`: as `sdlc check` compiles, without origins.
            let opts = sdlc_lower::Options {
                origins: stage != "check",
                ..sdlc_lower::Options::default()
            };
            let (scene, diags) =
                sdlc_lower::compile_with(&map, sdlc_span::FileId(0), Path::new("."), &opts);
            assert!(
                !diags
                    .iter()
                    .any(|d| d.severity == sdlc_diag::Severity::Error),
                "{spec}: the scene must compile"
            );
            let n = scene.objects.len();
            std::mem::forget(scene);
            n
        }
    };
    let secs = t.elapsed().as_secs_f64();
    // Peak resident memory of the run above what was resident before it.
    let peak = memory().map_or(0, |m| m.1).saturating_sub(before);
    println!("{} {items} {secs} {base} {peak}", flat.len());
}

/// The scaling table: each case in a child process, so peak memory is that case's alone.
fn linearity() {
    let Ok(exe) = std::env::current_exe() else {
        return;
    };
    let quick = std::env::var_os("SDLC_BENCH_QUICK").is_some();
    println!("front end by stage (one run per row, each in a fresh process; `x lex` is the");
    println!("stage's time over the lexer's on the same bytes in the same process; for the");
    println!(
        "macro rows MB and the lexer are those of the flat twin, the statements written out):"
    );
    println!(
        "{:>20} {:>8} {:>9} {:>8} {:>8} {:>7} {:>9} {:>8} {:>8}",
        "scene, stage", "MB", "items", "s", "MB/s", "x lex", "ns/item", "peak MB", "x source"
    );
    let mut cases: Vec<String> = [32, 100, 316, 512, 1000]
        .iter()
        .filter(|&&n| !(quick && n > 512))
        .flat_map(|n| {
            ["lex", "parse", "tree", "lower", "compile", "check"]
                .map(|stage| format!("many:{n}:{stage}"))
        })
        .collect();
    // 900 grids (921,600 objects) stay under the expansion limit of 10 million.
    cases.extend(
        [2, 16, 160, 900]
            .iter()
            .filter(|&&g| !(quick && g > 160))
            .flat_map(|g| {
                ["expand", "compile", "check", "flat"].map(|stage| format!("macro:{g}:{stage}"))
            }),
    );
    // (spec, objects, seconds, bytes) of every row, for the goals below.
    let mut rows: Vec<(String, f64, f64, f64)> = Vec::new();
    for spec in cases {
        let out = std::process::Command::new(&exe)
            .env("SDLC_BENCH_MEASURE", &spec)
            .output();
        let Ok(out) = out else {
            continue;
        };
        let text = String::from_utf8_lossy(&out.stdout);
        let v: Vec<f64> = text
            .split_whitespace()
            .filter_map(|w| w.parse().ok())
            .collect();
        let [bytes, items, secs, base, peak] = v[..] else {
            println!("{spec}: no result");
            continue;
        };
        rows.push((spec.clone(), items, secs, bytes));
        let label = spec.replacen(':', "_", 1).replace(':', " ");
        println!(
            "{label:>20} {:>8.2} {items:>9} {secs:>8.3} {:>8.1} {:>7.2} {:>9.0} {:>8.1} {:>8.2}",
            bytes / 1e6,
            bytes / 1e6 / secs,
            secs / base,
            secs * 1e9 / items.max(1.0),
            peak / 1e6,
            peak / bytes
        );
    }
    goals(&rows);
}

/// Where issue 12's in-process goals stand, from the table's largest rows. The macro goal
/// ("a macro-heavy scene expands at ≥ 5 M objects/s") is the expansion itself: the `expand`
/// row (the expander over a parsed AST); the whole `check` of the same scene (parse, expand
/// and lower each of its objects) is printed beside it, with no goal of its own.
fn goals(rows: &[(String, f64, f64, f64)]) {
    let last = |kind: &str, stage: &str| {
        rows.iter()
            .filter(|(spec, ..)| spec.starts_with(kind) && spec.ends_with(&format!(":{stage}")))
            .max_by(|a, b| a.1.total_cmp(&b.1))
    };
    println!("issue 12, in process:");
    if let Some((spec, objects, secs, _)) = last("macro:", "expand") {
        println!(
            "  macro-heavy expansion (goal >= 5 M objects/s): {:.1} M objects/s ({spec}, the expander alone)",
            objects / secs / 1e6
        );
    }
    if let Some((spec, objects, secs, _)) = last("macro:", "check") {
        println!(
            "  whole check of that scene (parse, expand, lower; no goal): {:.2} M objects/s ({spec})",
            objects / secs / 1e6
        );
    }
    if let Some((spec, _, secs, bytes)) = last("many:512", "check") {
        println!(
            "  check front end, in process (the goal, >= 100 MB/s, is the process: process.py): {:.1} MB/s ({spec})",
            bytes / secs / 1e6
        );
    }
}

fn bench(c: &mut Criterion) {
    let n: usize = std::env::var("SDLC_BENCH_N")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(512);
    let src = many(n, 16);
    let map = sources(&src);
    let (scene, diags) = compile(&map);
    assert_eq!(diags, 0, "the generated scene must be valid");
    assert_eq!(scene.objects.len(), n * n + 16 + 3);
    drop(scene);
    let mut g = c.benchmark_group(format!("compile many_{n} ({} bytes)", src.len()));
    g.throughput(Throughput::Bytes(src.len() as u64));
    g.sample_size(10);
    g.bench_function("compile", |b| {
        b.iter_with_large_drop(|| compile(black_box(&map)))
    });
    g.finish();
    drop(map);

    let src = macro_heavy(160);
    let map = sources(&src);
    let (mut scene, diags) = compile(&map);
    assert_eq!(diags, 0);
    let objects = scene.objects.len();
    // The flat twin is the same scene, origins aside: the table's macro rows compare like
    // with like.
    let (mut flat, diags) = compile(&sources(&macro_heavy_flat(160)));
    assert_eq!(diags, 0);
    scene.origins = sdlc_ir::Origins::default();
    flat.origins = sdlc_ir::Origins::default();
    assert!(scene == flat, "the flat twin must lower to the same scene");
    drop((scene, flat));
    let mut g = c.benchmark_group(format!(
        "compile macro-heavy ({} bytes, {objects} objects)",
        src.len()
    ));
    g.throughput(Throughput::Elements(objects as u64));
    g.sample_size(10);
    g.bench_function("compile", |b| {
        b.iter_with_large_drop(|| compile(black_box(&map)))
    });
    g.finish();
}

criterion_group!(benches, bench);

fn main() {
    if let Ok(spec) = std::env::var("SDLC_BENCH_MEASURE") {
        child(&spec);
        return;
    }
    linearity();
    if std::env::var_os("SDLC_BENCH_TABLE_ONLY").is_some() {
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
