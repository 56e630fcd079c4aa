//! `--set KEY=VALUE`: a value of a study file replaced (or added) by its dotted name
//! before the study is planned, so a quick variation of a study runs through the same
//! checks and code as the file itself.
//!
//! The key is the dotted path of the study file (`deposition.count`,
//! `contact.resistance.mu`; an array of tables takes an index, `parameter.0.low`). The
//! value is read as TOML (`0.3`, `true`, `[1, 2]`, `"text"`); bare text that is no
//! TOML value is taken as a string (`--set partner.kind=wall`). A key the file already
//! has keeps its type (an integer may stand for a float); a key it does not have is
//! added, and the kind's own parser then refuses it if it is not one of its keys.

use crate::error::{Error, Result};

/// One override, checked for form (not yet against a file).
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// The dotted key, as the user wrote it.
    pub key: String,
    /// The new value.
    pub value: toml::Value,
}

impl Override {
    /// Read `KEY=VALUE`.
    ///
    /// ```
    /// use jkrdem::study::overrides::Override;
    /// let o = Override::parse("deposition.count=200").unwrap();
    /// assert_eq!((o.key.as_str(), o.value.as_integer()), ("deposition.count", Some(200)));
    /// assert_eq!(Override::parse("partner.kind=wall").unwrap().value.as_str(), Some("wall"));
    /// assert!(Override::parse("deposition.count").is_err());
    /// ```
    pub fn parse(text: &str) -> Result<Self> {
        let bad = |why: &str| Error::Input(format!("invalid --set {text}: {why}"));
        let (key, value) = text.split_once('=').ok_or_else(|| bad("allowed KEY=VALUE"))?;
        let key = key.trim();
        let segment_ok =
            |s: &str| !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
        if !key.split('.').all(segment_ok) {
            return Err(bad("allowed a dotted key of letters, digits, '_' and '-' (deposition.count)"));
        }
        let value = value.trim();
        if value.is_empty() {
            return Err(bad("the value is empty"));
        }
        let parsed = toml::from_str::<toml::Table>(&format!("v = {value}")).ok().and_then(|mut t| t.remove("v"));
        let value = parsed.unwrap_or_else(|| toml::Value::String(value.to_string()));
        Ok(Self { key: key.to_string(), value })
    }

    /// The override as `KEY=VALUE` text (as recorded in the provenance).
    pub fn text(&self) -> String {
        format!("{}={}", self.key, self.value)
    }

