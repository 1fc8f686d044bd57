//! The example of each code page the parser owns (`crates/sdlc-diag/codes/SDLnnnn.md`)
//! really produces that code, and the page has the required sections.

use sdlc_diag::registry;
use sdlc_span::FileId;

const PARSER_CODES: &[&str] = &[
    "SDL0001", "SDL0002", "SDL0003", "SDL0004", "SDL0005", "SDL0006", "SDL0007", "SDL0008",
    "SDL0009", "SDL0010", "SDL0011", "SDL0012", "SDL1004", "SDL1005", "SDL1006", "SDL1007",
    "SDL1008", "SDL3001",
];

fn example(page: &str) -> Option<&str> {
    let start = page.find("```sdl\n")? + "```sdl\n".len();
    let len = page[start..].find("```")?;
    Some(&page[start..start + len])
}

#[test]
fn each_parser_code_page_example_emits_its_code() {
    for &c in PARSER_CODES {
        let code = registry::lookup(c).expect("registered");
        let page = code.info().explanation;
        assert!(
            page.starts_with(&format!("# {c}: {}\n", code.name())),
            "{c}: first line"
        );
        for section in ["## What", "## Why", "## Example", "## Fix"] {
            assert!(page.contains(section), "{c}: no {section}");
        }
        let ex = example(page).unwrap_or_else(|| panic!("{c}: no ```sdl example"));
        let (_, diags) = sdlc_parser::parse(FileId(0), ex.as_bytes());
        assert!(
            diags.iter().any(|d| d.code == code),
            "{c}: example gives {:?}",
            diags.iter().map(|d| d.code).collect::<Vec<_>>()
        );
    }
}
