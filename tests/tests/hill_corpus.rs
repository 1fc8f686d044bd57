//! The real scene files of Hill's book and his students (`../shared/hill_sdl_corpus`, read in
//! place, never copied; the test skips silently when the folder is absent): the front end
//! parses every one without panicking, and reports what docs/language.md says about the known
//! cases.

use sdlc_diag::{Applicability, Diagnostic, registry};
use sdlc_parser::ast::{Scene, StmtKind};
use sdlc_parser::{Keyword, parse};
use sdlc_span::FileId;
use std::path::{Path, PathBuf};

fn corpus() -> Option<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/hill_sdl_corpus");
    dir.is_dir().then_some(dir)
}

fn parse_file(dir: &Path, rel: &str) -> (Vec<u8>, Scene, Vec<Diagnostic>) {
    let bytes = std::fs::read(dir.join(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"));
    let (scene, diags) = parse(FileId(0), &bytes);
    (bytes, scene, diags)
}

fn text<'a>(bytes: &'a [u8], d: &Diagnostic) -> &'a [u8] {
    bytes.get(d.primary_span().range()).unwrap_or(&[])
}

/// Keywords of the top-level commands, in order.
fn commands(scene: &Scene) -> Vec<Keyword> {
    scene
        .stmts
        .iter()
        .filter_map(|s| match &s.kind {
            StmtKind::Command(c) => Some(c.keyword),
            _ => None,
        })
        .collect()
}

#[test]
fn every_file_parses_without_panic_and_with_spans_in_the_file() {
    let Some(dir) = corpus() else { return };
    let mut todo = vec![dir];
    let mut n = 0;
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).expect("readable").flatten() {
            let p = e.path();
            if p.is_dir() {
                todo.push(p);
                continue;
            }
            let bytes = std::fs::read(&p).expect("readable");
            let (_, diags) = parse(FileId(0), &bytes);
            for d in &diags {
                for l in &d.labels {
                    assert!(l.span.end as usize <= bytes.len(), "{}", p.display());
                }
            }
            n += 1;
        }
    }
    assert!(n >= 10, "only {n} files found");
}

#[test]
fn book_scene_misspelt_exponent_is_reported_and_the_rest_parses() {
    let Some(dir) = corpus() else { return };
    let (bytes, scene, diags) = parse_file(
        &dir,
        "yuzhidi__ComputerGraphicsUsingOpenGL3rdEdition/bookScene.dat",
    );
    let errors: Vec<_> = diags.iter().filter(|d| d.is_error()).collect();
    assert_eq!(errors.len(), 1, "{diags:#?}");
    let d = errors[0];
    assert_eq!(d.code, registry::UNKNOWN_KEYWORD);
    assert_eq!(text(&bytes, d), b"exponent");
    assert!(d.help.iter().any(|h| h.contains("`specularExponent`")));
    assert!(
        d.fixes.iter().any(|f| f.replacement == "specularExponent"
            && f.applicability == Applicability::MaybeIncorrect)
    );
    // Hill's parser stopped here; everything after it is still there: the macros
    // (`}def` glued), the table, the teapot and the walls.
    let defs: Vec<&str> = scene
        .stmts
        .iter()
        .filter_map(|s| match &s.kind {
            StmtKind::Def(d) => Some(&*d.name.text),
            _ => None,
        })
        .collect();
    assert_eq!(defs, ["jackPart", "jack", "wall", "leg", "table"]);
    let cmds = commands(&scene);
    assert!(cmds.contains(&Keyword::Teapot));
    assert_eq!(cmds.last(), Some(&Keyword::Pop));
    let uses = scene
        .stmts
        .iter()
        .filter(|s| matches!(s.kind, StmtKind::Use(_)))
        .count();
    assert_eq!(uses, 5);
}

