//! The JSON schema of the IR, generated from the types (schemars) and committed as
//! `schema/sdlc-scene-ir-v1.schema.json`; a test fails when the committed file is stale.

use crate::Scene;

/// The schema as pretty JSON, ending in a newline.
pub fn schema_json() -> String {
    let schema = schemars::schema_for!(Scene);
    let mut s = serde_json::to_string_pretty(&schema).unwrap_or_default();
    s.push('\n');
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn committed_schema_is_current() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/schema/sdlc-scene-ir-v1.schema.json"
        );
        let fresh = schema_json();
        if std::env::var_os("UPDATE_SCHEMA").is_some() {
            std::fs::write(path, &fresh).expect("write the schema");
        }
        let committed = std::fs::read_to_string(path).unwrap_or_default();
        assert!(
            committed == fresh,
            "{path} is stale: regenerate it with `UPDATE_SCHEMA=1 cargo test -p sdlc-ir` and commit it"
        );
    }
}
