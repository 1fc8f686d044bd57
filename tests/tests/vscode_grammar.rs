//! The VS Code extension's TextMate grammar (`editors/vscode/syntaxes/sdl.tmLanguage.json`)
//! is generated from the keyword table: this test builds it and fails when the committed file
//! differs. `SDLC_WRITE_GRAMMAR=1 cargo test -p sdlc-tests --test vscode_grammar` rewrites
//! it. (The grammar's behaviour on fixtures is tested under Node: editors/vscode/test/.)

use sdlc_parser::{Group, KEYWORDS};
use sdlc_tests::hostile::repo_root;
use serde_json::{Value, json};

/// A word of SDL: delimited by whitespace, braces, `!` or the line's ends.
const BEFORE: &str = r"(?<![^\s{}!])";
const AFTER: &str = r"(?![^\s{}!])";

fn scope(group: Group) -> &'static str {
    match group {
        Group::Setting => "support.function.setting.sdl",
        Group::Transform => "keyword.other.transform.sdl",
        Group::Material => "support.type.material.sdl",
        Group::Shape => "entity.name.type.shape.sdl",
        Group::Boolean => "keyword.operator.boolean.sdl",
        Group::Macro => "keyword.control.macro.sdl",
    }
}

fn grammar() -> Value {
    let groups = [
        Group::Macro,
        Group::Setting,
        Group::Transform,
        Group::Material,
        Group::Shape,
        Group::Boolean,
    ];
    let mut patterns = vec![
        json!({"include": "#comment"}),
        json!({"include": "#macro-name"}),
    ];
    let mut repository = serde_json::Map::new();
    repository.insert(
        "comment".into(),
        json!({"name": "comment.line.exclamation.sdl", "match": "!.*$"}),
    );
    repository.insert(
        "macro-name".into(),
        json!({
            "match": format!(r"{BEFORE}(def|use)\s+([^\s{{}}!]+){AFTER}"),
            "captures": {
                "1": {"name": "keyword.control.macro.sdl"},
                "2": {"name": "entity.name.function.macro.sdl"}
            }
        }),
    );
    for g in groups {
        let mut names: Vec<&str> = KEYWORDS
            .iter()
            .filter(|k| k.group == g)
            .map(|k| k.name)
            .collect();
        names.sort_by(|a, b| b.len().cmp(&a.len()).then(a.cmp(b)));
        let key = format!("{g:?}").to_lowercase();
        repository.insert(
            key.clone(),
            json!({"name": scope(g), "match": format!("{BEFORE}(?:{}){AFTER}", names.join("|"))}),
        );
        patterns.push(json!({"include": format!("#{key}")}));
    }
    repository.insert(
        "number".into(),
        json!({
            "name": "constant.numeric.sdl",
            "match": format!(r"{BEFORE}(?:[-+]|\x{{2013}}|\x{{2212}})?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][-+]?[0-9]+)?{AFTER}")
        }),
    );
    repository.insert(
        "braces".into(),
        json!({"name": "punctuation.section.braces.sdl", "match": "[{}]"}),
    );
    patterns.push(json!({"include": "#number"}));
    patterns.push(json!({"include": "#braces"}));
    json!({
        "$schema": "https://raw.githubusercontent.com/martinring/tmlanguage/master/tmlanguage.json",
        "comment": "Generated from crates/sdlc-parser/src/keywords.rs by tests/tests/vscode_grammar.rs: do not edit.",
        "name": "SDL",
        "scopeName": "source.sdl",
        "fileTypes": ["sdl", "dat"],
        "patterns": patterns,
        "repository": repository,
    })
}

#[test]
fn the_grammar_is_generated_from_the_keyword_table() {
    let path = repo_root().join("editors/vscode/syntaxes/sdl.tmLanguage.json");
    let want = serde_json::to_string_pretty(&grammar()).expect("json") + "\n";
    if std::env::var_os("SDLC_WRITE_GRAMMAR").is_some_and(|v| v == "1") {
        std::fs::write(&path, &want).expect("write grammar");
    }
    let have = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        have == want,
        "{} is stale: run SDLC_WRITE_GRAMMAR=1 cargo test -p sdlc-tests --test vscode_grammar",
        path.display()
    );
    // And every keyword is in it, exactly once.
    for k in KEYWORDS {
        let needle = format!("|{}|", k.name);
        let alternations: String = have
            .lines()
            .filter(|l| l.contains("\"match\": \"(?<!"))
            .map(|l| l.replace("(?:", "|").replace(")(?!", "|"))
            .collect();
        assert_eq!(alternations.matches(&needle).count(), 1, "{}", k.name);
    }
}
