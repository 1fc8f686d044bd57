//! The argument names of every keyword's signature, for hover and completion snippets. The
//! kinds and the meaning come from the keyword table (`sdlc_parser::KEYWORDS`); a test checks
//! that every keyword with arguments has exactly as many names here as its signature has.

use sdlc_parser::{ArgKind, Keyword, KeywordInfo};

/// The names of `keyword`'s arguments (for `parameters`: the count, then the numbers).
pub fn arg_names(keyword: Keyword) -> &'static [&'static str] {
    match keyword.name() {
        "background" | "globalAmbient" | "ambient" | "diffuse" | "specular" | "emissive" => {
            &["r", "g", "b"]
        }
        "minReflectivity" | "minTransparency" => &["cutoff"],
        "maxRecursionDepth" => &["depth"],
        "light" => &["x", "y", "z", "r", "g", "b"],
        "camera" => &[
            "eyeX", "eyeY", "eyeZ", "lookX", "lookY", "lookZ", "upX", "upY", "upZ", "fov",
        ],
        "translate" => &["dx", "dy", "dz"],
        "scale" => &["sx", "sy", "sz"],
        "rotate" => &["angle", "ux", "uy", "uz"],
        "specularExponent" => &["exponent"],
        "specularFraction" => &["fraction"],
        "surfaceRoughness" => &["slope"],
        "speedOfLight" => &["speed"],
        "transparency" => &["fraction"],
        "reflectivity" => &["fraction"],
        "texture" | "textureType" => &["kind"],
        "parameters" => &["n", "p1 … pn"],
        "makePixmap" => &["slot", "file"],
        "taperedCylinder" => &["s"],
        "mesh" | "extrude" | "backgroundImage" => &["file"],
        "texturedCube" => &["t1", "t2", "t3", "t4", "t5", "t6"],
        "taperedTube" => &["s", "thickness"],
        "def" | "use" => &["NAME"],
        _ => &[],
    }
}

/// `rotate angle ux uy uz`.
pub fn signature(info: &KeywordInfo) -> String {
    let mut s = info.name.to_string();
    for n in arg_names(info.keyword) {
        s.push(' ');
        s.push_str(n);
    }
    if info.keyword == Keyword::Def {
        s.push_str(" { … }");
    }
    s
}

/// The completion snippet: `rotate ${1:angle} ${2:ux} ${3:uy} ${4:uz}`.
pub fn snippet(info: &KeywordInfo) -> String {
    let mut s = info.name.to_string();
    let names = arg_names(info.keyword);
    if info.args == [ArgKind::CountedF] {
        s.push_str(" ${1:n} ${2:p1}");
        return s;
    }
    for (i, n) in names.iter().enumerate() {
        s.push_str(&format!(" ${{{}:{n}}}", i + 1));
    }
    if info.keyword == Keyword::Def {
        s.push_str(" {\n\t$0\n}");
    }
    s
}

/// What kind of value an argument is, in words.
pub fn kind_word(kind: ArgKind) -> &'static str {
    match kind {
        ArgKind::F => "a number",
        ArgKind::N => "a whole number",
        ArgKind::W => "a word",
        ArgKind::CountedF => "a count, then that many numbers",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_signature_has_a_name_per_argument() {
        for k in sdlc_parser::KEYWORDS {
            let names = arg_names(k.keyword);
            let want = if k.args == [ArgKind::CountedF] {
                2
            } else {
                k.args.len()
            };
            assert_eq!(names.len(), want, "{}", k.name);
        }
    }
}
