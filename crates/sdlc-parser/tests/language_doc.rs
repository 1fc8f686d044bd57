//! docs/language.md against the keyword table (the promise of `keywords.rs` and
//! ARCHITECTURE.md): every keyword of the table is documented, in the section of its dialect,
//! with as many arguments as its signature; and every statement the reference's tables show
//! is a keyword of the table.
//!
//! A statement is documented by a row of a table whose header cell is `statement`: the first
//! word of each code span in the row's first cell is a keyword, the other words its
//! arguments (`translate x y z`). Booleans (§2.5) and macros (§2.6) are described in prose:
//! there, a code span starting with the keyword documents it.

use sdlc_parser::{ArgKind, Dialect, Group, KEYWORDS, Keyword};
use std::collections::BTreeMap;

/// The code spans of `text`, in order.
fn code_spans(text: &str) -> Vec<&str> {
    text.split('`').skip(1).step_by(2).collect()
}

/// A documented statement: the words of its code span and the `##`/`###` heading above it.
struct Row<'a> {
    words: Vec<&'a str>,
    section: &'a str,
}

/// The statement rows of every `| statement | …` table, and the prose of each section.
fn read(doc: &str) -> (Vec<Row<'_>>, BTreeMap<&str, String>) {
    let mut rows = Vec::new();
    let mut prose: BTreeMap<&str, String> = BTreeMap::new();
    let mut section = "";
    let mut in_table = false;
    for line in doc.lines() {
        if line.starts_with("## ") || line.starts_with("### ") {
            section = line.trim_start_matches('#').trim();
            in_table = false;
            continue;
        }
        if let Some(cells) = line.strip_prefix('|') {
            let first = cells.split('|').next().unwrap_or("").trim();
            if first == "statement" {
                in_table = true;
            } else if in_table && !first.starts_with("---") {
                for span in code_spans(first) {
                    rows.push(Row {
                        words: span.split_whitespace().collect(),
                        section,
                    });
                }
            }
            continue;
        }
        in_table = false;
        let text = prose.entry(section).or_default();
        text.push_str(line);
        text.push('\n');
    }
    (rows, prose)
}

/// The section a keyword of `dialect` is documented in starts with this.
fn section_of(dialect: Option<Dialect>) -> &'static str {
    match dialect {
        None => "2.",
        Some(Dialect::Hill) => "2.",
        Some(Dialect::Ece660) => "6.1 ",
        Some(Dialect::Ece661) => "6.2 ",
    }
}

#[test]
fn the_language_reference_documents_exactly_the_keyword_table() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/language.md");
    let doc = std::fs::read_to_string(path).expect("docs/language.md is readable");
    let (rows, prose) = read(&doc);
    assert!(rows.len() >= 40, "only {} statement rows found", rows.len());

    // Nothing absent from the table, each in its dialect's section, with its arguments.
    for row in &rows {
        let Some(&name) = row.words.first() else {
            continue;
        };
        let kw = Keyword::from_name(name).unwrap_or_else(|| {
            panic!(
                "docs/language.md §{}: `{name}` is not a keyword",
                row.section
            )
        });
        let info = kw.info();
        assert!(
            row.section.starts_with(section_of(info.dialect)),
            "`{name}` is documented in §{}, not in its dialect's section",
            row.section
        );
        if !info.args.contains(&ArgKind::CountedF) {
            assert_eq!(
                row.words.len() - 1,
                info.args.len(),
                "§{}: `{}` shows {} arguments, its signature has {}",
                row.section,
                row.words.join(" "),
                row.words.len() - 1,
                info.args.len()
            );
        }
    }

    // Every keyword of the table documented.
    for info in KEYWORDS {
        let in_table = rows.iter().any(|r| r.words.first() == Some(&info.name));
        let in_prose = matches!(info.group, Group::Boolean | Group::Macro)
            && prose.iter().any(|(section, text)| {
                section.starts_with(section_of(info.dialect))
                    && code_spans(text)
                        .iter()
                        .any(|s| s.split_whitespace().next() == Some(info.name))
            });
        assert!(
            in_table || in_prose,
            "`{}` is in the keyword table but not in docs/language.md",
            info.name
        );
    }
}

#[test]
fn a_keyword_missing_from_the_reference_would_be_found() {
    // The reader itself: a table row, a prose mention, and text outside both.
    let doc = "## 2. Statements\n### 2.1 Settings\n\n| statement | meaning |\n|---|---|\n\
               | `background r g b` | colour |\n\nThen `union` in prose.\n";
    let (rows, prose) = read(doc);
    assert_eq!(rows.len(), 1);
    assert_eq!(rows[0].words, ["background", "r", "g", "b"]);
    assert_eq!(rows[0].section, "2.1 Settings");
    assert!(prose["2.1 Settings"].contains("`union`"));
    assert!(!rows.iter().any(|r| r.words.first() == Some(&"sphere")));
}
