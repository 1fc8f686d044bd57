//! Snapshot tests of the three formats (colour off), on the awkward cases: a span after a
//! multi-byte dash, an invalid UTF-8 byte, a zero-width span at the end of the file, spans out
//! of range, and a macro expansion chain.

use super::*;
use crate::model::{Applicability, Diagnostic, ExpansionStep};
use crate::registry;
use sdlc_span::{FileId, SourceMap, Span};

fn sp(file: FileId, start: u32, end: u32) -> Span {
    Span { file, start, end }
}

/// A set of diagnostics over two small files, one case per diagnostic.
fn cases() -> (SourceMap, Vec<Diagnostic>) {
    let mut map = SourceMap::new();
    let a = map.add(
        "a.sdl",
        b"sphre 1 2\ntranslate \xe2\x80\x931 0 0 cube\n".to_vec(),
    );
    let b = map.add("b.sdl", b"sphere \x96 cube\ndef Foo {\n  sphere\n".to_vec());
    let c = map.add(
        "c.sdl",
        b"def Leg { cube }\ndef Table {\n  use Leg\n}\nuse Table\n".to_vec(),
    );

    let mut diags = vec![
        Diagnostic::new(
            registry::UNKNOWN_KEYWORD,
            sp(a, 0, 5),
            "unknown keyword `sphre`",
        )
        .with_primary_label("not an SDL keyword")
        .with_help("did you mean `sphere`?")
        // Already quoted by the help line: not repeated in `human`, a span in `json`.
        .with_fix("", sp(a, 0, 5), "sphere", Applicability::MaybeIncorrect),
        // A secondary label in another file gets a box of its own.
        Diagnostic::new(
            registry::MACRO_REDEFINED,
            sp(c, 21, 26),
            "`Table` is defined twice",
        )
        .with_primary_label("second definition")
        .with_label(sp(a, 0, 5), "first definition (in another file)"),
        // A primary label without text still gets its underline.
        Diagnostic::new(
            registry::UNMATCHED_CLOSE_BRACE,
            sp(c, 39, 40),
            "unmatched `}`",
        ),
        // The dash is bytes 20..23 of line 2; `cube` after it is bytes 29..33.
        Diagnostic::new(
            registry::TYPOGRAPHIC_MINUS,
            sp(a, 20, 23),
            "typographic dash used as a minus sign",
        )
        .with_primary_label("this is U+2013, not `-`")
        .with_label(sp(a, 29, 33), "the statement after it")
        .with_note("SDL numbers use the ASCII hyphen-minus")
        .with_fix("", sp(a, 20, 23), "-", Applicability::MachineApplicable),
        Diagnostic::new(
            registry::INVALID_CHARACTER,
            sp(b, 7, 8),
            "invalid character 0x96",
        )
        .with_primary_label("not valid UTF-8"),
        Diagnostic::new(
            registry::UNTERMINATED_DEF,
            sp(b, 33, 33),
            "unterminated `def` of `Foo`",
        )
        .with_primary_label("the file ends here")
        .with_label(sp(b, 22, 23), "this `{` is never closed")
        .with_fix(
            "close the body",
            sp(b, 33, 33),
            "}\n",
            Applicability::MaybeIncorrect,
        ),
        Diagnostic::new(
            registry::EXPECTED_NUMBER,
            sp(a, 500, 900),
            "span past the end of the file",
        )
        .with_primary_label("clamped"),
        Diagnostic::new(
            registry::EXPECTED_WORD,
            sp(a, 21, 22),
            "span starting and ending inside a UTF-8 sequence",
        )
        .with_primary_label("widened to the dash"),
        Diagnostic::new(
            registry::EXPECTED_NUMBER,
            sp(FileId(99), 3, 4),
            "span in a file that is not loaded",
        )
        .with_note("shown without a snippet"),
        Diagnostic::new(
            registry::NON_INTEGRAL,
            sp(c, 10, 14),
            "cube inside two macros",
        )
        .with_primary_label("here")
        .with_expansion(vec![
            ExpansionStep {
                name: "Leg".into(),
                use_span: sp(c, 31, 38),
                def_span: sp(c, 4, 7),
            },
            ExpansionStep {
                name: "Table".into(),
                use_span: sp(c, 41, 50),
                def_span: sp(c, 21, 26),
            },
        ]),
    ];
    crate::sort(&mut diags);
    (map, diags)
}

fn config(format: Format) -> Config {
    Config {
        format,
        color: false,
    }
}

#[test]
fn human() {
    let (map, diags) = cases();
    insta::assert_snapshot!(render(&diags, &map, &config(Format::Human)));
}

#[test]
fn short_format() {
    let (map, diags) = cases();
    insta::assert_snapshot!(render(&diags, &map, &config(Format::Short)));
}

