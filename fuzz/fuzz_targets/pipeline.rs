//! Fuzz target `pipeline`: bytes → parse → expand → lower; diagnostics and (when error-free) the IR checked.
//! The body is `sdlc_tests::fuzz::pipeline` (tests/src/fuzz.rs), which `cargo test` also runs.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| sdlc_tests::fuzz::pipeline(data));
