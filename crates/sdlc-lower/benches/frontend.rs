//! The whole front end (`sdlc_lower::compile`: lex, parse, expand, lower) on generated scenes.
//!
//! - `many_N`: the statement mix of `shared/bench/gen_many.py N 16` (N = 512 gives about
//!   35 MB and 262k objects), regenerated here in Rust so the benchmark stands alone;
//! - `macro`: a macro-heavy scene, a few kilobytes that expand to about a million statements.
//!
//! Before criterion runs, a table shows time and peak memory from 1k to 1M objects, to show
//! that both grow linearly: each row runs in a fresh child process (this binary, with
//! `SDLC_BENCH_MEASURE` set) and reports VmHWM from `/proc/self/status` above the resident
//! size before the run, so no row inherits another's heap. The parser alone is measured too,
//! since its AST is most of the memory. `SDLC_BENCH_N` sets the side of the main scene (default 512);
//! `SDLC_BENCH_QUICK=1` skips the 1M-object row.
//!
//! Run: `cargo bench -p sdlc-lower --bench frontend`.

use criterion::{Criterion, Throughput, criterion_group};
use sdlc_span::SourceMap;
use std::fmt::Write;
use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

#[path = "../../sdlc-parser/benches/common/gen_many.rs"]
mod gen_many;
use gen_many::many;

/// A macro-heavy scene: `grids` uses of a 32×32 grid of cells, each cell 5 statements, with
/// a material change between grids: about 6.3k expanded statements per grid.
fn macro_heavy(grids: usize) -> Vec<u8> {
    let mut s = String::from("light 10 10 10 1 1 1\n");
    s.push_str(
        "def cell { push translate 0.1 0 0 scale 0.04 0.04 0.04 sphere pop translate 0.1 0 0 }\n",
    );
    s.push_str("def row { push");
    for _ in 0..32 {
        s.push_str(" use cell");
    }
    s.push_str(" pop translate 0 0.1 0 }\n");
    s.push_str("def grid { push");
    for _ in 0..32 {
        s.push_str(" use row");
    }
    s.push_str(" pop translate 0 0 0.1 }\n");
    for g in 0..grids {
        let _ = writeln!(
            s,
            "diffuse {:.3} 0.5 0.5 use grid",
            (g % 100) as f64 / 100.0
        );
    }
    s.into_bytes()
}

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

/// Measures one case in this (fresh) process and prints one line: `spec` is
/// `many:SIDE` or `macro:GRIDS`, with `:parse` to run the parser alone.
fn child(spec: &str) {
    let mut parts = spec.split(':');
    let kind = parts.next().unwrap_or("");
    let size: usize = parts.next().and_then(|v| v.parse().ok()).unwrap_or(1);
    let mode = parts.next().unwrap_or("");
    let src = if kind == "macro" {
        macro_heavy(size)
    } else {
        many(size, 16)
    };
    let map = sources(&src);
    // `lower`: expansion and lowering alone, on an AST parsed before the clock starts.
    let ast = (mode == "lower").then(|| sdlc_parser::parse(sdlc_span::FileId(0), &src).0);
    let before = memory().map_or(0, |m| m.0);
    let t = Instant::now();
    let (objects, diags) = if let Some(ast) = &ast {
        let file = map.get(sdlc_span::FileId(0)).expect("the file");
        let opts = sdlc_lower::Options::default();
        let (scene, diags) = sdlc_lower::lower_ast(ast, file, Path::new("."), &opts);
        let n = scene.objects.len();
        std::mem::forget(scene);
        (n, diags.len())
    } else if mode == "parse" {
        let (ast, diags) = sdlc_parser::parse(sdlc_span::FileId(0), &src);
        (ast.stmts.len(), diags.len())
    } else {
        let (scene, diags) = compile(&map);
        (scene.objects.len(), diags)
    };
    let secs = t.elapsed().as_secs_f64();
    // Peak resident memory of the run above the source held in memory before it.
    let peak = memory().map_or(0, |m| m.1).saturating_sub(before);
    println!("{} {objects} {diags} {secs} {peak}", src.len());
}

/// The scaling table: each case in a child process, so peak memory is that case's alone.
fn linearity() {
    let Ok(exe) = std::env::current_exe() else {
        return;
    };
    let quick = std::env::var_os("SDLC_BENCH_QUICK").is_some();
    println!("front end scaling (one run per row, each in a fresh process):");
    println!(
        "{:>16} {:>9} {:>9} {:>8} {:>8} {:>10} {:>10} {:>9}",
        "scene", "MB", "objects", "s", "MB/s", "ns/object", "peak MB", "x source"
    );
    let mut cases: Vec<String> = [32, 100, 316, 512, 1000]
        .iter()
        .filter(|&&n| !(quick && n > 512))
        .flat_map(|n| {
            [
                format!("many:{n}:parse"),
                format!("many:{n}:lower"),
                format!("many:{n}"),
            ]
        })
        .collect();
    cases.extend([2, 16, 160].map(|g| format!("macro:{g}")));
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
        let [bytes, objects, _diags, secs, peak] = v[..] else {
            println!("{spec}: no result");
            continue;
        };
        let label = spec
            .replace(":parse", " (parse)")
            .replace(":lower", " (lower)");
        println!(
            "{label:>16} {:>9.2} {objects:>9} {secs:>8.3} {:>8.1} {:>10.0} {:>10.1} {:>9.2}",
            bytes / 1e6,
            bytes / 1e6 / secs,
            secs * 1e9 / objects.max(1.0),
            peak / 1e6,
            peak / bytes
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
    let (scene, diags) = compile(&map);
    assert_eq!(diags, 0);
    let objects = scene.objects.len();
    drop(scene);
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
    benches();
    Criterion::default().configure_from_args().final_summary();
}