#[test]
fn json() {
    let (map, diags) = cases();
    let text = render(&diags, &map, &config(Format::Json));
    let mut pretty = String::new();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), diags.len(), "one line per diagnostic");
    for (line, d) in lines.iter().zip(&diags) {
        let mut v: serde_json::Value = serde_json::from_str(line).expect("valid JSON");
        // The code page and the human rendering are checked here and redacted from the
        // snapshot, so that editing a page or the human format does not churn this one.
        assert_eq!(v["code"]["explanation"], d.code.info().explanation);
        let human = render(std::slice::from_ref(d), &map, &config(Format::Human));
        assert_eq!(
            v["rendered"].as_str().map(|s| format!("{s}\n")),
            Some(human)
        );
        v["code"]["explanation"] = "<code page>".into();
        v["rendered"] = "<human rendering>".into();
        pretty.push_str(&serde_json::to_string_pretty(&v).expect("serialises"));
        pretty.push('\n');
    }
    insta::assert_snapshot!(pretty);
}

#[test]
fn human_has_no_trailing_whitespace_and_colour_is_optional() {
    let (map, diags) = cases();
    let plain = render(&diags, &map, &config(Format::Human));
    assert!(plain.lines().all(|l| l == l.trim_end()));
    assert!(!plain.contains('\x1b'));
    let coloured = render(
        &diags,
        &map,
        &Config {
            format: Format::Human,
            color: true,
        },
    );
    assert!(coloured.contains("\x1b["));
    assert!(coloured.contains('╭'), "unicode glyphs with colour");
}

/// Every span over a text full of traps, in every format: nothing may panic, the header
/// always comes first, and `short` always gives exactly one line.
#[test]
fn no_span_panics() {
    let text =
        b"a\xe2\x80\x93b\t\xf0\x9f\x98\x80\r\n\x96\x0b\x0c\xc2\x85 \xe2\x80\xa8x\ry\n\n".to_vec();
    let len = text.len() as u32;
    let mut map = SourceMap::new();
    let f = map.add("t.sdl", text);
    let empty = map.add("e.sdl", Vec::new());
    for file in [f, empty] {
        for start in 0..=len + 2 {
            for end in start..=len + 2 {
                let d = Diagnostic::new(registry::INVALID_CHARACTER, sp(file, start, end), "m")
                    .with_primary_label("p")
                    .with_label(sp(file, end, end + 1), "s");
                let ds = [d];
                for format in [Format::Human, Format::Short, Format::Json] {
                    let out = render(&ds, &map, &config(format));
                    assert!(out.starts_with(match format {
                        Format::Human => "error[SDL0001]: m\n",
                        Format::Short => "",
                        Format::Json => "{",
                    }));
                    if format == Format::Short {
                        assert_eq!(out.lines().count(), 1);
                    }
                }
            }
        }
    }
}

#[test]
fn ariadne_lines_agree_with_sdlc_span() {
    // A form feed and a lone CR are not line breaks in SDL; the box header must say line 2.
    let mut map = SourceMap::new();
    let f = map.add("t.sdl", b"a\x0cb\rc\nsphre\n".to_vec());
    let d = Diagnostic::new(
        registry::UNKNOWN_KEYWORD,
        sp(f, 6, 11),
        "unknown keyword `sphre`",
    );
    let out = render(&[d], &map, &config(Format::Human));
    assert!(out.contains("[ t.sdl:2:1 ]"), "{out}");
    assert!(out.contains(" 2 | sphre"), "{out}");
}

#[test]
fn long_lines_are_not_quoted() {
    let mut text = b"sphere\n".to_vec();
    text.extend(std::iter::repeat_n(b'x', 5000));
    text.extend_from_slice(b" sphre\ncube\n");
    let mut map = SourceMap::new();
    let f = map.add("long.sdl", text);
    let d = Diagnostic::new(
        registry::UNKNOWN_KEYWORD,
        sp(f, 5008, 5013),
        "unknown keyword `sphre`",
    )
    .with_primary_label("not an SDL keyword")
    .with_label(sp(f, 0, 6), "context on a short line")
    .with_help("did you mean `sphere`?");
    let out = render(std::slice::from_ref(&d), &map, &config(Format::Human));
    assert!(out.len() < 1000, "{out}");
    insta::assert_snapshot!(out);
    // Without a label on a short line: the location alone, and the notes.
    let d = Diagnostic {
        labels: d.labels[..1].to_vec(),
        ..d
    };
    insta::assert_snapshot!("long_line_only", render(&[d], &map, &config(Format::Human)));
}

#[test]
fn a_diagnostic_without_labels_still_renders() {
    let mut map = SourceMap::new();
    map.add("t.sdl", b"cube\n".to_vec());
    let mut d = Diagnostic::new(registry::INPUT_TOO_LARGE, Span::default(), "too large");
    d.labels.clear();
    for format in [Format::Human, Format::Short, Format::Json] {
        let out = render(std::slice::from_ref(&d), &map, &config(format));
        assert!(out.contains("too large"), "{out}");
    }
}

