//! Fuzz target `lex_parse`: bytes → tokens → AST; spans and every diagnostic format checked.
//! The body is `sdlc_tests::fuzz::lex_parse` (tests/src/fuzz.rs), which `cargo test` also runs.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| sdlc_tests::fuzz::lex_parse(data));
