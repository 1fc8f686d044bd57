//! Parser behaviour on small inputs: AST dump plus diagnostics in a plain text form.

use sdlc_diag::Diagnostic;
use sdlc_parser::{dump::dump, parse};
use sdlc_span::{FileId, SourceFile};

fn show(src: &str) -> String {
    show_bytes(src.as_bytes())
}

fn show_bytes(src: &[u8]) -> String {
    let (scene, diags) = parse(FileId(0), src);
    let file = SourceFile::new("t.sdl", src.to_vec());
    let mut out = dump(&scene);
    for d in &diags {
        out.push_str(&render(&file, d));
    }
    out
}

fn render(file: &SourceFile, d: &Diagnostic) -> String {
    let mut out = String::new();
    let pos = |o| {
        let lc = file.line_col(o);
        format!("{}:{}", lc.line, lc.column)
    };
    let p = d.primary_span();
    out.push_str(&format!(
        "{} {} {}-{} {}\n",
        d.code,
        d.severity.as_str(),
        pos(p.start),
        pos(p.end),
        d.message
    ));
    for l in &d.labels {
        out.push_str(&format!(
            "  {} {}-{}: {}\n",
            if l.primary { "primary" } else { "label" },
            pos(l.span.start),
            pos(l.span.end),
            l.message
        ));
    }
    for n in &d.notes {
        out.push_str(&format!("  note: {n}\n"));
    }
    for h in &d.help {
        out.push_str(&format!("  help: {h}\n"));
    }
    for f in &d.fixes {
        out.push_str(&format!(
            "  fix ({:?}) {}-{}: {} -> {:?}\n",
            f.applicability,
            pos(f.span.start),
            pos(f.span.end),
            f.message,
            f.replacement
        ));
    }
    out
}

#[test]
fn scratch() {
    for src in [
        "translate 1 2 3 sphere",
        "translate 1 2 pop",
        "translate 1 2",
        "translate 1 5x 3 sphere",
        "def t { translate 1 2 } use t",
        "def a { def b { cube } sphere }",
        "def sphere { cube }",
        "def 3d { cube } def x",
        "def x cube",
        "def x { cube",
        "} { cube } sphere 1 2",
        "exponent 50 cube",
        "parameters 3 1 2 sphere",
        "parameters 2 1 2 3 4 cube",
        "parameters -2 1 2",
        "parameters 1e12 1",
        "maxRecursionDepth 2.5 texture -1 texture 1e20",
        "use use x use",
        "mesh a.3vn makePixmap 1 f.bmp mesh",
        "translate 1e999 2 3 \u{2013}5 \u{2013}x",
    ] {
        println!("=== {src}\n{}", show(src));
    }
}
