//! The SDL lexer: bytes in, tokens out, never failing.
//!
//! docs/language.md §1 defines the lexical structure: `!` starts a comment that runs to the
//! end of the line (any bytes inside); space, tab, CR, LF, VT and FF separate tokens; `{` and
//! `}` are always tokens of their own, even glued to a word; every other maximal run of bytes
//! is a **word**, and a word of C floating-literal form (with optional sign) is a **number**.
//!
//! [logos] does the splitting (whitespace, comments, braces, words); [`classify`] decides what a
//! word is. This crate may not depend on the diagnostics crate, so a problem is data on the
//! token: [`Token::Error`] for a word that cannot be used at all (a non-ASCII character, a
//! non-finite number) and [`Token::Number::dash`] for a number written with a typographic
//! minus (accepted, but the parser warns). The parser turns these into diagnostics.
//!
//! Invariants:
//! - lexing never fails and never panics: every byte of the input is in exactly one token,
//!   one comment or one run of whitespace;
//! - tokens come in source order, with non-empty, non-overlapping byte spans inside the input;
//! - a word token's bytes contain no whitespace, no brace and no `!`;
//! - the last token counts even when the file does not end in whitespace.

use logos::Logos;
use std::ops::Range;

/// What the splitter sees. Classification of words happens afterwards, in [`classify`], so
/// that the number grammar (and its error cases) is ordinary, testable Rust.
#[derive(Logos, Clone, Copy, Debug, PartialEq, Eq)]
#[logos(utf8 = false)]
#[logos(skip r"[ \t\r\n\x0B\x0C]+")]
#[logos(skip(r"!(?-u:[^\n])*", allow_greedy = true))]
enum Raw {
    #[token("{")]
    LBrace,
    #[token("}")]
    RBrace,
    #[regex(r"(?-u:[^ \t\r\n\x0B\x0C{}!])+")]
    Word,
}

/// A token. `Copy` and 16 bytes, so token vectors stay cheap.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Token {
    /// A word that is not a number (a keyword, a name, a file name, or garbage).
    Word,
    /// A finite number. `dash` is the length in bytes (1 or 3) of a typographic minus that
    /// starts the token and was read as `-` (0 when the token is plain ASCII).
    Number {
        value: f64,
        dash: u8,
    },
    LBrace,
    RBrace,
    /// A word that cannot be used; the parser reports it once and skips it.
    Error(LexError),
}

/// Why a word is a [`Token::Error`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LexError {
    /// A non-ASCII character outside a comment: `offset` bytes into the token, `len` bytes
    /// long (a whole UTF-8 sequence, or 1 for a byte that is not valid UTF-8).
    NonAscii { offset: u32, len: u8 },
    /// A word of number form whose value is not finite (`1e999`).
    NotFinite,
}

/// Lexes `src` into tokens with their byte spans.
///
/// Spans are `u32`: sdlc refuses inputs above its size limit long before 4 GiB; offsets that
/// would not fit are saturated rather than wrapped, so spans stay ordered.
pub fn lex(src: &[u8]) -> Vec<(Token, Range<u32>)> {
    let mut out = Vec::with_capacity(src.len() / 4 + 1);
    lex_into(src, |tok, span| out.push((tok, span)));
    out
}

/// Lexes `src`, calling `sink` with each token and its span in source order.
pub fn lex_into(src: &[u8], mut sink: impl FnMut(Token, Range<u32>)) {
    for (tok, span) in Lexer::new(src) {
        sink(tok, span);
    }
}

/// The tokens of a source, one at a time, with their byte spans: what [`lex`] collects. The
/// parser pulls from it as it goes, so no token vector is ever built.
#[derive(Debug)]
pub struct Lexer<'a> {
    raw: logos::Lexer<'a, Raw>,
}

impl<'a> Lexer<'a> {
    pub fn new(src: &'a [u8]) -> Self {
        Lexer {
            raw: Raw::lexer(src),
        }
    }
}

/// A token before its word is classified: what [`Lexer::next_piece`] gives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Piece<'a> {
    LBrace,
    RBrace,
    /// A maximal run of bytes that are not whitespace, braces or `!`; [`classify`] says
    /// what it is.
    Word(&'a [u8]),
}

