//! The SDL lexer over bytes (written by the front-end work).
