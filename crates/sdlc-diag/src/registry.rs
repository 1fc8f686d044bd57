//! The code registry: every diagnostic code sdlc can emit, in one table.
//!
//! Each row gives the code, its kebab-case name, its default severity, the [`Stage`] that
//! emits it and a one-line summary;
//! the long explanation (what, why, example, fix) is `codes/SDLnnnn.md`, embedded at build time
//! and printed by `sdlc explain`. Ranges: `0xxx` lexing and syntax, `1xxx` def/use, `2xxx`
//! semantics and lowering, `3xxx` lints (warnings by default), `4xxx` IR input, `5xxx` render
//! time. A retired code keeps its row (marked retired in its summary) and is never reused.

use crate::model::Severity;
use std::fmt;

/// A diagnostic code: an index into [`CODES`].
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Code(u16);

impl Code {
    pub fn info(self) -> &'static CodeInfo {
        &CODES[self.0 as usize]
    }

    /// `"SDL0005"`.
    pub fn as_str(self) -> &'static str {
        self.info().code
    }

    pub fn name(self) -> &'static str {
        self.info().name
    }
}

impl fmt::Debug for Code {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.as_str())
    }
}

impl fmt::Display for Code {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The pipeline stage that emits a code: where its tests live and what running its page's
/// example takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// Reading the input file (the command-line driver).
    Read,
    /// The lexer and the parser (`sdlc-lexer`, `sdlc-parser`).
    Parse,
    /// Macro expansion (`sdlc-expand`).
    Expand,
    /// Lowering to the IR, with its files (`sdlc-lower`).
    Lower,
    /// Reading and validating IR input (`sdlc-ir`).
    Ir,
    /// Rendering (`sdlc-render`).
    Render,
}

/// One row of the registry.
#[derive(Debug)]
pub struct CodeInfo {
    pub code: &'static str,
    pub name: &'static str,
    pub severity: Severity,
    /// The stage that emits it (a code emitted by several is listed under the first).
    pub stage: Stage,
    pub summary: &'static str,
    /// The page `codes/<code>.md`: what, why, example, fix.
    pub explanation: &'static str,
}

/// Finds a code by its `SDLnnnn` spelling (case-insensitive) or its kebab-case name.
pub fn lookup(key: &str) -> Option<Code> {
    CODES
        .iter()
        .position(|c| c.code.eq_ignore_ascii_case(key) || c.name == key)
        .map(|i| Code(i as u16))
}

/// Every code, in registry order.
pub fn all() -> impl Iterator<Item = Code> {
    (0..CODES.len()).map(|i| Code(i as u16))
}

macro_rules! codes {
    ($( $konst:ident = $code:literal $name:literal $sev:ident $stage:ident $summary:literal; )*) => {
        /// The registry table, in code order.
        pub static CODES: &[CodeInfo] = &[
            $( CodeInfo {
                code: $code,
                name: $name,
                severity: Severity::$sev,
                stage: Stage::$stage,
                summary: $summary,
                explanation: include_str!(concat!("../codes/", $code, ".md")),
            }, )*
        ];
        codes!(@consts 0u16; $($konst)*);
    };
    (@consts $n:expr; $konst:ident $($rest:ident)*) => {
        pub const $konst: Code = Code($n);
        codes!(@consts $n + 1u16; $($rest)*);
    };
    (@consts $n:expr;) => {};
}

