//! Parser properties that snapshots do not show well: size and depth limits, timing, and the
//! keyword table driving argument checks. (Behaviour on real inputs is snapshotted in the
//! tests crate: `tests/corpus/`, `tests/ui/syntax/`.)

use sdlc_diag::registry;
use sdlc_parser::ast::{ArgValue, StmtKind};
use sdlc_parser::{ArgKind, Dialect, KEYWORDS, Keyword, MAX_DEPTH, parse, parse_in};
use sdlc_span::FileId;

fn codes(src: &[u8]) -> Vec<&'static str> {
    parse(FileId(0), src)
        .1
        .iter()
        .map(|d| d.code.as_str())
        .collect()
}

/// Runs `f` on a thread with a small stack, so that recursion proportional to the input
/// would overflow here long before it would on a main thread.
fn on_small_stack<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
    std::thread::Builder::new()
        .stack_size(256 * 1024)
        .spawn(f)
        .expect("spawn")
        .join()
        .expect("no stack overflow")
}

#[test]
fn long_flat_inputs_do_not_recurse() {
    // The small stack is the test: a parser that recursed per statement would overflow it.
    // (No wall-clock bound: a loaded machine makes any bound fail; speed is the benchmark's.)
    let (n_stmts, n_unions) = on_small_stack(|| {
        let stmts = "translate 1 2 3 sphere\n".repeat(50_000); // 100,000 statements
        let (scene, diags) = parse(FileId(0), stmts.as_bytes());
        assert!(diags.is_empty());
        let unions = "union ".repeat(100_000);
        let (u, udiags) = parse(FileId(0), unions.as_bytes());
        assert!(udiags.is_empty());
        (scene.stmts.len(), u.stmts.len())
    });
    assert_eq!(n_stmts, 100_000);
    assert_eq!(n_unions, 100_000);
}

#[test]
fn deep_unclosed_nesting_does_not_recurse() {
    let (n, codes) = on_small_stack(|| {
        // 100,000 unclosed `def`s and 200,000 `}`: cut by the depth cap, then stray.
        let braces = format!("{}{}", "def a { ".repeat(100_000), "}".repeat(200_000));
        let (b, diags) = parse(FileId(0), braces.as_bytes());
        let nesting = diags
            .iter()
            .filter(|d| d.code == registry::NESTING_TOO_DEEP)
            .count();
        (b.stmts.len(), nesting)
    });
    assert!(n > 0);
    assert_eq!(codes, 1);
}

#[test]
fn depth_cap_reports_once_and_bounds_the_tree() {
    let deep = "{ ".repeat(MAX_DEPTH as usize + 10);
    let d = codes(deep.as_bytes());
    assert_eq!(d.iter().filter(|c| **c == "SDL0010").count(), 1);
    // exactly at the cap: no SDL0010
    let ok = format!(
        "{}{}",
        "{ ".repeat(MAX_DEPTH as usize),
        "} ".repeat(MAX_DEPTH as usize)
    );
    assert!(!codes(ok.as_bytes()).contains(&"SDL0010"));
}

#[test]
fn huge_counts_are_errors_not_allocations() {
    // A count of a million with no numbers after it: an error. The count only bounds the
    // loop that reads numbers (arguments are pushed as they are found), which the message's
    // "0 follow" shows; speed is the benchmarks' business, not a timed test's.
    let d = codes(b"parameters 1000000 sphere");
    assert_eq!(d, vec!["SDL0011"]);
    let (_, diags) = parse(FileId(0), b"parameters 1000000 sphere");
    assert!(
        diags[0].message.contains("but 0 follow"),
        "{}",
        diags[0].message
    );
    assert_eq!(codes(b"parameters 1e300"), vec!["SDL0012"]);
}

