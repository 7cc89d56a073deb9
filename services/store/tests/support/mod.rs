//! Shared fixtures of the store tests: a checker for the JSON Schema subset used in `schema/`,
//! temp data directories, and the Python reader.

use serde_json::Value;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// The repository's `schema/` folder.
pub fn schema_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../schema")
}

fn resolve<'a>(schema: &'a Value, root: &'a Value) -> &'a Value {
    match schema.get("$ref").and_then(Value::as_str) {
        Some(reference) => reference
            .trim_start_matches("#/")
            .split('/')
            .fold(root, |node, part| &node[part]),
        None => schema,
    }
}

fn type_matches(value: &Value, kind: &str) -> bool {
    match kind {
        "object" => value.is_object(),
        "array" => value.is_array(),
        "string" => value.is_string(),
        "boolean" => value.is_boolean(),
        "integer" => value.is_i64() || value.is_u64(),
        "number" => value.is_number(),
        "null" => value.is_null(),
        _ => false,
    }
}

/// Checks `value` against `schema`, recording the declared paths it exercised in `seen`.
pub fn check_value(
    value: &Value,
    schema: &Value,
    root: &Value,
    path: &str,
    seen: &mut BTreeSet<String>,
) -> Result<(), String> {
    let schema = resolve(schema, root);
    if let Some(options) = schema.get("enum").and_then(Value::as_array) {
        if !options.contains(value) {
            return Err(format!("{path}: {value} is not one of {options:?}"));
        }
    }
    if let Some(kind) = schema.get("type") {
        let kinds: Vec<&str> = match kind {
            Value::String(k) => vec![k.as_str()],
            Value::Array(ks) => ks.iter().filter_map(Value::as_str).collect(),
            _ => vec![],
        };
        if !kinds.iter().any(|k| type_matches(value, k)) {
            return Err(format!("{path}: {value} is not of type {kinds:?}"));
        }
    }
    if let Some(object) = value.as_object() {
        let props = schema.get("properties").and_then(Value::as_object);
        for required in schema
            .get("required")
            .and_then(Value::as_array)
            .into_iter()
            .flatten()
            .filter_map(Value::as_str)
        {
            if !object.contains_key(required) {
                return Err(format!("{path}: required field `{required}` missing"));
            }
        }
        for (key, item) in object {
            if let Some(prop) = props.and_then(|p| p.get(key)) {
                let sub = format!("{path}.{key}");
                seen.insert(sub.clone());
                check_value(item, prop, root, &sub, seen)?;
            } else {
                match schema.get("additionalProperties") {
                    Some(Value::Bool(false)) => {
                        return Err(format!(
                            "{path}: field `{key}` is not declared in the schema"
                        ))
                    }
                    Some(extra @ Value::Object(_)) => {
                        let sub = format!("{path}.*");
                        seen.insert(sub.clone());
                        check_value(item, extra, root, &sub, seen)?;
                    }
                    _ => {}
                }
            }
        }
    }
    if let (Some(items), Some(array)) = (schema.get("items"), value.as_array()) {
        let sub = format!("{path}[]");
        for item in array {
            check_value(item, items, root, &sub, seen)?;
        }
    }
    Ok(())
}

/// Every property path a schema declares (`.players[].pos_m.x`, `.attributes.*`).
pub fn declared_paths(schema: &Value, root: &Value, path: &str, out: &mut BTreeSet<String>) {
    let schema = resolve(schema, root);
    if let Some(props) = schema.get("properties").and_then(Value::as_object) {
        for (key, prop) in props {
            let sub = format!("{path}.{key}");
            out.insert(sub.clone());
            declared_paths(prop, root, &sub, out);
        }
    }
    if let Some(extra @ Value::Object(_)) = schema.get("additionalProperties") {
        let sub = format!("{path}.*");
        out.insert(sub.clone());
        declared_paths(extra, root, &sub, out);
    }
    if let Some(items) = schema.get("items") {
        declared_paths(items, root, &format!("{path}[]"), out);
    }
}

/// Runs `tests/read_mcap.py` on `file` with `python3` and returns its JSON summary. Panics
/// with a clear message when python3 or the `mcap` package is missing: this test never skips.
pub fn python_read_mcap(file: &Path) -> Value {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/read_mcap.py");
    let output = match std::process::Command::new("python3")
        .arg(&script)
        .arg(file)
        .output()
    {
        Ok(o) => o,
        Err(e) => panic!(
            "cannot run python3 ({e}): this test needs python3 and the `mcap` package \
             (`pip install mcap`)"
        ),
    };
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        output.status.code() != Some(3),
        "the Python package `mcap` is missing: run `pip install mcap` ({stderr})"
    );
    assert!(
        output.status.success(),
        "python mcap reader failed on {}: {stderr}",
        file.display()
    );
    serde_json::from_slice(&output.stdout).expect("reader prints JSON")
}

/// A child process killed and reaped when the test lets go of it, pass or fail: the writer
/// child runs forever until killed.
pub struct Reaped(pub std::process::Child);

impl std::ops::Deref for Reaped {
    type Target = std::process::Child;
    fn deref(&self) -> &std::process::Child {
        &self.0
    }
}

impl std::ops::DerefMut for Reaped {
    fn deref_mut(&mut self) -> &mut std::process::Child {
        &mut self.0
    }
}

impl Drop for Reaped {
    fn drop(&mut self) {
        // Already reaped by the test: kill fails harmlessly and wait returns the stored status.
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}
