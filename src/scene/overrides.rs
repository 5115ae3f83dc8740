//! `--set key.path=value`: a scene's parsed tree is edited before it is typed, so an override is checked by
//! the same deserialiser and validation as the file.

/// Set `a.b.c=value` in a TOML tree, creating tables on the way.
pub(super) fn apply_override(root: &mut toml::Value, set: &str) -> Result<(), String> {
    let (key, raw) = set.split_once('=').ok_or("expected key.path=value")?;
    let key = key.trim();
    if key.is_empty() {
        return Err("empty key".into());
    }
    let value = match format!("v = {}", raw.trim()).parse::<toml::Table>() {
        Ok(mut t) => t
            .remove("v")
            .unwrap_or(toml::Value::String(raw.trim().into())),
        Err(_) => toml::Value::String(raw.trim().to_string()),
    };
    let parts: Vec<&str> = key.split('.').collect();
    let mut cur = root;
    for (k, part) in parts.iter().enumerate() {
        let last = k + 1 == parts.len();
        cur = match cur {
            toml::Value::Table(t) => {
                if last {
                    t.insert(part.to_string(), value);
                    return Ok(());
                }
                t.entry(part.to_string())
                    .or_insert_with(|| toml::Value::Table(Default::default()))
            }
            toml::Value::Array(a) => {
                let i: usize = part
                    .parse()
                    .map_err(|_| format!("`{part}` indexes an array: use a number"))?;
                let len = a.len();
                let slot = a
                    .get_mut(i)
                    .ok_or(format!("index {i} out of range (length {len})"))?;
                if last {
                    *slot = value;
                    return Ok(());
                }
                slot
            }
            _ => return Err(format!("`{}` is not a table", parts[..k].join("."))),
        };
    }
    unreachable!("the loop returns at the last part")
}
