//! Fuzz target `fmt`: see `sdlc_tests::fuzz::fmt` (tests/src/fuzz.rs), which `cargo test` also runs.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| sdlc_tests::fuzz::fmt(data));