/// Random texts made of awkward pieces (multi-byte characters, invalid bytes, every kind of
/// line break, tabs) with random labels, fixes and expansion chains: no format may panic,
/// `short` gives one line per diagnostic and `json` one valid object per line.
#[test]
fn random_texts_and_spans_never_panic() {
    const PIECES: &[&[u8]] = &[
        b"a",
        b"sphere",
        b" ",
        b"\t",
        b"\n",
        b"\r\n",
        b"\r",
        b"\x0b",
        b"\x0c",
        b"\xc2\x85",
        b"\xe2\x80\xa8",
        b"\xe2\x80\x93",
        b"\xf0\x9f\x98\x80",
        b"\x96",
        b"\xe2\x80",
        b"\xff",
        b"{",
        b"}",
    ];
    let mut state = 0x2545_f491_4f6c_dd1d_u64;
    let mut next = move |n: u64| {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state % n.max(1)
    };
    for _ in 0..400 {
        let mut text = Vec::new();
        for _ in 0..next(24) {
            text.extend_from_slice(PIECES[next(PIECES.len() as u64) as usize]);
        }
        let len = text.len() as u64;
        let mut map = SourceMap::new();
        let f = map.add("r.sdl", text);
        let span = |next: &mut dyn FnMut(u64) -> u64| {
            let a = next(len + 3) as u32;
            let b = next(len + 3) as u32;
            sp(f, a.min(b), a.max(b))
        };
        let mut diags = Vec::new();
        for _ in 0..3 {
            let mut d = Diagnostic::new(registry::UNKNOWN_KEYWORD, span(&mut next), "m")
                .with_primary_label("p");
            for _ in 0..next(3) {
                d = d.with_label(span(&mut next), "s");
            }
            if next(2) == 0 {
                d = d.with_fix("", span(&mut next), "x\ny", Applicability::MaybeIncorrect);
            }
            if next(2) == 0 {
                d = d.with_note("n\nsecond line").with_help("h");
            }
            let steps = (0..next(3))
                .map(|i| ExpansionStep {
                    name: format!("M{i}"),
                    use_span: span(&mut next),
                    def_span: span(&mut next),
                })
                .collect();
            diags.push(d.with_expansion(steps));
        }
        crate::sort(&mut diags);
        let human = render(&diags, &map, &config(Format::Human));
        assert!(human.lines().all(|l| l == l.trim_end()));
        let short = render(&diags, &map, &config(Format::Short));
        assert_eq!(short.lines().count(), diags.len());
        let json = render(&diags, &map, &config(Format::Json));
        for line in json.lines() {
            let v: serde_json::Value = serde_json::from_str(line).expect("valid JSON");
            assert!(v["spans"].as_array().is_some_and(|s| !s.is_empty()));
        }
    }
}

/// A scene (or a message quoting it) cannot send escape sequences or bidirectional overrides
/// to the terminal, and the replacements keep every column where it was.
#[test]
fn control_characters_are_neutralised() {
    let mut map = SourceMap::new();
    let f = map.add(
        "t.sdl",
        "\u{feff}cube \x1b[2J \u{202e}sphre\u{202c} \u{9b}x\n"
            .as_bytes()
            .to_vec(),
    );
    let start = "\u{feff}cube \x1b[2J \u{202e}".len() as u32;
    let d = Diagnostic::new(
        registry::UNKNOWN_KEYWORD,
        sp(f, start, start + 5),
        "unknown keyword `\x1b[31m\u{202e}x`",
    )
    .with_primary_label("label \x07")
    .with_note("note \x1b]0;title\x07");
    for format in [Format::Human, Format::Short] {
        let out = render(std::slice::from_ref(&d), &map, &config(format));
        assert!(
            !out.chars()
                .any(|c| (c.is_control() && c != '\n') || is_bidi_control(c)),
            "{out:?}"
        );
    }
    insta::assert_snapshot!(render(&[d], &map, &config(Format::Human)));
}

/// Labels on the same span, a label inside a multi-line one (one box, not two), and a span on
/// a CRLF line end.
#[test]
fn overlapping_and_multiline_labels() {
    let mut map = SourceMap::new();
    let f = map.add("t.sdl", b"def A {\r\n  cube\r\n}\r\nuse A\r\n".to_vec());
    let ds = [
        Diagnostic::new(registry::UNKNOWN_KEYWORD, sp(f, 0, 5), "same span")
            .with_primary_label("p")
            .with_label(sp(f, 0, 5), "s"),
        Diagnostic::new(registry::UNKNOWN_KEYWORD, sp(f, 0, 20), "multi-line")
            .with_primary_label("whole def")
            .with_label(sp(f, 11, 15), "inner"),
        Diagnostic::new(registry::UNKNOWN_KEYWORD, sp(f, 7, 9), "crlf")
            .with_primary_label("line end"),
    ];
    insta::assert_snapshot!(render(&ds, &map, &config(Format::Human)));
}
