//! Fuzz target `assemble`: bytes as tile parts (raw PNGs, or generated ones with mostly-right
//! `sdlc-*` chunks) → `sdlc::tiles::decode_part` and `assemble`: refused with a message or
//! assembled within the pixel limit, never a panic.
//! The body is `sdlc_tests::fuzz::assemble` (tests/src/fuzz.rs), which `cargo test` also runs.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| sdlc_tests::fuzz::assemble(data));
