//! The front end on hostile input: arbitrary bytes and mutations of real scenes. Parsing
//! never panics, every span lies inside the file, diagnostics come sorted, and an input is
//! parsed the same way twice (determinism).

use proptest::prelude::*;
use sdlc_parser::ast::{Stmt, StmtKind};
use sdlc_parser::parse;
use sdlc_span::FileId;
use std::path::Path;

/// Seeds: the ok/err corpus of this crate, plus Hill's real scenes when present.
fn seeds() -> &'static [Vec<u8>] {
    static SEEDS: std::sync::OnceLock<Vec<Vec<u8>>> = std::sync::OnceLock::new();
    SEEDS.get_or_init(read_seeds)
}

fn read_seeds() -> Vec<Vec<u8>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut out = Vec::new();
    for dir in [
        root.join("corpus/ok"),
        root.join("corpus/err"),
        root.join("../../shared/hill_sdl_corpus/yuzhidi__ComputerGraphicsUsingOpenGL3rdEdition"),
        root.join("../../shared/hill_sdl_corpus/jared11asden__computer_graphics"),
    ] {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        let mut paths: Vec<_> = entries.flatten().map(|e| e.path()).collect();
        paths.sort();
        for p in paths {
            let ext = p.extension().and_then(|e| e.to_str()).unwrap_or("");
            if matches!(ext, "sdl" | "dat" | "DAT")
                && let Ok(b) = std::fs::read(&p)
            {
                out.push(b);
            }
        }
    }
    assert!(!out.is_empty());
    out
}

/// Fragments worth splicing in: braces, keywords, lexer edge cases.
const FRAGMENTS: &[&[u8]] = &[
    b"{",
    b"}",
    b"def ",
    b"use ",
    b"def a {",
    b" }",
    b"1e999",
    b"\xe2\x80\x93",
    b"\x96",
    b"!",
    b"\n",
    b"parameters 999999 ",
    b"parameters -3 ",
    b"union ",
    b"5x",
    b"-",
    b".",
    b"translate ",
    b"\xff",
    b"\r\n",
    b"pop",
    b"push",
    b"mesh",
    b"makePixmap 1 ",
    b"2.5 ",
];

#[derive(Clone, Debug)]
enum Edit {
    Insert(usize, Vec<u8>),
    Fragment(usize, usize),
    Delete(usize, usize),
    Duplicate(usize, usize),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<usize>(), proptest::collection::vec(any::<u8>(), 1..8))
            .prop_map(|(p, b)| Edit::Insert(p, b)),
        (any::<usize>(), 0..FRAGMENTS.len()).prop_map(|(p, f)| Edit::Fragment(p, f)),
        (any::<usize>(), 1usize..20).prop_map(|(p, n)| Edit::Delete(p, n)),
        (any::<usize>(), 1usize..60).prop_map(|(p, n)| Edit::Duplicate(p, n)),
    ]
}

fn apply(mut src: Vec<u8>, edits: &[Edit]) -> Vec<u8> {
    for e in edits {
        let at = |p: usize, len: usize| if len == 0 { 0 } else { p % (len + 1) };
        match e {
            Edit::Insert(p, b) => {
                let i = at(*p, src.len());
                src.splice(i..i, b.iter().copied());
            }
            Edit::Fragment(p, f) => {
                let i = at(*p, src.len());
                src.splice(i..i, FRAGMENTS[*f].iter().copied());
            }
            Edit::Delete(p, n) => {
                let i = at(*p, src.len());
                let j = (i + n).min(src.len());
                src.drain(i..j);
            }
            Edit::Duplicate(p, n) => {
                let i = at(*p, src.len());
                let j = (i + n).min(src.len());
                let copy = src[i..j].to_vec();
                src.splice(j..j, copy);
            }
        }
    }
    src
}

fn check_stmts(stmts: &[Stmt], len: usize) -> Result<(), TestCaseError> {
    for s in stmts {
        prop_assert!(s.span.start <= s.span.end && s.span.end as usize <= len);
        match &s.kind {
            StmtKind::Command(c) => {
                for a in &c.args {
                    prop_assert!(a.span.end as usize <= len);
                }
            }
            StmtKind::Def(d) => {
                // bodies hold no `def` after parsing, so this recursion is one level deep
                for b in &d.body {
                    prop_assert!(!matches!(b.kind, StmtKind::Def(_)));
                }
                check_stmts(&d.body, len)?;
            }
            StmtKind::Use(n) => prop_assert!(n.span.end as usize <= len),
            StmtKind::Error => {}
        }
    }
    Ok(())
}

fn check(src: &[u8]) -> Result<(), TestCaseError> {
    let (scene, diags) = parse(FileId(0), src);
    check_stmts(&scene.stmts, src.len())?;
    let mut last = 0;
    for d in &diags {
        for l in &d.labels {
            prop_assert!(l.span.start <= l.span.end && l.span.end as usize <= src.len());
        }
        for f in &d.fixes {
            prop_assert!(f.span.end as usize <= src.len());
        }
        prop_assert_eq!(d.labels.iter().filter(|l| l.primary).count(), 1);
        prop_assert!(d.primary_span().start >= last, "diagnostics not sorted");
        last = d.primary_span().start;
    }
    let again = parse(FileId(0), src);
    prop_assert_eq!(&again.0, &scene);
    prop_assert_eq!(&again.1, &diags);
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes(src in proptest::collection::vec(any::<u8>(), 0..2000)) {
        check(&src)?;
    }

    #[test]
    fn mutated_real_scenes(seed in any::<usize>(), edits in proptest::collection::vec(edit(), 1..12)) {
        let seeds = seeds();
        let src = apply(seeds[seed % seeds.len()].clone(), &edits);
        check(&src)?;
    }
}

proptest! {
    // SDL-flavoured noise is mostly error paths (a did-you-mean search per word), which
    // are slow in debug builds: fewer cases, same coverage of the token kinds.
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn sdl_flavoured_bytes(src in proptest::collection::vec(
        prop_oneof![
            Just(b' '), Just(b'\n'), Just(b'{'), Just(b'}'), Just(b'!'), Just(b'1'),
            Just(b'.'), Just(b'-'), Just(b'e'), Just(b'd'), Just(0x96u8), any::<u8>()
        ],
        0..600,
    )) {
        check(&src)?;
    }
}
