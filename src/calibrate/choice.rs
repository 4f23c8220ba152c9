//! Discrete choices of a calibration spec (`[[choice]]`): a case key that takes one of a few
//! named values — a Hertz law's tangential model — rather than a number in a range. The fit
//! cannot move along such a key, so `demx calibrate` runs the continuous fit once under every
//! combination of the choices' values ([`selections`]) and keeps the one with the lowest χ².
//!
//! A choice's key may be absent from its case, where the case relies on the default
//! (`contact.tangential` missing means `history`): writing a choice creates the missing tables
//! ([`set_creating`], as a suite entry's `set`), and the case's own schema then refuses a misspelt key or value when the spec
//! is read, as it refuses any other case.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::verify::suite::set_creating;

/// One discrete choice: a name, its values, and the case keys set to the value.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Choice {
    /// Name (letters, digits, `_`), shown in reports.
    pub name: String,
    /// The values tried, each a string the keys accept (`"history"`, `"mindlin_deresiewicz"`).
    pub values: Vec<String>,
    /// Case name → the dotted paths set to the value in that case.
    pub keys: BTreeMap<String, Vec<String>>,
}

/// One value of every choice (choice name → value); empty when the spec has no choice.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(transparent)]
pub struct Selection(pub BTreeMap<String, String>);

impl Selection {
    /// `tangential = history, …` (empty without choices).
    pub fn label(&self) -> String {
        self.0
            .iter()
            .map(|(k, v)| format!("{k} = {v}"))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// A folder name for this selection's runs: `tangential-history_…`.
    pub fn dir_name(&self) -> String {
        self.0
            .iter()
            .map(|(k, v)| format!("{k}-{v}"))
            .collect::<Vec<_>>()
            .join("_")
    }

    /// Writes the selected values into the keys `choices` name for `case`.
    pub fn apply(
        &self,
        choices: &[Choice],
        case: &str,
        doc: &mut toml::Value,
    ) -> std::result::Result<(), String> {
        for c in choices {
            let Some(value) = self.0.get(&c.name) else {
                continue;
            };
            for path in c.keys.get(case).into_iter().flatten() {
                set_creating(doc, path, toml::Value::String(value.clone()))?;
            }
        }
        Ok(())
    }
}

/// Every combination of the choices' values, the first choice's values varying slowest; one
/// empty selection without choices (the plain fit).
pub fn selections(choices: &[Choice]) -> Vec<Selection> {
    choices.iter().fold(vec![Selection::default()], |acc, c| {
        acc.iter()
            .flat_map(|s| {
                c.values.iter().map(move |v| {
                    let mut next = s.clone();
                    next.0.insert(c.name.clone(), v.clone());
                    next
                })
            })
            .collect()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn choice(name: &str, values: &[&str]) -> Choice {
        Choice {
            name: name.into(),
            values: values.iter().map(|v| v.to_string()).collect(),
            keys: BTreeMap::new(),
        }
    }

    #[test]
    fn selections_are_every_combination() {
        assert_eq!(selections(&[]), vec![Selection::default()]);
        let s = selections(&[choice("a", &["x", "y"]), choice("b", &["1", "2", "3"])]);
        assert_eq!(s.len(), 6);
        assert_eq!(s[0].label(), "a = x, b = 1");
        assert_eq!(s[5].label(), "a = y, b = 3");
        assert_eq!(s[5].dir_name(), "a-y_b-3");
    }
}