/// Every keyword with arguments of its signature parses to a command (or def/use) with the
/// arguments in order; with one argument short it reports the right code.
#[test]
fn every_keyword_checks_its_signature() {
    for info in KEYWORDS {
        let dialect = info.dialect.unwrap_or(Dialect::Hill);
        let parse = |f, b: &[u8]| parse_in(f, b, dialect);
        let mut good = String::from(info.name);
        let mut short = String::from(info.name);
        for (i, a) in info.args.iter().enumerate() {
            let arg = match a {
                ArgKind::F | ArgKind::N => "2",
                ArgKind::W => "name.x",
                ArgKind::CountedF => "2 7 8",
            };
            good.push(' ');
            good.push_str(arg);
            if i + 1 < info.args.len() {
                short.push(' ');
                short.push_str(arg);
            }
        }
        if info.keyword == Keyword::Def {
            good = "def name { sphere }".into();
        }
        let (scene, diags) = parse(FileId(0), good.as_bytes());
        assert!(diags.is_empty(), "{good}: {diags:?}");
        assert_eq!(scene.stmts.len(), 1, "{good}");
        match &scene.stmts[0].kind {
            StmtKind::Command(c) => {
                assert_eq!(c.keyword, info.keyword);
                let want = match info.args {
                    [ArgKind::CountedF] => 3,
                    args => args.len(),
                };
                assert_eq!(c.args.len(), want, "{good}");
                for (a, k) in c.args.iter().zip(info.args) {
                    match k {
                        ArgKind::W => assert!(matches!(a.value, ArgValue::Word)),
                        _ => assert!(matches!(a.value, ArgValue::Number(2.0))),
                    }
                }
            }
            StmtKind::Def(d) => assert_eq!(&*d.name.text, "name"),
            StmtKind::Use(n) => assert_eq!(&*n.text, "name.x"),
            StmtKind::Error => panic!("{good}: error node"),
        }
        if !info.args.is_empty() && info.keyword != Keyword::Def {
            let want = match info.args.last() {
                Some(ArgKind::W) => registry::EXPECTED_WORD,
                _ => registry::EXPECTED_NUMBER,
            };
            let (_, diags) = parse(FileId(0), short.as_bytes());
            let got: Vec<_> = diags.iter().map(|d| d.code).collect();
            assert_eq!(got, vec![want], "{short}");
        }
    }
}

/// A student keyword is a keyword only under its dialect (docs/language.md §6): elsewhere it
/// is an ordinary word, so a macro may take its name, and as a statement its error's help
/// names the dialect.
#[test]
fn dialect_keywords_exist_only_under_their_dialect() {
    let src = b"def pawn { sphere } use pawn";
    let (_, diags) = parse(FileId(0), src);
    assert!(diags.is_empty(), "{diags:?}");
    let (_, diags) = parse_in(FileId(0), src, Dialect::Ece660);
    assert!(
        diags.iter().any(|d| d.is_error()),
        "`pawn` is a keyword in ECE 660"
    );
    for info in KEYWORDS {
        let Some(dialect) = info.dialect else {
            continue;
        };
        for other in Dialect::ALL.into_iter().filter(|d| *d != dialect) {
            let (_, diags) = parse_in(FileId(0), info.name.as_bytes(), other);
            let [d] = diags.as_slice() else {
                panic!("{} in {other:?}: {diags:?}", info.name)
            };
            assert_eq!(d.code, registry::UNKNOWN_KEYWORD);
            let want = format!(
                "`{}` is an {} extension: use `--dialect {}`",
                info.name,
                dialect.title(),
                dialect.flag()
            );
            assert_eq!(d.help, vec![want]);
            assert!(d.fixes.is_empty(), "no did-you-mean for {}", info.name);
        }
    }
    // Did-you-mean offers only the dialect's keywords.
    let (_, diags) = parse(FileId(0), b"extrud");
    assert!(
        diags[0].help.iter().all(|h| !h.contains("extrude")),
        "{diags:?}"
    );
    let (_, diags) = parse_in(FileId(0), b"extrud x", Dialect::Ece660);
    assert!(
        diags[0].help.iter().any(|h| h.contains("`extrude`")),
        "{diags:?}"
    );
}

