//! Fuzz target `ir_render`: structure-aware arbitrary IR → validate → render 4×4, never a panic.
//! The body is `sdlc_tests::fuzz::ir_render` (tests/src/fuzz.rs), which `cargo test` also runs.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    sdlc_tests::fuzz::ir_render(data);
});
