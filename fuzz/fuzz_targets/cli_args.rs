//! Fuzz target `cli_args`: NUL-separated arguments → the CLI's clap definition → the command,
//! in-process in a temporary work directory: exit 0/1/2, never a panic, nothing written beside.
//! The body is `sdlc_tests::fuzz::cli_args` (tests/src/fuzz.rs), which `cargo test` also runs.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = sdlc_tests::fuzz::cli_args(data);
});