codes! {
    // 0xxx: lexing and syntax
    INVALID_CHARACTER       = "SDL0001" "invalid-character"        Error   Parse  "a byte outside a comment that is not part of SDL";
    TYPOGRAPHIC_MINUS       = "SDL0002" "typographic-minus"        Warning Parse  "a typographic dash used as a minus sign";
    NUMBER_NOT_FINITE       = "SDL0003" "number-not-finite"        Error   Parse  "a number too large to represent";
    UNKNOWN_KEYWORD         = "SDL0004" "unknown-keyword"          Error   Parse  "a word that is not an SDL keyword";
    EXPECTED_NUMBER         = "SDL0005" "expected-number"          Error   Parse  "a keyword is missing a number argument";
    EXPECTED_WORD           = "SDL0006" "expected-word"            Error   Parse  "a keyword is missing a name argument";
    UNEXPECTED_NUMBER       = "SDL0007" "unexpected-number"        Error   Parse  "a number where a statement should start";
    UNMATCHED_CLOSE_BRACE   = "SDL0008" "unmatched-close-brace"    Error   Parse  "a `}` that closes nothing";
    UNEXPECTED_OPEN_BRACE   = "SDL0009" "unexpected-open-brace"    Error   Parse  "a `{` outside a `def`";
    NESTING_TOO_DEEP        = "SDL0010" "nesting-too-deep"         Error   Parse  "braces nested deeper than the parser allows";
    PARAMETER_COUNT         = "SDL0011" "parameter-count-mismatch" Error   Parse  "`parameters` announces a different count than follows";
    INVALID_COUNT           = "SDL0012" "invalid-count"            Error   Parse  "a whole-number argument that is negative or too large";
    INPUT_TOO_LARGE         = "SDL0013" "input-too-large"          Error   Read   "the input file exceeds the size limit";
    // 1xxx: def/use
    UNDEFINED_MACRO         = "SDL1001" "undefined-macro"          Error   Expand "`use` of a name no `def` has defined";
    MACRO_REDEFINED         = "SDL1002" "macro-redefined"          Error   Expand "a second `def` of the same name";
    RECURSIVE_MACRO         = "SDL1003" "recursive-macro"          Error   Expand "a macro that uses itself, directly or through others";
    NESTED_DEF              = "SDL1004" "nested-def"               Error   Parse  "a `def` inside a macro body";
    INCOMPLETE_BODY         = "SDL1005" "incomplete-statement-in-body" Error   Parse  "a macro body that ends in the middle of a statement";
    UNTERMINATED_DEF        = "SDL1006" "unterminated-def"         Error   Parse  "a macro body with no closing `}`";
    INVALID_MACRO_NAME      = "SDL1007" "invalid-macro-name"       Error   Parse  "a macro name that is a keyword or not a valid name";
    EXPECTED_OPEN_BRACE     = "SDL1008" "expected-open-brace"      Error   Parse  "`def NAME` not followed by `{`";
    EXPANSION_TOO_DEEP      = "SDL1009" "expansion-too-deep"       Error   Expand "macro uses nested deeper than the limit";
    EXPANSION_TOO_LARGE     = "SDL1010" "expansion-too-large"      Error   Expand "macro expansion produces more statements than the limit";
    // 2xxx: semantics and lowering
    POP_UNDERFLOW           = "SDL2001" "pop-underflow"            Error   Lower  "`pop` with no matching `push`";
    SINGULAR_TRANSFORM      = "SDL2002" "singular-transform"       Error   Lower  "a transform that flattens space (a zero scale factor)";
    ZERO_ROTATION_AXIS      = "SDL2003" "zero-rotation-axis"       Error   Lower  "`rotate` about the zero vector";
    DUPLICATE_CAMERA        = "SDL2004" "duplicate-camera"         Error   Lower  "a second `camera` statement";
    MISSING_OPERAND         = "SDL2005" "missing-boolean-operand"  Error   Lower  "a boolean with fewer than two objects after it";
    INVALID_MATERIAL_VALUE  = "SDL2006" "invalid-material-value"   Error   Lower  "a material value that has no meaning (negative colour, speed of light <= 0)";
    MESH_FILE_UNREADABLE    = "SDL2007" "mesh-file-unreadable"     Error   Lower  "a `mesh` file that is missing or cannot be read";
    MESH_FORMAT             = "SDL2008" "mesh-format"              Error   Lower  "a `.3vn` mesh file that is malformed";
    PIXMAP_FILE_UNREADABLE  = "SDL2009" "pixmap-file-unreadable"   Error   Lower  "a `makePixmap` file that is missing or cannot be read";
    UNDEFINED_PIXMAP        = "SDL2010" "undefined-pixmap"         Error   Lower  "`texture k` with no `makePixmap k`";
    DEGENERATE_CAMERA       = "SDL2011" "degenerate-camera"        Error   Lower  "a camera whose eye, look-at point and up vector define no view";
    MESH_TOO_LARGE          = "SDL2012" "mesh-too-large"           Error   Lower  "a mesh with more vertices or faces than the limit";
    CSG_TOO_DEEP            = "SDL2013" "csg-too-deep"             Error   Lower  "booleans nested deeper than the limit";
    INVALID_SETTING         = "SDL2014" "invalid-setting"          Error   Lower  "a scene setting with no meaning (a negative view angle, a negative cut-off)";
    TRANSFORM_STACK_TOO_DEEP = "SDL2015" "transform-stack-too-deep" Error   Lower  "`push`es nested deeper than the limit";
    EXTRUDE_PROFILE         = "SDL2016" "extrude-profile"          Error   Lower  "an `extrude` profile file that is missing, unreadable or malformed";
    INVALID_SHAPE_ARGUMENT  = "SDL2017" "invalid-shape-argument"   Error   Lower  "a shape argument with no meaning (a `taperedTube` wall thicker than the tube)";
    // 3xxx: lints
    NON_INTEGRAL            = "SDL3001" "non-integral-number"      Warning Parse  "a whole-number argument with a fractional part";
    UNCLOSED_PUSH           = "SDL3002" "unclosed-push"            Warning Lower  "a `push` never popped";
    NEAR_SINGULAR_TRANSFORM = "SDL3003" "near-singular-transform"  Warning Lower  "a transform so close to singular that it will render badly";
    LIGHT_UNDER_TRANSFORM   = "SDL3004" "light-under-transform"    Warning Lower  "a `light` written under a transform, which does not move it";
    MATERIAL_OUT_OF_RANGE   = "SDL3005" "material-value-out-of-range" Warning Lower  "`transparency` or `reflectivity` outside [0, 1]";
    UNUSED_DEF              = "SDL3006" "unused-def"               Warning Expand "a macro that is never used";
    UNUSED_PIXMAP           = "SDL3007" "unused-pixmap"            Warning Lower  "a pixmap that no object uses";
    DEGENERATE_FACE         = "SDL3008" "degenerate-mesh-face"     Warning Lower  "a mesh face with no area";
    NO_OBJECTS              = "SDL3009" "no-objects"               Warning Lower  "a scene with no objects: the image shows only the background";
    NO_LIGHTS               = "SDL3010" "no-lights"                Warning Lower  "a scene with no light that shows its objects";
    BUILTIN_FOR_MISSING_MESH = "SDL3011" "builtin-for-missing-mesh" Warning Lower  "a missing `.3vn` file of one of Hill's polyhedra, replaced by the built-in shape";
    MISSING_FILE_ALLOWED    = "SDL3012" "missing-file-allowed"     Warning Lower  "a missing external file passed over under `--allow-missing`";
    EXTENSION_PARTLY_SUPPORTED = "SDL3013" "extension-partly-supported" Warning Lower  "a student extension that sdlc reads but does not draw in full";
    // 4xxx: IR input
    IR_SYNTAX               = "SDL4001" "ir-syntax"                Error   Ir     "IR input that is not valid JSON of the IR's shape";
    IR_VERSION              = "SDL4002" "ir-unknown-version"       Error   Ir     "IR of a format or major version this sdlc does not read";
    IR_BAD_REFERENCE        = "SDL4003" "ir-bad-reference"         Error   Ir     "an IR index out of range or not pointing backwards";
    IR_NON_FINITE           = "SDL4004" "ir-non-finite"            Error   Ir     "a non-finite number in the IR";
    IR_INVALID_VALUE        = "SDL4005" "ir-invalid-value"         Error   Ir     "an IR value outside its meaningful range";
    // 5xxx: render time
    PIXMAP_DECODE           = "SDL5001" "pixmap-decode"            Error   Render "a pixmap file that cannot be decoded as an image";
    IMAGE_TOO_LARGE         = "SDL5002" "image-too-large"          Error   Render "an output image (width x height x samples) above the limit";
    PIXMAP_TOO_LARGE        = "SDL5003" "pixmap-too-large"         Error   Render "a pixmap larger than the limit";
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every code has a page in the shape `sdlc explain` promises, titled with its own code
    /// and name, and codes and names are unique.
    #[test]
    fn every_code_has_a_complete_page() {
        let mut seen = std::collections::BTreeSet::new();
        for info in CODES {
            assert!(seen.insert(info.code), "{} twice", info.code);
            assert!(seen.insert(info.name), "{} twice", info.name);
            let title = format!("# {}: {}", info.code, info.name);
            assert_eq!(info.explanation.lines().next(), Some(title.as_str()));
            for section in ["## What", "## Why", "## Example", "## Fix"] {
                assert!(
                    info.explanation.lines().any(|l| l == section),
                    "{} has no `{section}` section",
                    info.code
                );
            }
            // The IR's codes show IR JSON; the others SDL. crates/sdlc/tests/code_pages.rs
            // runs every example.
            let fence = if info.stage == Stage::Ir {
                "```json"
            } else {
                "```sdl"
            };
            assert!(
                info.explanation.contains(fence),
                "{}: no {fence} example",
                info.code
            );
            assert_eq!(lookup(info.code), lookup(info.name));
        }
    }

    #[test]
    fn code_ranges_follow_the_registry_groups() {
        for info in CODES {
            let warning_by_range = info.code.starts_with("SDL3");
            if warning_by_range {
                assert_eq!(info.severity, Severity::Warning, "{}", info.code);
            }
        }
    }
}
