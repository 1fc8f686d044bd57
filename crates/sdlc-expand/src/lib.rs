//! Macro expansion: `def`/`use` removed, every statement keeping where it came from.
//!
//! [`Expander`] turns a parsed [`Scene`](sdlc_parser::ast::Scene) into a flat stream of
//! [`ExpandedStmt`]s, each borrowing its command from the AST (bodies are never copied) and
//! naming the innermost expansion [`Frame`] that produced it. Frames form an arena with parent
//! links, so a statement's chain of expansions (docs/language.md §2.6) costs one index.
//!
//! Semantics (docs/language.md §2.6): expansion is by statements, before transforms and
//! booleans are evaluated, so a body may pop what its caller pushed and may leave boolean
//! operands outside.
//! A `use` inside a body is resolved when the body is expanded (late binding): the named macro
//! must be defined before the top-level `use` that led there.
//!
//! Invariants:
//! - no recursion on the input: the static pass (an iterative Tarjan) and the expansion
//!   (an explicit stack) are loops;
//! - cyclic macros are reported once per cycle and never expanded;
//! - before a top-level `use` is expanded its exact size and depth are known (computed once
//!   per macro, saturating), so the [`Limits`] are enforced before anything is allocated and a
//!   macro bomb is refused in time linear in the source;
//! - the `def`s that are never expanded are never walked after the static pass, and are
//!   reported as unused.

mod analysis;
mod frames;
mod stream;
#[cfg(test)]
mod testutil;

pub use frames::{Frame, FrameId, Frames};
pub use stream::{ExpandedStmt, Expander};

use sdlc_diag::Diagnostic;
use sdlc_parser::ast::Scene;

/// Bounds on expansion. The defaults are generous for real scenes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Deepest nesting of `use` inside expanded bodies (a top-level `use` is depth 1).
    pub max_depth: u32,
    /// The most the whole scene may expand to, counting each expanded statement and `use`
    /// once and each object or light once more per expansion it sits in (its provenance
    /// chain goes into the IR), so that neither the statements nor their chains can exhaust
    /// memory.
    pub max_statements: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_depth: 64,
            max_statements: 10_000_000,
        }
    }
}

/// A whole expansion, collected.
#[derive(Clone, Debug, Default)]
pub struct Expansion<'a> {
    pub stmts: Vec<ExpandedStmt<'a>>,
    pub frames: Frames<'a>,
}

/// Expands `scene` and collects the stream (use [`Expander`] directly to stream it).
pub fn expand(scene: &Scene, limits: Limits) -> (Expansion<'_>, Vec<Diagnostic>) {
    let mut ex = Expander::new(scene, limits);
    let stmts = ex.by_ref().collect();
    let (frames, diags) = ex.finish();
    (Expansion { stmts, frames }, diags)
}

#[cfg(test)]
mod tests {
    use super::*;
    use sdlc_diag::registry;

    fn run(src: &str) -> (Vec<String>, Vec<(String, String)>) {
        run_with(src, Limits::default())
    }

    /// The expanded statements as source text (each annotated with its chain of macro
    /// names) and the diagnostics as (code, primary text).
    fn run_with(src: &str, limits: Limits) -> (Vec<String>, Vec<(String, String)>) {
        let scene = testutil::parse(src);
        let (ex, diags) = expand(&scene, limits);
        let stmts = ex
            .stmts
            .iter()
            .map(|s| {
                let text = &src[s.stmt.span.range()];
                let chain: Vec<&str> = ex.frames.chain(s.frame).map(|f| f.name).collect();
                if chain.is_empty() {
                    text.to_string()
                } else {
                    format!("{text} <{}>", chain.join("<"))
                }
            })
            .collect();
        let diags = diags
            .iter()
            .map(|d| {
                (
                    d.code.as_str().to_string(),
                    src[d.primary_span().range()].to_string(),
                )
            })
            .collect();
        (stmts, diags)
    }

