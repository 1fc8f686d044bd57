//! Lexer and parser throughput on the "many objects" scene of `shared/bench/gen_many.py`,
//! regenerated in Rust by `sdlc-benchgen` (same statement mix, same number formats) so the
//! benchmark stands alone. `SDLC_BENCH_N` sets the grid side (default 512: about 35 MB); the quarter-size scene
//! (side N/2) is measured too, to show that time is linear in the input.
//!
//! Run: `cargo bench -p sdlc-parser --bench throughput`.

use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
use sdlc_span::FileId;
use std::hint::black_box;

use sdlc_benchgen::many;

fn bench(c: &mut Criterion) {
    let n: usize = std::env::var("SDLC_BENCH_N")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(512);
    for (label, side) in [("quarter", (n / 2).max(1)), ("full", n)] {
        let src = many(side, 16);
        // The generated scene must be valid, or the benchmark measures error paths.
        let (_, diags) = sdlc_parser::parse(FileId(0), &src);
        assert!(
            diags.is_empty(),
            "generated scene has diagnostics: {diags:?}"
        );
        let mut g = c.benchmark_group(format!("many_{side} ({label}, {} bytes)", src.len()));
        g.throughput(Throughput::Bytes(src.len() as u64));
        g.sample_size(10);
        g.bench_function("lex", |b| {
            b.iter(|| {
                let mut count = 0usize;
                sdlc_lexer::lex_into(black_box(&src), |_, _| count += 1);
                count
            })
        });
        // The AST is dropped outside the measurement here, and inside it in the next one:
        // freeing a tree of millions of small argument vectors is a real cost of `sdlc check`
        // but not of parsing.
        // One output alive at a time (`iter_with_large_drop` would keep a batch of
        // half-gigabyte trees alive at once).
        g.bench_function("lex+parse", |b| {
            b.iter_batched(
                || (),
                |()| sdlc_parser::parse(FileId(0), black_box(&src)),
                BatchSize::PerIteration,
            )
        });
        g.bench_function("lex+parse+drop", |b| {
            b.iter(|| sdlc_parser::parse(FileId(0), black_box(&src)).0.stmts.len())
        });
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
