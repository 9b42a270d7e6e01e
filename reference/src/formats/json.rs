//! JSON documents with a `"format"` / `"version"` header (`params.json`, reports, strokes).
//!
//! Every document is a JSON object whose first two keys are `"format": "<name>"` and
//! `"version": 1`, followed by the value's own keys in their declared order; it is
//! pretty-printed with a trailing newline, so the same value always gives the same bytes.
//!
//! References: RFC 8259 (JSON); serde_json documentation.

use std::path::Path;

use serde::de::DeserializeOwned;
use serde::Serialize;
use serde_json::{Map, Value};

use super::{read_bytes, write_atomic, FileError, DEFAULT_MAX_FILE_BYTES};

/// The only document version written and read.
pub const VERSION: u64 = 1;

/// Writes `value`, which must serialise to a JSON object without `format` or `version` keys
/// of its own, as `{"format": format, "version": 1, ...value's keys}`: pretty-printed,
/// trailing newline, written atomically.
pub fn write<T: Serialize>(path: &Path, format: &str, value: &T) -> Result<(), FileError> {
    let fields = match serde_json::to_value(value) {
        Ok(Value::Object(fields)) => fields,
        Ok(other) => {
            return Err(FileError::new(
                path,
                format!("can only write a JSON object, not {}", kind(&other)),
            ))
        }
        Err(e) => return Err(FileError::new(path, format!("cannot encode JSON: {e}"))),
    };
    if let Some(key) = ["format", "version"]
        .iter()
        .find(|k| fields.contains_key(**k))
    {
        return Err(FileError::new(
            path,
            format!("the value has its own \"{key}\" key, which the header would overwrite"),
        ));
    }
    let mut doc = Map::new();
    doc.insert("format".into(), Value::String(format.into()));
    doc.insert("version".into(), Value::from(VERSION));
    doc.extend(fields);
    let mut text = serde_json::to_string_pretty(&Value::Object(doc))
        .map_err(|e| FileError::new(path, format!("cannot encode JSON: {e}")))?;
    text.push('\n');
    write_atomic(path, text.as_bytes())
}

/// Adds the top-level key `key` with `value` at the end of a document that [`write()`] wrote
/// (`"format": format`), leaving every byte of the other keys as it was: the result is what
/// [`write()`] would have written with `key` as the value's last field. The other values are
/// not parsed and printed again, so no number can change by a rounding. Refuses a document
/// that already has the key or is not [`write()`]'s layout.
pub fn append_field<T: Serialize>(
    path: &Path,
    format: &str,
    key: &str,
    value: &T,
) -> Result<(), FileError> {
    let bytes = read_bytes(path, DEFAULT_MAX_FILE_BYTES)?;
    let fail = |problem: String| FileError::new(path, problem);
    let text = std::str::from_utf8(&bytes).map_err(|_| fail("not UTF-8 text".into()))?;
    let fields = match serde_json::from_str::<Value>(text) {
        Ok(Value::Object(fields)) => fields,
        _ => return Err(fail("expected a JSON object".into())),
    };
    if fields.get("format") != Some(&Value::String(format.into())) {
        return Err(fail(format!("not a {format} file")));
    }
    if fields.contains_key(key) {
        return Err(fail(format!("already has a \"{key}\" key")));
    }
    let Some(body) = text.strip_suffix("\n}\n") else {
        return Err(fail("not in the layout of a written document".into()));
    };
    let encoded = serde_json::to_string_pretty(value)
        .map_err(|e| fail(format!("cannot encode JSON: {e}")))?;
    let key = serde_json::to_string(key).map_err(|e| fail(format!("cannot encode JSON: {e}")))?;
    let mut out = String::with_capacity(text.len() + encoded.len() + key.len() + 16);
    out.push_str(body);
    out.push_str(",\n  ");
    out.push_str(&key);
    out.push_str(": ");
    out.push_str(&encoded.replace('\n', "\n  "));
    out.push_str("\n}\n");
    write_atomic(path, out.as_bytes())
}

/// Reads a document written by [`write()`] (or by hand): checks that it is valid JSON (the error
/// gives line and column), that it is an object with `"format": format` and `"version": 1`,
/// then deserialises the remaining keys into `T`, naming the field on failure
/// (e.g. "field `strokes[3].width`: invalid type: string \"2\", expected f64").
pub fn read<T: DeserializeOwned>(path: &Path, format: &str) -> Result<T, FileError> {
    let bytes = read_bytes(path, DEFAULT_MAX_FILE_BYTES)?;
    let fail = |problem: String| FileError::new(path, problem);
    let text = std::str::from_utf8(&bytes).map_err(|e| {
        fail(format!(
            "not UTF-8 text (invalid byte at offset {})",
            e.valid_up_to()
        ))
    })?;
    let mut fields = match serde_json::from_str::<Value>(text) {
        Ok(Value::Object(fields)) => fields,
        Ok(other) => {
            return Err(fail(format!(
                "expected a JSON object at the top level, found {}",
                kind(&other)
            )))
        }
        Err(e) => return Err(fail(format!("invalid JSON: {e}"))),
    };
    match fields.shift_remove("format") {
        Some(Value::String(found)) if found == format => {}
        Some(found) => {
            return Err(fail(format!(
                "\"format\" is {found}, expected \"{format}\": this is not a {format} file"
            )))
        }
        None => {
            return Err(fail(format!(
                "missing \"format\" key: expected \"format\": \"{format}\""
            )))
        }
    }
    match fields.shift_remove("version") {
        Some(v) if v.as_u64() == Some(VERSION) => {}
        Some(v) => {
            return Err(fail(format!(
                "\"version\" is {v}, only version {VERSION} is supported"
            )))
        }
        None => {
            return Err(fail(format!(
                "missing \"version\" key: expected \"version\": {VERSION}"
            )))
        }
    }
    serde_path_to_error::deserialize(Value::Object(fields)).map_err(|e| {
        let field = e.path().to_string();
        let inner = e.into_inner();
        if field == "." {
            fail(inner.to_string())
        } else {
            fail(format!("field `{field}`: {inner}"))
        }
    })
}