    #[test]
    fn expands_by_statements_with_provenance() {
        let (s, d) = run("def a { cube use b } def b { pop sphere } push use a union");
        assert_eq!(
            s,
            ["push", "cube <a>", "pop <b<a>", "sphere <b<a>", "union"]
        );
        assert!(d.is_empty(), "{d:?}");
    }

    #[test]
    fn late_binding_sees_definitions_before_the_expansion() {
        // `b` is defined after `a`'s body but before `use a`: fine.
        let (s, d) = run("def a { use b } def b { cube } use a");
        assert_eq!(s, ["cube <b<a>"]);
        assert!(d.is_empty());
        // `b` is defined only after `use a`: an error at the `use b` in the body.
        let (s, d) = run("def a { use b } use a def b { cube } use a");
        assert_eq!(s, ["cube <b<a>"]);
        assert_eq!(d, [("SDL1001".to_string(), "b".to_string())]);
    }

    #[test]
    fn top_level_use_before_def_and_undefined_names() {
        let (s, d) = run("use a def a { cube } use aa use b");
        assert!(s.is_empty());
        let codes: Vec<_> = d.iter().map(|(c, t)| (c.as_str(), t.as_str())).collect();
        assert_eq!(
            codes,
            [("SDL1001", "a"), ("SDL1001", "aa"), ("SDL1001", "b")]
        );
        let scene = testutil::parse("use a def a { cube } use aa");
        let (_, diags) = expand(&scene, Limits::default());
        assert_eq!(diags[0].labels.len(), 2, "a label at the later definition");
        assert!(!diags[0].notes.is_empty());
        assert!(diags[1].help[0].contains("`a`"), "{:?}", diags[1].help);
    }

    #[test]
    fn redefinition_keeps_the_first() {
        let (s, d) = run("def a { cube } def a { sphere } use a");
        assert_eq!(s, ["cube <a>"]);
        assert_eq!(d, [("SDL1002".to_string(), "a".to_string())]);
    }

    #[test]
    fn recursion_is_reported_once_per_cycle_and_not_expanded() {
        let src = "def a { cube use b } def b { use a } def c { use c } use a use c sphere";
        let scene = testutil::parse(src);
        let (ex, diags) = expand(&scene, Limits::default());
        assert_eq!(ex.stmts.len(), 1);
        let rec: Vec<_> = diags
            .iter()
            .filter(|d| d.code == registry::RECURSIVE_MACRO)
            .collect();
        assert_eq!(rec.len(), 2);
        let ab = rec
            .iter()
            .find(|d| d.labels.len() == 2)
            .expect("the a-b cycle");
        assert_eq!(ab.notes, ["`a` uses `b`, which uses `a`"]);
        assert_eq!(&src[ab.primary_span().range()], "b");
        assert_eq!(diags.len(), 2, "no unused warnings for used cyclic macros");
    }

    #[test]
    fn unused_defs_are_warned_and_not_expanded() {
        let (s, d) = run("def a { cube } def b { use a } sphere");
        assert_eq!(s, ["sphere"]);
        assert_eq!(
            d,
            [
                ("SDL3006".to_string(), "a".to_string()),
                ("SDL3006".to_string(), "b".to_string())
            ]
        );
    }

    fn bomb(levels: usize) -> String {
        let mut src = String::from("def a0 { sphere }\n");
        for i in 1..=levels {
            src.push_str(&format!("def a{i} {{ use a{} use a{} }}\n", i - 1, i - 1));
        }
        src.push_str(&format!("use a{levels}\n"));
        src
    }

    #[test]
    fn macro_bomb_is_refused_before_expanding() {
        // 2^40 spheres: nothing is expanded (the statements are the work done).
        let (s, d) = run(&bomb(40));
        assert!(s.is_empty());
        assert_eq!(d, [("SDL1010".to_string(), "a40".to_string())]);
        // A small one fits: 2^5 spheres.
        let (s, d) = run(&bomb(5));
        assert_eq!(s.len(), 32);
        assert!(d.is_empty());
    }

