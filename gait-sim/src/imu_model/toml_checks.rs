//! Checks of a user's IMU TOML that name the line: per-axis values with the wrong shape.

use super::*;

/// The [`PerAxis`] keys of a triad table.
pub(super) const PER_AXIS_KEYS: [&str; 9] = [
    "turn_on_bias",
    "noise_density",
    "random_walk_density",
    "gm_sigma",
    "gm_tau_s",
    "bias_instability",
    "bias_instability_tau_s",
    "scale_factor",
    "misalignment_rad",
];

/// The line of a dotted field (`gyro.gm_tau_s`) in TOML text: the key inside its `[table]`
/// section (or at the top for an undotted one), else the line of an inline table that holds
/// it (`decimation = { fir = [] }`); line 1 if it is not written there.
pub(super) fn field_line(text: &str, field: &str) -> usize {
    let (table, key) = field.rsplit_once('.').unwrap_or(("", field));
    let (parent, name) = table.rsplit_once('.').unwrap_or(("", table));
    let assigns = |l: &str, k: &str| {
        l.strip_prefix(k)
            .is_some_and(|r| r.trim_start().starts_with('='))
    };
    let mut current = String::new();
    let mut inline = None;
    for (i, line) in text.lines().enumerate() {
        let l = line.trim();
        if let Some(h) = l.strip_prefix('[').and_then(|h| h.strip_suffix(']')) {
            current = h.trim().to_string();
        } else if current == table && assigns(l, key) {
            return i + 1;
        } else if inline.is_none()
            && !name.is_empty()
            && current == parent
            && assigns(l, name)
            && l.contains(key)
        {
            inline = Some(i + 1);
        }
    }
    inline.unwrap_or(1)
}

/// Every [`PerAxis`] value the user wrote is a number or an array of three numbers.
pub(super) fn check_per_axis_shapes(
    user: &toml::Table,
    text: &str,
    path: &std::path::Path,
) -> Result<()> {
    let ok = |v: &toml::Value| match v {
        toml::Value::Float(_) | toml::Value::Integer(_) => true,
        toml::Value::Array(a) => {
            a.len() == 3
                && a.iter()
                    .all(|x| matches!(x, toml::Value::Float(_) | toml::Value::Integer(_)))
        }
        _ => false,
    };
    let mut fields: Vec<(String, &toml::Value)> = Vec::new();
    if let Some(v) = user.get("g_sensitivity") {
        fields.push(("g_sensitivity".into(), v));
    }
    for t in ["acc", "gyro"] {
        if let Some(toml::Value::Table(tab)) = user.get(t) {
            for k in PER_AXIS_KEYS {
                if let Some(v) = tab.get(k) {
                    fields.push((format!("{t}.{k}"), v));
                }
            }
        }
    }
    for (field, v) in fields {
        if !ok(v) {
            return Err(Error::Parse {
                path: path.to_path_buf(),
                line: field_line(text, &field),
                message: format!("{v} is not a number or an array of three numbers (axes x, y, z)"),
                field,
            });
        }
    }
    Ok(())
}