    /// Put the value into `table` (the whole study file), keeping the type of a value
    /// that is there.
    ///
    /// ```
    /// use jkrdem::study::overrides::Override;
    /// let mut t: toml::Table = toml::from_str("[run]\nmax_time = 0.02\n").unwrap();
    /// Override::parse("run.max_time=1").unwrap().apply(&mut t).unwrap();
    /// assert_eq!(t["run"]["max_time"].as_float(), Some(1.0));
    /// assert!(Override::parse("run.max_time=true").unwrap().apply(&mut t).is_err());
    /// assert!(Override::parse("run=1").unwrap().apply(&mut t).is_err());
    /// ```
    pub fn apply(&self, table: &mut toml::Table) -> Result<()> {
        let fail = |why: String| Error::Input(format!("invalid --set {}: {why}", self.text()));
        let segments: Vec<&str> = self.key.split('.').collect();
        let (last, parents) = segments.split_last().expect("a key has a segment");
        let mut here = table;
        let mut walked = String::new();
        let mut k = 0;
        while k < parents.len() {
            let s = parents[k];
            walked = if walked.is_empty() { s.to_string() } else { format!("{walked}.{s}") };
            let next = here.entry(s.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
            here = match next {
                toml::Value::Table(t) => t,
                toml::Value::Array(items) => {
                    // A list of tables ([[parameter]]): the next segment is an index.
                    let n = items.len();
                    let index = parents.get(k + 1).and_then(|i| i.parse::<usize>().ok());
                    match index.and_then(|i| items.get_mut(i)) {
                        Some(toml::Value::Table(t)) => {
                            walked = format!("{walked}.{}", parents[k + 1]);
                            k += 1;
                            t
                        }
                        _ => {
                            return Err(fail(format!(
                                "{walked} is a list of {n} entries: name one by its index, 0 to {} ({walked}.0.KEY)",
                                n.saturating_sub(1)
                            )))
                        }
                    }
                }
                other => return Err(fail(format!("{walked} is a value ({other}), not a section"))),
            };
            k += 1;
        }
        let value = match here.get(*last) {
            None => self.value.clone(),
            Some(toml::Value::Table(_)) => {
                return Err(fail(format!("{} is a section: name one of its keys ({}.KEY)", self.key, self.key)))
            }
            Some(old) => same_type(old, &self.value).ok_or_else(|| {
                let t = type_name(old);
                fail(format!("{} is {t} in the study file ({old}); allowed {t}", self.key))
            })?,
        };
        here.insert(last.to_string(), value);
        Ok(())
    }
}

/// `new` as a value of the type of `old`, if it is one (an integer stands for a float).
fn same_type(old: &toml::Value, new: &toml::Value) -> Option<toml::Value> {
    use toml::Value as V;
    match (old, new) {
        (V::Float(_), V::Integer(i)) => Some(V::Float(*i as f64)),
        (V::Table(_), _) => None,
        (a, b) if std::mem::discriminant(a) == std::mem::discriminant(b) => Some(b.clone()),
        _ => None,
    }
}

/// The name of a TOML value's type, as an error says it.
fn type_name(v: &toml::Value) -> &'static str {
    match v {
        toml::Value::String(_) => "a string",
        toml::Value::Integer(_) => "an integer",
        toml::Value::Float(_) => "a number",
        toml::Value::Boolean(_) => "true or false",
        toml::Value::Datetime(_) => "a date",
        toml::Value::Array(_) => "a list",
        toml::Value::Table(_) => "a section",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(text: &str) -> toml::Table {
        toml::from_str(text).unwrap()
    }

    #[test]
    fn a_new_key_is_added_and_an_old_one_keeps_its_type() {
        let mut t = table("[deposition]\ncount = 1000\nseed = 1\n");
        Override::parse("deposition.count=200").unwrap().apply(&mut t).unwrap();
        Override::parse("run.freeze_depth=3.0").unwrap().apply(&mut t).unwrap();
        assert_eq!(t["deposition"]["count"].as_integer(), Some(200));
        assert_eq!(t["run"]["freeze_depth"].as_float(), Some(3.0));
        let e = Override::parse("deposition.count=2.5").unwrap().apply(&mut t).unwrap_err().to_string();
        assert!(e.contains("deposition.count is an integer"), "{e}");
    }

    #[test]
    fn a_list_of_tables_is_named_by_index() {
        let mut t = table("[[parameter]]\nname = \"a\"\nlow = 0.0\n[[parameter]]\nname = \"b\"\nlow = 1.0\n");
        let e = Override::parse("parameter.low=2").unwrap().apply(&mut t).unwrap_err().to_string();
        assert!(e.contains("parameter.0.KEY"), "{e}");
        Override::parse("parameter.1.low=2").unwrap().apply(&mut t).unwrap();
        assert_eq!(t["parameter"][1]["low"].as_float(), Some(2.0));
        assert_eq!(t["parameter"][0]["low"].as_float(), Some(0.0));
        assert!(Override::parse("parameter.2.low=2").unwrap().apply(&mut t).is_err());
    }

    #[test]
    fn malformed_overrides_are_refused_with_the_text() {
        for bad in ["=1", "a..b=1", "a.b=", "a b=1"] {
            let e = Override::parse(bad).unwrap_err().to_string();
            assert!(e.contains(bad), "{e}");
        }
    }
}