    #[test]
    fn bomb_behind_a_late_definition_is_counted_exactly() {
        // `a0` uses `z`, defined after the `use`: the slow exact count runs and stops at the limit.
        let mut src = String::from("def z { cube }\n").replace("z", "y");
        src.push_str("def a0 { sphere use z }\n");
        for i in 1..=40 {
            src.push_str(&format!("def a{i} {{ use a{} use a{} }}\n", i - 1, i - 1));
        }
        src.push_str("use a40 def z { cube } use y\n");
        let limits = Limits {
            max_depth: 64,
            max_statements: 100_000,
        };
        let (s, d) = run_with(&src, limits);
        // After the size error nothing more is expanded (not even the small `use y`).
        assert!(s.is_empty());
        assert_eq!(d, [("SDL1010".to_string(), "a40".to_string())]);
    }

    #[test]
    fn depth_limit() {
        let mut src = String::from("def m0 { cube }\n");
        for i in 1..70 {
            src.push_str(&format!("def m{i} {{ use m{} }}\n", i - 1));
        }
        src.push_str("use m63 use m64\n");
        let (s, d) = run(&src);
        assert_eq!(s.len(), 1, "64 levels are fine");
        assert_eq!(d[0], ("SDL1009".to_string(), "m64".to_string()));
        // unused warnings are suppressed after a limit error
        assert_eq!(d.len(), 1);
    }

    #[test]
    fn size_limit_counts_the_whole_scene() {
        // Each `use a` costs 1 + 3 cubes + 3 provenance links = 7.
        let limits = Limits {
            max_depth: 64,
            max_statements: 21,
        };
        let (s, d) = run_with("def a { cube cube cube } use a use a use a use a", limits);
        assert_eq!(s.len(), 9);
        assert_eq!(d[0].0, "SDL1010");
    }

    #[test]
    fn provenance_chains_count_towards_the_limit() {
        // 1000 cubes, each 61 expansions deep: 2111 statements and uses, but 61 000 links
        // of provenance that the IR would hold.
        let mut src = String::from(
            "def w0 { cube }
",
        );
        for i in 1..=3 {
            src.push_str(&format!("def w{i} {{"));
            for _ in 0..10 {
                src.push_str(&format!(" use w{}", i - 1));
            }
            src.push_str(" }\n");
        }
        src.push_str("def c0 { use w3 }\n");
        for i in 1..=57 {
            src.push_str(&format!("def c{i} {{ use c{} }}\n", i - 1));
        }
        src.push_str("use c57 light 0 0 0 1 1 1\n");
        let limits = Limits {
            max_depth: 64,
            max_statements: 50_000,
        };
        let (s, d) = run_with(&src, limits);
        assert_eq!(s, ["light 0 0 0 1 1 1"]);
        assert_eq!(d, [("SDL1010".to_string(), "c57".to_string())]);
        let limits = Limits {
            max_depth: 64,
            max_statements: 70_000,
        };
        let (s, d) = run_with(&src, limits);
        assert_eq!(s.len(), 1001);
        assert!(d.is_empty(), "{d:?}");
    }

    #[test]
    fn chain_converts_to_expansion_steps() {
        let src = "def a { use b } def b { cube } use a";
        let scene = testutil::parse(src);
        let (ex, _) = expand(&scene, Limits::default());
        let steps = ex.frames.steps(ex.stmts[0].frame);
        let names: Vec<_> = steps.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(names, ["b", "a"]);
        assert_eq!(&src[steps[0].use_span.range()], "b");
        assert_eq!(steps[0].use_span.start, 12);
        assert_eq!(&src[steps[1].def_span.range()], "a");
    }

    #[test]
    fn long_chains_do_not_recurse() {
        // 100 000 macros in a chain: the static pass and the expansion are loops.
        let n = 100_000;
        let mut src = String::from("def m0 { cube }\n");
        for i in 1..n {
            src.push_str(&format!("def m{i} {{ use m{} }}\n", i - 1));
        }
        src.push_str("use m30\n");
        let (s, d) = run(&src);
        assert_eq!(s.len(), 1);
        // every other macro is unused
        assert_eq!(d.len(), n - 31);
    }
}
