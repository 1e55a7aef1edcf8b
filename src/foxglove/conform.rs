//! Checks a JSON value against the subset of JSON Schema the export's schemas use, so the tests
//! can hold every message to its channel's schema (types, required fields, no unknown fields,
//! integer bounds, enum constants, base64 strings).
//!
//! Test-only: the library's unit tests and `tests/export.rs` both include this file.

use serde_json::Value;

/// `Ok` if `value` conforms to `schema`; else where and why not.
pub fn check(schema: &Value, value: &Value) -> Result<(), String> {
    check_at(schema, value, "$")
}

fn check_at(schema: &Value, value: &Value, path: &str) -> Result<(), String> {
    if let Some(one_of) = schema.get("oneOf").and_then(Value::as_array) {
        return if one_of.iter().any(|c| c.get("const") == Some(value)) {
            Ok(())
        } else {
            Err(format!("{path}: {value} is none of the enum's constants"))
        };
    }
    let kind = schema.get("type").and_then(Value::as_str);
    match kind {
        Some("object") => object(schema, value, path),
        Some("array") => {
            let items = value
                .as_array()
                .ok_or_else(|| format!("{path}: expected an array, found {value}"))?;
            for (i, item) in items.iter().enumerate() {
                check_at(&schema["items"], item, &format!("{path}[{i}]"))?;
            }
            Ok(())
        }
        Some("number") => {
            let x = value
                .as_f64()
                .ok_or_else(|| format!("{path}: expected a number, found {value}"))?;
            bounds(schema, x, path)
        }
        Some("integer") => {
            if !(value.is_u64() || value.is_i64()) {
                return Err(format!("{path}: expected an integer, found {value}"));
            }
            bounds(schema, value.as_f64().unwrap_or(f64::NAN), path)
        }
        Some("string") => {
            let s = value
                .as_str()
                .ok_or_else(|| format!("{path}: expected a string, found {value}"))?;
            if schema.get("contentEncoding").and_then(Value::as_str) == Some("base64") {
                let ok = s.len() % 4 == 0
                    && s.trim_end_matches('=')
                        .bytes()
                        .all(|b| b.is_ascii_alphanumeric() || b == b'+' || b == b'/');
                if !ok {
                    return Err(format!("{path}: not base64"));
                }
            }
            Ok(())
        }
        Some("boolean") if value.is_boolean() => Ok(()),
        Some("boolean") => Err(format!("{path}: expected a boolean, found {value}")),
        _ => Err(format!("{path}: the schema has no type this check knows")),
    }
}

fn object(schema: &Value, value: &Value, path: &str) -> Result<(), String> {
    let fields = value
        .as_object()
        .ok_or_else(|| format!("{path}: expected an object, found {value}"))?;
    for name in schema["required"].as_array().into_iter().flatten() {
        let name = name.as_str().unwrap_or_default();
        if !fields.contains_key(name) {
            return Err(format!("{path}: required field `{name}` is missing"));
        }
    }
    let properties = schema["properties"].as_object();
    for (name, field) in fields {
        let field_schema = properties
            .and_then(|p| p.get(name))
            .ok_or_else(|| format!("{path}: field `{name}` is not in the schema"))?;
        check_at(field_schema, field, &format!("{path}.{name}"))?;
    }
    Ok(())
}

fn bounds(schema: &Value, x: f64, path: &str) -> Result<(), String> {
    if let Some(min) = schema.get("minimum").and_then(Value::as_f64)
        && x < min
    {
        return Err(format!("{path}: {x} is below the minimum {min}"));
    }
    if let Some(max) = schema.get("maximum").and_then(Value::as_f64)
        && x > max
    {
        return Err(format!("{path}: {x} is above the maximum {max}"));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::check;
    use serde_json::json;

    #[test]
    fn the_check_rejects_what_the_schemas_forbid() {
        let schema = json!({
            "type": "object",
            "properties": {
                "n": {"type": "integer", "minimum": 0},
                "x": {"type": "number"},
                "kind": {"oneOf": [{"const": 0}, {"const": 1}]},
                "data": {"type": "string", "contentEncoding": "base64"},
                "list": {"type": "array", "items": {"type": "boolean"}},
            },
            "required": ["n", "x"],
        });
        let good = json!({"n": 3, "x": 1.5, "kind": 1, "data": "AAE=", "list": [true]});
        assert_eq!(check(&schema, &good), Ok(()));
        for bad in [
            json!({"n": 3}),
            json!({"n": -1, "x": 1.0}),
            json!({"n": 1.5, "x": 1.0}),
            json!({"n": 1, "x": null}),
            json!({"n": 1, "x": 1.0, "kind": 2}),
            json!({"n": 1, "x": 1.0, "data": "not base64!"}),
            json!({"n": 1, "x": 1.0, "list": [1]}),
            json!({"n": 1, "x": 1.0, "extra": 0}),
            json!([1, 2]),
        ] {
            assert!(check(&schema, &bad).is_err(), "{bad} passed");
        }
    }
}
