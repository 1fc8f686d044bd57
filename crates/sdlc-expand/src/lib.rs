//! Macro expansion (written by the expansion work).