/// "an array", "a string", ... for messages.
fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    #[test]
    fn append_field_writes_what_write_would_have_written() {
        #[derive(Serialize)]
        struct Photo {
            original_size: [u32; 2],
            resized: bool,
        }
        #[derive(Serialize)]
        struct WithPhoto {
            sigma: f64,
            name: String,
            sizes: Vec<u32>,
            photo: Photo,
        }
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a.json"), dir.path().join("b.json"));
        let photo = || Photo {
            original_size: [1200, 900],
            resized: true,
        };
        write(&a, "npar-params", &params()).unwrap();
        append_field(&a, "npar-params", "photo", &photo()).unwrap();
        let p = params();
        let merged = WithPhoto {
            sigma: p.sigma,
            name: p.name,
            sizes: p.sizes,
            photo: photo(),
        };
        write(&b, "npar-params", &merged).unwrap();
        assert_eq!(
            std::fs::read_to_string(&a).unwrap(),
            std::fs::read_to_string(&b).unwrap()
        );
        // Twice, or into another kind of document, is refused.
        let again = append_field(&a, "npar-params", "photo", &photo()).unwrap_err();
        assert!(again.problem.contains("already has"), "{}", again.problem);
        let other = append_field(&a, "npar-report", "x", &1).unwrap_err();
        assert!(
            other.problem.contains("not a npar-report"),
            "{}",
            other.problem
        );
    }

    #[derive(Debug, PartialEq, Serialize, Deserialize)]
    struct Params {
        sigma: f64,
        name: String,
        sizes: Vec<u32>,
    }

    fn params() -> Params {
        Params {
            sigma: 1.5,
            name: "a1".into(),
            sizes: vec![3, 5],
        }
    }

    #[test]
    fn writes_header_first_then_fields_in_order() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("params.json");
        write(&path, "npar-params", &params()).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(
            text,
            "{\n  \"format\": \"npar-params\",\n  \"version\": 1,\n  \"sigma\": 1.5,\n  \
             \"name\": \"a1\",\n  \"sizes\": [\n    3,\n    5\n  ]\n}\n"
        );
        assert_eq!(read::<Params>(&path, "npar-params").unwrap(), params());
    }

    #[test]
    fn refuses_non_objects_and_header_clashes() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("x.json");
        let err = write(&path, "f", &vec![1, 2]).unwrap_err();
        assert_eq!(err.problem, "can only write a JSON object, not an array");
        let mut m = std::collections::BTreeMap::new();
        m.insert("version", 2);
        let err = write(&path, "f", &m).unwrap_err();
        assert!(err.problem.contains("own \"version\" key"), "{err}");
    }

    fn read_text(text: &str) -> Result<Params, FileError> {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("p.json");
        std::fs::write(&path, text).unwrap();
        read(&path, "npar-params")
    }

    #[test]
    fn invalid_json_gives_line_and_column() {
        let err =
            read_text("{\n  \"format\": \"npar-params\",\n  \"version\": 1,,\n}").unwrap_err();
        assert_eq!(
            err.problem,
            "invalid JSON: key must be a string at line 3 column 16"
        );
    }

    #[test]
    fn wrong_or_missing_header_is_refused() {
        let err = read_text(r#"{"format": "npar-report", "version": 1}"#).unwrap_err();
        assert_eq!(
            err.problem,
            "\"format\" is \"npar-report\", expected \"npar-params\": this is not a npar-params file"
        );
        let err = read_text(r#"{"version": 1}"#).unwrap_err();
        assert_eq!(
            err.problem,
            "missing \"format\" key: expected \"format\": \"npar-params\""
        );
        let err = read_text(r#"{"format": "npar-params", "version": 2}"#).unwrap_err();
        assert_eq!(err.problem, "\"version\" is 2, only version 1 is supported");
        let err = read_text(r#"{"format": "npar-params"}"#).unwrap_err();
        assert_eq!(
            err.problem,
            "missing \"version\" key: expected \"version\": 1"
        );
    }

    #[test]
    fn deserialisation_errors_name_the_field() {
        let err = read_text(
            r#"{"format": "npar-params", "version": 1, "sigma": 1, "name": "a", "sizes": [3, "5"]}"#,
        )
        .unwrap_err();
        assert_eq!(
            err.problem,
            "field `sizes[1]`: invalid type: string \"5\", expected u32"
        );
        let err = read_text(r#"{"format": "npar-params", "version": 1, "sigma": 1}"#).unwrap_err();
        assert_eq!(err.problem, "missing field `name`");
    }
}
