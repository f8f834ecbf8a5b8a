//! `key=value` overrides of a scenario document (the CLI's `--set`).

use serde_json::Value;

use super::document::Scenario;
use super::motor_scenario::MotorScenario;
use crate::gear::crack::ToothCrack;

/// A `key=value` override that cannot be applied.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("--set {key}: {reason}")]
pub struct OverrideError {
    /// The dotted key.
    pub key: String,
    /// Why.
    pub reason: String,
}

impl Scenario {
    /// Applies `key=value` overrides, keys dotted paths into the scenario document
    /// (`operating.load_torque_n_m=200`, `crack.level=0.5`, `gear.module_m=0.003`). The value
    /// is read as JSON when it parses (numbers, `true`, `null`, arrays), else as a string.
    /// Setting a field of an absent `crack` creates it with defaults first.
    pub fn with_overrides<'a>(
        &self,
        overrides: impl IntoIterator<Item = &'a str>,
    ) -> Result<Scenario, OverrideError> {
        let mut doc = serde_json::to_value(self).map_err(|e| OverrideError {
            key: String::new(),
            reason: e.to_string(),
        })?;
        let mut last_key = String::new();
        for item in overrides {
            let (key, raw) = item.split_once('=').ok_or_else(|| OverrideError {
                key: item.to_string(),
                reason: "expected key=value".into(),
            })?;
            let key = key.trim();
            last_key = key.to_string();
            let value: Value =
                serde_json::from_str(raw).unwrap_or_else(|_| Value::String(raw.to_string()));
            set_path(&mut doc, key, value)?;
        }
        // Name the field the value does not fit (`crack.model`), not the last key given.
        serde_path_to_error::deserialize(doc).map_err(|e| {
            let path = e.path().to_string();
            OverrideError {
                key: if path == "." { last_key } else { path },
                reason: e.into_inner().to_string(),
            }
        })
    }
}

fn set_path(doc: &mut Value, key: &str, value: Value) -> Result<(), OverrideError> {
    let err = |reason: String| OverrideError {
        key: key.to_string(),
        reason,
    };
    let parts: Vec<&str> = key.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(err("empty path segment".into()));
    }
    let mut node = doc;
    for (i, part) in parts.iter().enumerate() {
        let last = i + 1 == parts.len();
        if node.is_null() {
            // An absent optional section (e.g. `crack`): start from its defaults.
            *node = match parts[..i] {
                ["crack"] => {
                    serde_json::to_value(ToothCrack::default()).map_err(|e| err(e.to_string()))?
                }
                ["motor"] => serde_json::to_value(MotorScenario::default())
                    .map_err(|e| err(e.to_string()))?,
                _ => Value::Object(Default::default()),
            };
        }
        let Value::Object(map) = node else {
            return Err(err(format!("`{}` is not a section", parts[..i].join("."))));
        };
        if !map.contains_key(*part) {
            return Err(err(format!(
                "unknown field `{part}`; known here: {}",
                map.keys().cloned().collect::<Vec<_>>().join(", ")
            )));
        }
        if last {
            map.insert((*part).to_string(), value);
            return Ok(());
        }
        // Checked just above.
        node = map
            .get_mut(*part)
            .ok_or_else(|| err("unreachable".into()))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use crate::scenario::presets::preset;

    #[test]
    fn a_value_of_the_wrong_kind_names_its_own_field() {
        let g = preset("g75").unwrap();
        let e = g
            .with_overrides(["crack.model=frac", "duration_s=2"])
            .unwrap_err();
        assert_eq!(e.key, "crack.model", "{e}");
        assert!(e.reason.contains("fracture"), "{e}");
    }

    #[test]
    fn overrides_set_nested_fields_and_reject_unknown_ones() {
        let s = preset("g0").unwrap();
        let t = s
            .with_overrides([
                "operating.load_torque_n_m=200",
                "crack.level=0.5",
                "duration_s=1",
            ])
            .unwrap();
        assert_eq!(t.operating.load_torque_n_m, 200.0);
        assert_eq!(t.crack.unwrap().level, 0.5);
        assert_eq!(t.duration_s, 1.0);
        let e = s.with_overrides(["operating.speed=3"]).unwrap_err();
        assert!(e.to_string().contains("unknown field `speed`"), "{e}");
        let e = s.with_overrides(["duration_s=abc"]).unwrap_err();
        assert!(e.to_string().contains("duration_s"), "{e}");
        let e = s.with_overrides(["duration_s"]).unwrap_err();
        assert!(e.to_string().contains("key=value"), "{e}");
    }
}