#[test]
fn lexer_errors_are_reported_once() {
    // a bad token in an argument slot, at statement start, and in a name
    assert_eq!(codes(b"translate 1e999 2 3 sphere"), vec!["SDL0003"]);
    assert_eq!(codes("\u{e9}t\u{e9} 1 2 cube".as_bytes()), vec!["SDL0001"]);
    assert_eq!(codes("use caf\u{e9}".as_bytes()), vec!["SDL0001"]);
    assert_eq!(codes("def caf\u{e9} { cube }".as_bytes()), vec!["SDL0001"]);
}

#[test]
fn spans_are_sorted_and_inside_the_file() {
    let src = b"} exponent 3 def 3x { translate 1 } use parameters 4 1 2 { cube";
    let (_, diags) = parse(FileId(0), src);
    assert!(diags.len() >= 5, "{diags:?}");
    let mut last = 0;
    for d in &diags {
        let s = d.primary_span();
        assert!(s.start >= last && s.end as usize <= src.len());
        last = s.start;
    }
}

#[test]
fn garbage_costs_one_node_and_capped_diagnostics() {
    let src = "}".repeat(100_000);
    let (scene, diags) = parse(FileId(0), src.as_bytes());
    assert_eq!(scene.stmts.len(), 1, "adjacent error nodes are merged");
    assert_eq!(scene.stmts[0].span.end as usize, src.len());
    assert_eq!(diags.len(), sdlc_parser::MAX_DIAGNOSTICS);
    assert!(
        diags
            .last()
            .is_some_and(|d| d.notes.iter().any(|n| n.contains("at most")))
    );
    // the first ones, by position, are the ones kept
    assert_eq!(diags[0].primary_span().start, 0);
    // errors between valid statements stay separate nodes
    let (scene, _) = parse(FileId(0), b"} } sphere } }");
    assert_eq!(scene.stmts.len(), 3);
}

/// The statements `statements_in` lends (`next_ref`, each parsed over the one before, some
/// taken out with `take_current` as the driver does) are the iterator's, one for one, with the
/// same diagnostics: on every scene of the repository plus inputs that switch between
/// commands, errors, definitions and stray braces.
#[test]
fn lent_statements_are_the_iterated_ones() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut inputs: Vec<Vec<u8>> = [
        &b"sphere translate 1 2 3 cube"[..],
        b"translate 1 2 sphere translate 1 2 3 } } scale 1 1 1 def a { cube } use a cube",
        b"parameters 3 1 2 3 parameters 2 1 sphere parameters 1 5 cube",
        b"rotate 90 x 1 0 rotate 90 0 1 0 { cube } 4 5 6 sphere ambient 1",
        b"def a { def b { cube } } use b translate 1 e 2 use sphere",
        b"",
        b"}",
    ]
    .iter()
    .map(|s| s.to_vec())
    .collect();
    let mut dirs = vec![
        root.join("scenes"),
        root.join("tests/corpus"),
        root.join("tests/ui"),
    ];
    let mut files = 0;
    while let Some(dir) = dirs.pop() {
        for e in std::fs::read_dir(&dir).expect("scene directory") {
            let p = e.expect("entry").path();
            if p.is_dir() {
                dirs.push(p);
            } else if p.extension().is_some_and(|x| x == "sdl") {
                inputs.push(std::fs::read(&p).expect("scene"));
                files += 1;
            }
        }
    }
    assert!(files > 50, "only {files} scene files found");
    for (n, src) in inputs.iter().enumerate() {
        let mut it = sdlc_parser::statements_in(FileId(0), src, Dialect::Hill);
        let want: Vec<_> = it.by_ref().collect();
        let want_diags = it.finish();
        let mut lent = sdlc_parser::statements_in(FileId(0), src, Dialect::Hill);
        let mut got = Vec::new();
        while let Some(s) = lent.next_ref() {
            if got.len() % 3 == 1 {
                got.push(lent.take_current());
            } else {
                got.push(s.clone());
            }
        }
        assert!(
            lent.next_ref().is_none(),
            "input {n}: statements after the end"
        );
        assert_eq!(got, want, "input {n}");
        assert_eq!(lent.finish(), want_diags, "input {n}");
    }
}
