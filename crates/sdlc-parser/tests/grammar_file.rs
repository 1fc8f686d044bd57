//! The keyword table is the single source of truth: `grammar/sdl.ungram` must name every
//! keyword of the table, and no quoted literal other than the keywords and the braces.

use sdlc_parser::KEYWORDS;
use std::collections::BTreeSet;

/// The quoted literals of an ungrammar file, outside `//` comments.
fn literals(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    for line in text.lines() {
        let code = line.split("//").next().unwrap_or("");
        let mut parts = code.split('\'');
        parts.next(); // before the first quote
        while let (Some(lit), Some(_)) = (parts.next(), parts.next()) {
            out.push(lit.to_string());
        }
    }
    out
}

#[test]
fn ungram_names_exactly_the_keyword_table() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../grammar/sdl.ungram");
    let text = std::fs::read_to_string(path).expect("grammar/sdl.ungram is readable");
    let lits = literals(&text);
    let mut words: BTreeSet<&str> = BTreeSet::new();
    for l in &lits {
        if l == "{" || l == "}" {
            continue;
        }
        assert!(
            words.insert(l.as_str()),
            "`{l}` appears twice as a literal in sdl.ungram"
        );
    }
    let table: BTreeSet<&str> = KEYWORDS.iter().map(|k| k.name).collect();
    let missing: Vec<_> = table.difference(&words).collect();
    let extra: Vec<_> = words.difference(&table).collect();
    assert!(
        missing.is_empty() && extra.is_empty(),
        "sdl.ungram and the keyword table differ: missing {missing:?}, not keywords {extra:?}"
    );
    assert!(lits.iter().any(|l| l == "{") && lits.iter().any(|l| l == "}"));
}

#[test]
fn literal_scanner_skips_comments() {
    assert_eq!(
        literals("A = 'x' B // 'not' this\n| 'y'"),
        vec!["x".to_string(), "y".to_string()]
    );
}