impl<'a> Lexer<'a> {
    /// The next token with its span, its word not classified yet: a consumer that looks
    /// words up itself (the parser's keywords) can do so before [`classify`] scans them.
    /// `classify` of a `Word` piece is exactly the [`Token`] that [`Iterator::next`] gives.
    #[inline]
    pub fn next_piece(&mut self) -> Option<(Piece<'a>, Range<u32>)> {
        let raw = self.raw.next()?;
        let range = self.raw.span();
        let span = to_u32(range.start)..to_u32(range.end);
        let piece = match raw {
            Ok(Raw::LBrace) => Piece::LBrace,
            Ok(Raw::RBrace) => Piece::RBrace,
            Ok(Raw::Word) => Piece::Word(self.raw.slice()),
            // Every byte matches one of the patterns above, so logos has nothing to reject;
            // should that ever change, the bytes still become a token, never a failure.
            Err(()) => Piece::Word(self.raw.slice()),
        };
        Some((piece, span))
    }
}

impl Iterator for Lexer<'_> {
    type Item = (Token, Range<u32>);

    #[inline]
    fn next(&mut self) -> Option<(Token, Range<u32>)> {
        let (piece, span) = self.next_piece()?;
        let tok = match piece {
            Piece::LBrace => Token::LBrace,
            Piece::RBrace => Token::RBrace,
            Piece::Word(word) => classify(word),
        };
        Some((tok, span))
    }
}

fn to_u32(n: usize) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}

/// The typographic minus signs accepted in front of a number: U+2013 EN DASH and U+2212 MINUS
/// SIGN in UTF-8, and the Windows-1252 en dash byte 0x96.
const DASHES: [&[u8]; 3] = [b"\xe2\x80\x93", b"\xe2\x88\x92", b"\x96"];

/// Classifies one word (a maximal run of non-separator bytes).
#[inline]
pub fn classify(word: &[u8]) -> Token {
    // Most words are numbers, so they are read first, in one pass; a word `number` accepts
    // is ASCII (its form allows no other byte).
    if let Some(b'0'..=b'9' | b'+' | b'-' | b'.') = word.first()
        && let Some(v) = number(word)
    {
        return if v.is_finite() {
            Token::Number { value: v, dash: 0 }
        } else {
            Token::Error(LexError::NotFinite)
        };
    }
    if word.is_ascii() {
        return Token::Word;
    }
    // docs/language.md §5: a typographic minus counts only directly before an unsigned number.
    for dash in DASHES {
        if let Some(rest) = word.strip_prefix(dash)
            && rest.first().is_some_and(|b| *b != b'+' && *b != b'-')
            && rest.is_ascii()
            && let Some(v) = number(rest)
        {
            return if v.is_finite() {
                Token::Number {
                    value: -v,
                    dash: dash.len() as u8,
                }
            } else {
                Token::Error(LexError::NotFinite)
            };
        }
    }
    let offset = word.iter().position(|b| !b.is_ascii()).unwrap_or(0);
    let len = word
        .get(offset..)
        .and_then(|rest| rest.utf8_chunks().next())
        .and_then(|chunk| chunk.valid().chars().next().map(char::len_utf8))
        .unwrap_or(1);
    Token::Error(LexError::NonAscii {
        offset: to_u32(offset),
        len: len as u8,
    })
}

