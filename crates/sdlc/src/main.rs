//! The `sdlc` command line (written by the CLI work).
fn main() {}
