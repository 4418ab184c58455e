//! `--set KEY=VALUE` overrides on the raw TOML, before it is read: a dotted
//! path with array indices as numbers (`string.sections.0.length=8000 ft`).
//! The value is read as TOML where it parses (`bit.rpm=100`, `bit.lobes=3`)
//! and as a string otherwise (`8000 ft`, `rigid`).

use crate::ConfigError;
use toml::Value;

/// Splits `KEY=VALUE` into the dotted key and the value.
pub fn parse_override(text: &str) -> Result<(String, Value), ConfigError> {
    let fail = |reason: &str| ConfigError::Override { text: text.to_string(), reason: reason.to_string() };
    let (key, raw) = text.split_once('=').ok_or_else(|| fail("expected KEY=VALUE"))?;
    let key = key.trim();
    if key.is_empty() || key.split('.').any(str::is_empty) {
        return Err(fail("the key is empty or has an empty part"));
    }
    let raw = raw.trim();
    let value = format!("v = {raw}")
        .parse::<toml::Table>()
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| Value::String(raw.to_string()));
    Ok((key.to_string(), value))
}

/// Sets `key` (dotted, array indices as numbers) to `value` in `root`,
/// creating tables on the way where none exist.
pub fn apply_override(root: &mut toml::Table, key: &str, value: Value) -> Result<(), ConfigError> {
    let fail = |reason: String| ConfigError::Override { text: format!("{key}={value}"), reason };
    let parts: Vec<&str> = key.split('.').collect();
    let (last, parents) = parts.split_last().ok_or_else(|| fail("empty key".into()))?;
    // Work on a copy so that an error leaves `root` as it was.
    let mut owned = Value::Table(root.clone());
    let mut node = &mut owned;
    for (depth, part) in parents.iter().enumerate() {
        let here = parts[..=depth].join(".");
        node = step_into(node, part).map_err(|reason| fail(format!("at `{here}`: {reason}")))?;
    }
    match node {
        Value::Table(t) => {
            t.insert((*last).to_string(), value.clone());
        }
        Value::Array(items) => {
            let index: usize = last.parse().map_err(|_| fail(format!("`{last}` is not an array index")))?;
            let len = items.len();
            let slot = items
                .get_mut(index)
                .ok_or_else(|| fail(format!("index {index} is out of range (the array has {len} items)")))?;
            *slot = value.clone();
        }
        other => return Err(fail(format!("cannot set a key inside a {}", other.type_str()))),
    }
    if let Value::Table(t) = owned {
        *root = t;
    }
    Ok(())
}

fn step_into<'v>(node: &'v mut Value, part: &str) -> Result<&'v mut Value, String> {
    match node {
        Value::Table(t) => Ok(t.entry(part.to_string()).or_insert_with(|| Value::Table(toml::Table::new()))),
        Value::Array(items) => {
            let len = items.len();
            let index: usize = part.parse().map_err(|_| format!("`{part}` is not an array index"))?;
            items.get_mut(index).ok_or_else(|| format!("index {index} is out of range (the array has {len} items)"))
        }
        other => Err(format!("`{part}` is inside a {}, not a table", other.type_str())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(text: &str) -> toml::Table {
        text.parse().unwrap()
    }

    #[test]
    fn numbers_stay_numbers_and_units_become_strings() {
        let (k, v) = parse_override("bit.rpm=100").unwrap();
        assert_eq!((k.as_str(), v), ("bit.rpm", Value::Integer(100)));
        let (_, v) = parse_override("string.sections.0.length=8000 ft").unwrap();
        assert_eq!(v, Value::String("8000 ft".into()));
        let (_, v) = parse_override("shock_sub.stiffness=\"rigid\"").unwrap();
        assert_eq!(v, Value::String("rigid".into()));
    }

    #[test]
    fn sets_array_items_and_creates_tables() {
        let mut root = table("[[string.sections]]\nlength = \"1 m\"\n[[string.sections]]\nlength = \"2 m\"\n");
        apply_override(&mut root, "string.sections.1.length", Value::String("3 m".into())).unwrap();
        apply_override(&mut root, "shock_sub.stiffness", Value::String("1 N/m".into())).unwrap();
        assert_eq!(root["string"]["sections"][1]["length"].as_str(), Some("3 m"));
        assert_eq!(root["string"]["sections"][0]["length"].as_str(), Some("1 m"));
        assert_eq!(root["shock_sub"]["stiffness"].as_str(), Some("1 N/m"));
    }

    #[test]
    fn bad_paths_are_errors_that_leave_the_config_alone() {
        let mut root = table("[[string.sections]]\nlength = \"1 m\"\n");
        let before = root.clone();
        let err = apply_override(&mut root, "string.sections.4.length", Value::Integer(1)).unwrap_err();
        assert!(err.to_string().contains("out of range"), "{err}");
        assert_eq!(root, before);
        assert!(parse_override("bit.rpm").is_err());
        assert!(parse_override("=3").is_err());
    }
}
