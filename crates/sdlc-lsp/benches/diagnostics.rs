//! The language server's goal "diagnostics within 20 ms of a change for a 100 KB scene":
//! the time from a `didChange` of a ~100 KB scene (with a few errors) to its diagnostics,
//! i.e. the text index, the analysis and the check. Run under the machine-wide lock:
//! `flock /work/bench.lock cargo bench -p sdlc-lsp --bench diagnostics`.

use criterion::{Criterion, criterion_group, criterion_main};
use lsp_types::Url;
use std::hint::black_box;

/// A scene of about 100 KB: macros, transforms, materials, objects, comments, a few errors.
fn scene() -> String {
    let mut s = String::from(
        "! a generated 100 KB scene\nlight 10 20 15 1 1 1\ndef leg { push scale .1 1 .1 cube pop }\n",
    );
    let mut i = 0;
    while s.len() < 100_000 {
        s.push_str(&format!(
            "push translate {i} 0 {} rotate {} 0 1 0 diffuse 0.{} 0.5 0.5 use leg sphere pop ! row {i}\n",
            i % 7,
            i % 360,
            i % 10
        ));
        if i % 500 == 0 {
            s.push_str("spher\n");
        }
        i += 1;
    }
    s
}

fn bench(c: &mut Criterion) {
    let text = scene();
    let uri = Url::parse("file:///nonexistent/bench.sdl").expect("uri");
    let config = sdlc_lsp::Config::default();
    c.bench_function("diagnostics_100kb", |b| {
        b.iter(|| {
            let t = sdlc_lsp::text::Text::new(black_box(text.clone()));
            let a =
                sdlc_lsp::analysis::Analysis::new(t.text.as_bytes(), sdlc_parser::Dialect::Hill);
            let d = sdlc_lsp::server::diagnostics(&uri, &t, &config);
            black_box((a.tokens.len(), d.len()))
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