#[test]
fn stacked_cubes_reports_the_student_keyword_extrude() {
    let Some(dir) = corpus() else { return };
    for rel in [
        "yuzhidi__ComputerGraphicsUsingOpenGL3rdEdition/stacked_cubes.dat",
        "yuzhidi__ComputerGraphicsUsingOpenGL3rdEdition/stacked_cubes2.dat",
    ] {
        let (bytes, scene, diags) = parse_file(&dir, rel);
        let unknown: Vec<_> = diags
            .iter()
            .filter(|d| d.code == registry::UNKNOWN_KEYWORD)
            .collect();
        assert!(!unknown.is_empty(), "{rel}");
        assert!(
            unknown.iter().all(|d| text(&bytes, d) == b"extrude"),
            "{rel}: {diags:#?}"
        );
        assert!(
            diags.iter().all(|d| d.code == registry::UNKNOWN_KEYWORD),
            "{rel}: {diags:#?}"
        );
        // and the statements after it survive (Hill's parser stopped there): there are
        // commands after the last `extrude`, and the file's last statement is kept.
        let after = unknown.last().map_or(0, |d| d.primary_span().end);
        let later = scene
            .stmts
            .iter()
            .filter(|s| {
                s.span.start > after && matches!(s.kind, StmtKind::Command(_) | StmtKind::Use(_))
            })
            .count();
        assert!(later >= 3, "{rel}: only {later} statements after `extrude`");
        let last_word_end = bytes
            .iter()
            .rposition(|b| !b.is_ascii_whitespace())
            .map_or(0, |i| i + 1);
        let last_stmt_end = scene.stmts.last().map_or(0, |s| s.span.end as usize);
        assert!(
            last_stmt_end == last_word_end || bytes[last_stmt_end..].contains(&b'!'),
            "{rel}: the end of the file is not in the last statement"
        );
    }
}

#[test]
fn testscene2_reports_the_missing_argument_of_its_last_texture() {
    let Some(dir) = corpus() else { return };
    let (bytes, scene, diags) = parse_file(
        &dir,
        "yuzhidi__ComputerGraphicsUsingOpenGL3rdEdition/testscene2.dat",
    );
    assert_eq!(diags.len(), 1, "{diags:#?}");
    let d = &diags[0];
    assert_eq!(d.code, registry::EXPECTED_NUMBER);
    assert!(d.message.contains("end of file"), "{}", d.message);
    assert_eq!(d.primary_span().start as usize, bytes.len());
    // the secondary label is the `texture` keyword
    assert!(
        d.labels
            .iter()
            .any(|l| !l.primary && bytes.get(l.span.range()) == Some(&b"texture"[..]))
    );
    assert_eq!(
        commands(&scene),
        [
            Keyword::Light,
            Keyword::Ambient,
            Keyword::Diffuse,
            Keyword::Background,
            Keyword::Specular,
            Keyword::SpecularExponent
        ]
    );
}

#[test]
fn my_scene_keeps_its_final_pop_without_trailing_newline() {
    let Some(dir) = corpus() else { return };
    let (bytes, scene, diags) = parse_file(&dir, "jared11asden__computer_graphics/myScene.dat");
    assert!(!bytes.ends_with(b"\n"));
    assert!(diags.is_empty(), "{diags:#?}");
    let last = scene.stmts.last().expect("statements");
    match &last.kind {
        StmtKind::Command(c) => assert_eq!(c.keyword, Keyword::Pop),
        k => panic!("last statement is {k:?}"),
    }
    assert_eq!(last.span.end as usize, bytes.len());
    // `cube1!The...`: the comment glued to a word ends the word
    assert!(
        scene
            .stmts
            .iter()
            .any(|s| matches!(&s.kind, StmtKind::Use(n) if &*n.text == "cube1"))
    );
}

#[test]
fn hill_scene_parses_cleanly() {
    let Some(dir) = corpus() else { return };
    let (_, scene, diags) = parse_file(
        &dir,
        "yuzhidi__ComputerGraphicsUsingOpenGL3rdEdition/HLSCENE1.DAT",
    );
    assert!(diags.is_empty(), "{diags:#?}");
    assert!(scene.stmts.len() > 20);
}
