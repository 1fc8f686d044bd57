//! Fuzz target `ir_roundtrip`: bytes → compile → IR JSON → read back: equal, byte-stable, deterministic.
//! The body is `sdlc_tests::fuzz::ir_roundtrip` (tests/src/fuzz.rs), which `cargo test` also runs.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| sdlc_tests::fuzz::ir_roundtrip(data));