/// Parses `s` if it has the form of a decimal C floating literal with an optional sign:
/// `[+-]? (D+ (. D*)? | . D+) ([eE] [+-]? D+)?`. Returns the (possibly infinite) value.
///
/// Scene files are mostly short decimals (`0.018`, `-10`): a word of the form
/// `[+-]? D* (. D*)?` with 1 to 15 digits in all is read in one tight pass over its bytes and
/// converted exactly as `mantissa / 10^k` (both exact in `f64`, so the one division rounds
/// correctly: Clinger's fast path, the same bits as `f64::from_str`). Anything else (an
/// exponent, more digits, or not a number at all) goes to `number_general`.
#[inline]
pub fn number(s: &[u8]) -> Option<f64> {
    let (negative, body) = match s {
        [b'-', rest @ ..] => (true, rest),
        [b'+', rest @ ..] => (false, rest),
        _ => (false, s),
    };
    let mut mantissa: u64 = 0;
    // The index of the `.` in `body`, `usize::MAX` while none was seen.
    let mut dot = usize::MAX;
    for (i, &b) in body.iter().enumerate() {
        let d = b.wrapping_sub(b'0');
        if d < 10 {
            mantissa = mantissa.wrapping_mul(10).wrapping_add(u64::from(d));
        } else if b == b'.' && dot == usize::MAX {
            dot = i;
        } else {
            return number_general(s);
        }
    }
    let (digits, frac) = if dot == usize::MAX {
        (body.len(), 0)
    } else {
        (body.len() - 1, body.len() - 1 - dot)
    };
    if digits == 0 {
        return None; // `-`, `.`, `+.`, or nothing at all
    }
    // At most 15 digits: the mantissa is below 10^15 < 2^53, and so is exact; so is 10^frac.
    match POW10.get(frac) {
        Some(&p) if digits <= 15 => {
            // Through `i64` (the mantissa is below 2^53): one signed conversion, the same value.
            let v = mantissa as i64 as f64 / p;
            Some(if negative { -v } else { v })
        }
        _ => number_general(s),
    }
}

/// [`number`] for every form (and, before the tight pass existed, `number` itself): validates `s` and converts it, with Clinger's fast path for at
/// most 15 significant digits (leading zeros skipped) and no exponent, and `f64::from_str`
/// for the rest.
fn number_general(s: &[u8]) -> Option<f64> {
    let mut i = 0;
    let at = |i: usize| s.get(i).copied();
    let negative = at(0) == Some(b'-');
    if matches!(at(0), Some(b'+' | b'-')) {
        i += 1;
    }
    let mut mantissa: u64 = 0;
    let mut digits = 0u32; // significant digits accumulated (leading zeros skipped)
    let int_start = i;
    while let Some(b @ b'0'..=b'9') = at(i) {
        if mantissa != 0 || b != b'0' {
            digits += 1;
        }
        mantissa = mantissa.wrapping_mul(10).wrapping_add(u64::from(b - b'0'));
        i += 1;
    }
    let int_digits = i - int_start;
    let mut frac_digits = 0usize;
    if at(i) == Some(b'.') {
        i += 1;
        let frac_start = i;
        while let Some(b @ b'0'..=b'9') = at(i) {
            if mantissa != 0 || b != b'0' {
                digits += 1;
            }
            mantissa = mantissa.wrapping_mul(10).wrapping_add(u64::from(b - b'0'));
            i += 1;
        }
        frac_digits = i - frac_start;
    }
    if int_digits == 0 && frac_digits == 0 {
        return None;
    }
    let mut exponent = false;
    if matches!(at(i), Some(b'e' | b'E')) {
        exponent = true;
        i += 1;
        if matches!(at(i), Some(b'+' | b'-')) {
            i += 1;
        }
        let exp_start = i;
        while at(i).is_some_and(|b| b.is_ascii_digit()) {
            i += 1;
        }
        if i == exp_start {
            return None;
        }
    }
    if i != s.len() {
        return None;
    }
    if !exponent && digits <= 15 && frac_digits < POW10.len() {
        let v = mantissa as f64 / POW10[frac_digits];
        return Some(if negative { -v } else { v });
    }
    // The form checked above is a subset of what `f64::from_str` accepts (it is ASCII, and
    // `inf`/`nan` are excluded), so the parse cannot fail; a huge exponent gives infinity.
    std::str::from_utf8(s).ok()?.parse::<f64>().ok()
}

