//! Fuzz target `ir_json`: bytes as IR JSON → read → (if valid) render 4×4, never a panic.
//! The body is `sdlc_tests::fuzz::ir_json` (tests/src/fuzz.rs), which `cargo test` also runs.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| sdlc_tests::fuzz::ir_json(data));
