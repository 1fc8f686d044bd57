//! The measurements as JSON data files beside the reports (`accuracy-data.json`,
//! `tessellation-data.json`), from which `sdlc-accuracy plot` redraws the figures without
//! measuring again.
//!
//! JSON has no NaN or infinity, which measurements do produce (PSNR of equal images, a time
//! POV-Ray did not report), so every float goes through [`float`]: finite values as numbers,
//! the others as the strings `"NaN"`, `"inf"` and `"-inf"`.

use serde::Serialize;
use serde::de::DeserializeOwned;
use std::path::Path;

/// `#[serde(with = "crate::data::float")]` for an `f64` that may be non-finite.
pub mod float {
    use serde::{Deserialize, Deserializer, Serializer, de::Error};

    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        if v.is_finite() {
            s.serialize_f64(*v)
        } else if v.is_nan() {
            s.serialize_str("NaN")
        } else if *v > 0.0 {
            s.serialize_str("inf")
        } else {
            s.serialize_str("-inf")
        }
    }

    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Float {
        Number(f64),
        Text(String),
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        match Float::deserialize(d)? {
            Float::Number(v) => Ok(v),
            Float::Text(t) => match t.as_str() {
                "NaN" => Ok(f64::NAN),
                "inf" => Ok(f64::INFINITY),
                "-inf" => Ok(f64::NEG_INFINITY),
                _ => Err(D::Error::custom(format!("`{t}` is not a number"))),
            },
        }
    }
}

/// Writes `value` as pretty JSON (with a final newline) to `path`.
pub fn save<T: Serialize>(path: &Path, value: &T) -> Result<(), String> {
    let mut text = serde_json::to_string_pretty(value)
        .map_err(|e| format!("cannot encode {}: {e}", path.display()))?;
    text.push('\n');
    std::fs::write(path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))
}

/// Reads a data file written by [`save`].
pub fn load<T: DeserializeOwned>(path: &Path) -> Result<T, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    serde_json::from_str(&text).map_err(|e| format!("{} is not a data file: {e}", path.display()))
}

#[cfg(test)]
mod tests {
    use serde::{Deserialize, Serialize};

    #[derive(Debug, PartialEq, Serialize, Deserialize)]
    struct T {
        #[serde(with = "super::float")]
        v: f64,
    }

    #[test]
    fn non_finite_floats_round_trip() {
        for v in [0.25, f64::INFINITY, f64::NEG_INFINITY, 1e-300] {
            let s = serde_json::to_string(&T { v }).unwrap_or_default();
            let back: Result<T, _> = serde_json::from_str(&s);
            assert_eq!(back.ok(), Some(T { v }), "{s}");
        }
        let s = serde_json::to_string(&T { v: f64::NAN }).unwrap_or_default();
        assert_eq!(s, r#"{"v":"NaN"}"#);
        let back: Result<T, _> = serde_json::from_str(&s);
        assert!(back.is_ok_and(|t| t.v.is_nan()));
        assert!(serde_json::from_str::<T>(r#"{"v":"x"}"#).is_err());
    }
}