/// Powers of ten exactly representable in `f64`.
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// A readable one-line-per-token dump (`0..5 word "light"`), for snapshots and debugging.
pub fn lex_for_display(src: &[u8]) -> String {
    use std::fmt::Write;
    let mut out = String::new();
    for (tok, span) in lex(src) {
        let text = src
            .get(span.start as usize..span.end as usize)
            .unwrap_or(&[])
            .escape_ascii()
            .to_string();
        let _ = match tok {
            Token::Word => writeln!(out, "{span:?} word \"{text}\""),
            Token::Number { value, dash: 0 } => writeln!(out, "{span:?} number {value:?}"),
            Token::Number { value, dash } => {
                writeln!(
                    out,
                    "{span:?} number {value:?} (typographic minus, {dash} bytes)"
                )
            }
            Token::LBrace => writeln!(out, "{span:?} {{"),
            Token::RBrace => writeln!(out, "{span:?} }}"),
            Token::Error(e) => writeln!(out, "{span:?} error {e:?} \"{text}\""),
        };
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kinds(src: &[u8]) -> Vec<Token> {
        lex(src).into_iter().map(|(t, _)| t).collect()
    }

    fn spans(src: &[u8]) -> Vec<Range<u32>> {
        lex(src).into_iter().map(|(_, s)| s).collect()
    }

    fn num(v: f64) -> Token {
        Token::Number { value: v, dash: 0 }
    }

    #[test]
    fn numbers_of_every_c_form() {
        let cases: &[(&str, f64)] = &[
            ("1", 1.0),
            ("-2.", -2.0),
            (".5", 0.5),
            ("-.75", -0.75),
            ("+3", 3.0),
            ("1e-3", 0.001),
            ("-4.75071e-009", -4.75071e-9),
            (".312", 0.312),
            ("-5.33", -5.33),
            ("7.", 7.0),
            ("+4", 4.0),
            ("1E+2", 100.0),
            ("0", 0.0),
            ("-0", -0.0),
            ("1e-999", 0.0),
        ];
        for (s, v) in cases {
            assert_eq!(kinds(s.as_bytes()), vec![num(*v)], "{s}");
        }
    }

    #[test]
    fn fast_path_agrees_with_from_str() {
        let mut cases: Vec<String> = vec![
            "0.1".into(),
            "0.018".into(),
            "-8.9688".into(),
            "123456789012345".into(),
            "1234567890123456".into(),
            "0.000000000000000000001".into(),
            "00000.5".into(),
            "99999999999999999999".into(),
            ".0000000000000000000001234".into(),
            "-0.0".into(),
            // Around the fast path's bounds: 2^53, 19 and 20 digits, 22 and 23 decimals.
            "9007199254740992".into(),
            "9007199254740993".into(),
            "900719925474099.3".into(),
            "0.9007199254740993".into(),
            "9999999999999999999".into(),
            "1000000000000000000".into(),
            "0.0000000000000000000001".into(),
            "0.00000000000000000000001".into(),
            "4503599627370497.5".into(),
            "-.0".into(),
            "+7.".into(),
        ];
        let mut x = 0x9e3779b97f4a7c15u64;
        for i in 0..40_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let int = x % 100_000;
            let frac = (x >> 20) % 1_000_000;
            let width = ((x >> 40) % 7) as usize;
            cases.push(format!("{int}.{frac:0width$}"));
            if i % 2 == 0 {
                // Long ones: up to 21 digits, either side of the point.
                let big = x % 10_000_000_000_000_000_000;
                let at = ((x >> 50) % 20) as usize;
                let digits = big.to_string();
                let at = at.min(digits.len());
                cases.push(format!("{}.{}", &digits[..at], &digits[at..]));
                cases.push(format!("{digits}{}", (x >> 60) % 10));
            }
        }
        for c in cases {
            let want: f64 = c.parse().expect("valid");
            let got = number(c.as_bytes()).expect("number");
            assert_eq!(got.to_bits(), want.to_bits(), "{c}");
        }
    }

    #[test]
    fn a_list_with_typographic_minus() {
        // docs/language.md §5 accepts a typographic minus only directly before an unsigned
        // number: `1.5e–2` (a dash inside the exponent) is not a number.
        let src = ".312 -5.33 1e-3 \u{2013}2.5 \u{2212}1 1.5e\u{2013}2 7. +4 1E+2";
        let values: Vec<Option<f64>> = kinds(src.as_bytes())
            .into_iter()
            .map(|t| match t {
                Token::Number { value, .. } => Some(value),
                _ => None,
            })
            .collect();
        assert_eq!(
            values,
            vec![
                Some(0.312),
                Some(-5.33),
                Some(0.001),
                Some(-2.5),
                Some(-1.0),
                None,
                Some(7.0),
                Some(4.0),
                Some(100.0)
            ]
        );
        assert_eq!(
            kinds("1.5e\u{2013}2".as_bytes()),
            vec![Token::Error(LexError::NonAscii { offset: 4, len: 3 })]
        );
    }

    #[test]
    fn number_lookalikes_are_words() {
        for s in [
            "1.2.3", "5x", "3x", "nan", "inf", "NaN", "infinity", "1,2", "1e", "e5", "-", "+", ".",
            "-.", "1e+", "0x10", "1f", "++1", "--1", "1.5e-2.",
        ] {
            assert_eq!(kinds(s.as_bytes()), vec![Token::Word], "{s}");
        }
    }

    #[test]
    fn non_finite_number_is_an_error_token() {
        assert_eq!(
            kinds(b"1e999 -1e999 1e308"),
            vec![
                Token::Error(LexError::NotFinite),
                Token::Error(LexError::NotFinite),
                num(1e308)
            ]
        );
    }

    #[test]
    fn typographic_minus_before_an_unsigned_number() {
        // U+2013, U+2212 and the Windows-1252 byte 0x96
        let src = "scale 2 1.3 \u{2013}5.33 \u{2212}1 ".as_bytes();
        let mut src = src.to_vec();
        src.extend_from_slice(b"\x96.5");
        assert_eq!(
            kinds(&src),
            vec![
                Token::Word,
                num(2.0),
                num(1.3),
                Token::Number {
                    value: -5.33,
                    dash: 3
                },
                Token::Number {
                    value: -1.0,
                    dash: 3
                },
                Token::Number {
                    value: -0.5,
                    dash: 1
                },
            ]
        );
        // the span of `–5.33` is 7 bytes: the dash is 3
        assert_eq!(spans(&src)[3], 12..19);
    }

    #[test]
    fn typographic_minus_elsewhere_is_invalid() {
        // before a signed number, inside an exponent, alone, and an em dash
        for (s, offset, len) in [
            ("\u{2013}-1", 0, 3),
            ("1.5e\u{2013}2", 4, 3),
            ("\u{2013}", 0, 3),
            ("\u{2014}3", 0, 3),
            ("x\u{e9}", 1, 2),
        ] {
            assert_eq!(
                kinds(s.as_bytes()),
                vec![Token::Error(LexError::NonAscii { offset, len })],
                "{s}"
            );
        }
        assert_eq!(
            kinds(b"a\xffb \x96x"),
            vec![
                Token::Error(LexError::NonAscii { offset: 1, len: 1 }),
                Token::Error(LexError::NonAscii { offset: 0, len: 1 })
            ]
        );
    }

    #[test]
    fn comments_hold_any_bytes_and_end_words() {
        let src = b"cube!note \x96 \xff\xfe\r\nsphere ! \xe2\x80\x93 x\n!last";
        assert_eq!(kinds(src), vec![Token::Word, Token::Word]);
        assert_eq!(spans(src), vec![0..4, 16..22]);
    }

    #[test]
    fn braces_are_tokens_even_when_glued() {
        let src = b"def L{pop}def x{}}{";
        assert_eq!(
            kinds(src),
            vec![
                Token::Word,
                Token::Word,
                Token::LBrace,
                Token::Word,
                Token::RBrace,
                Token::Word,
                Token::Word,
                Token::LBrace,
                Token::RBrace,
                Token::RBrace,
                Token::LBrace
            ]
        );
        assert_eq!(spans(src)[3], 6..9);
        assert_eq!(spans(src)[5], 10..13);
    }

    #[test]
    fn all_six_whitespace_bytes_separate_and_crlf_is_normal() {
        let src = b"a b\tc\rd\ne\x0bf\x0cg\r\nh";
        assert_eq!(kinds(src).len(), 8);
        assert_eq!(spans(src).last(), Some(&(15..16)));
    }

    #[test]
    fn last_token_counts_without_trailing_newline() {
        assert_eq!(spans(b"push pop"), vec![0..4, 5..8]);
        assert_eq!(kinds(b"1.5"), vec![num(1.5)]);
    }

    #[test]
    fn empty_and_blank_inputs() {
        assert!(lex(b"").is_empty());
        assert!(lex(b" \n\t! only a comment").is_empty());
        assert!(lex(b"!").is_empty());
    }

    #[test]
    fn display_dump() {
        insta::assert_snapshot!(lex_for_display(b"light{ -2. 1e999 x\x96 \x96.5 }pop"), @r#"
        0..5 word "light"
        5..6 {
        7..10 number -2.0
        11..16 error NotFinite "1e999"
        17..19 error NonAscii { offset: 1, len: 1 } "x\x96"
        20..23 number -0.5 (typographic minus, 1 bytes)
        24..25 }
        25..28 word "pop"
        "#);
    }

    /// `number` and `number_general` (the reader before the tight pass) must agree on every
    /// input, bit for bit, and a number must be what `f64::from_str` reads.
    fn agrees_with_the_general_reader(
        s: &[u8],
    ) -> Result<(), proptest::test_runner::TestCaseError> {
        let fast = number(s).map(f64::to_bits);
        let general = number_general(s).map(f64::to_bits);
        proptest::prop_assert_eq!(fast, general, "{}", s.escape_ascii());
        if let Some(bits) = fast {
            let text = std::str::from_utf8(s).expect("a number is ASCII");
            let want: f64 = text.parse().expect("a number parses");
            proptest::prop_assert_eq!(bits, want.to_bits(), "{}", text);
        }
        Ok(())
    }

    #[test]
    fn tight_pass_bounds() {
        // 15 and 16 digits, with and without leading zeros, signs, and lone signs and dots.
        for s in [
            "",
            "-",
            "+",
            ".",
            "-.",
            "+.",
            "..",
            "0",
            "-0",
            "+0",
            "-0.",
            ".0",
            "0.",
            "00",
            "999999999999999",
            "9999999999999999",
            "99999999999999.9",
            "9999999999999.99",
            "0.00000000000001",
            "0.000000000000001",
            "0.0000000000000001",
            "-.000000000000001",
            "000000000000000000001",
            "1.2.3",
            "+-1",
            "-+1",
            "1-",
            "1e5",
            "1.5E-3",
            ".e1",
            "123456789012345.",
            ".123456789012345",
            "4.35",
            "0.3",
            "-7.9375",
            "1e",
            "9x",
        ] {
            agrees_with_the_general_reader(s.as_bytes()).expect(s);
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(20_000))]
        #[test]
        fn number_matches_the_general_reader_on_decimals(s in "[+-]?[0-9]{0,18}(\\.[0-9]{0,18})?") {
            agrees_with_the_general_reader(s.as_bytes())?;
        }

        #[test]
        fn number_matches_the_general_reader_on_number_bytes(s in "[-+.0-9eE]{0,24}") {
            agrees_with_the_general_reader(s.as_bytes())?;
        }

        #[test]
        fn number_matches_the_general_reader_on_any_bytes(s in proptest::collection::vec(proptest::num::u8::ANY, 0..24)) {
            agrees_with_the_general_reader(&s)?;
        }
    }

    const SEPARATORS: &[u8] = b" \t\r\n\x0b\x0c{}!";

    proptest::proptest! {
        #[test]
        fn spans_cover_input_in_order(src in proptest::collection::vec(proptest::num::u8::ANY, 0..300)) {
            let toks = lex(&src);
            let mut last = 0u32;
            for (tok, span) in &toks {
                proptest::prop_assert!(span.start >= last && span.start < span.end);
                proptest::prop_assert!(span.end as usize <= src.len());
                let bytes = &src[span.start as usize..span.end as usize];
                match tok {
                    Token::LBrace => proptest::prop_assert_eq!(bytes, b"{"),
                    Token::RBrace => proptest::prop_assert_eq!(bytes, b"}"),
                    _ => {
                        let separator = bytes.iter().any(|b| SEPARATORS.contains(b));
                        proptest::prop_assert!(!separator, "word holds a separator");
                    }
                }
                last = span.end;
            }
        }
    }
}
