//! One-line input errors for design and scene files: locating a key (also inside `[[plaque]]`
//! arrays), turning `toml` errors into [`InputError::Invalid`] with a key and a hint, and small
//! value checks.

use std::path::Path;

use crate::error::{InputError, Location};

/// 1-based line of a byte offset.
pub fn line_of_offset(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count() + 1
}

/// Unit suffixes a key may carry, with what they mean (for hints).
pub const UNIT_SUFFIXES: [(&str, &str); 11] = [
    ("_um", "µm"),
    ("_deg", "degrees"),
    ("_mN", "mN"),
    ("_MPa", "MPa"),
    ("_Hz", "Hz"),
    ("_s", "seconds"),
    ("_per_s", "1/s"),
    ("_J_per_m2", "J/m²"),
    ("_Nm_per_rad", "N·m/rad"),
    ("_mmHg", "mmHg"),
    ("_bpm", "beats per minute"),
];

/// A table of the scene file: `[name]`, the `index`-th `[[name]]`, or the top level (`""`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Table<'a> {
    /// Table name without brackets; `""` for the top level.
    pub name: &'a str,
    /// Element of an array of tables, 0-based.
    pub index: Option<usize>,
}

impl<'a> Table<'a> {
    /// A plain table `[name]` (or the top level for `""`).
    pub const fn plain(name: &'a str) -> Self {
        Table { name, index: None }
    }

    /// The `index`-th `[[name]]`.
    pub const fn array(name: &'a str, index: usize) -> Self {
        Table { name, index: Some(index) }
    }

    /// Dotted key for messages, e.g. `plaque[1].profile_um`.
    pub fn dotted(&self, key: &str) -> String {
        match (self.name.is_empty(), self.index) {
            (true, _) => key.to_string(),
            (false, Some(i)) => format!("{}[{}].{}", self.name, i, key),
            (false, None) => format!("{}.{}", self.name, key),
        }
    }
}

/// Header name of a `[name]` / `[[name]]` line, and whether it is an array header.
fn header_of(line: &str) -> Option<(String, bool)> {
    let line = line.split('#').next().unwrap_or("").trim();
    if !line.starts_with('[') {
        return None;
    }
    let array = line.starts_with("[[");
    Some((line.trim_matches(|c| c == '[' || c == ']').trim().to_string(), array))
}

/// The key written on a `key = value` line, if any.
fn key_of(line: &str) -> Option<&str> {
    let line = line.trim();
    if line.starts_with('#') || line.starts_with('[') || !line.contains('=') {
        return None;
    }
    line.split('=').next().map(|k| k.trim().trim_matches('"'))
}

/// Which table a 1-based line sits in.
fn table_at_line(text: &str, line_no: usize) -> (String, Option<usize>) {
    let mut current = (String::new(), None);
    let mut counts: Vec<(String, usize)> = Vec::new();
    for raw in text.lines().take(line_no) {
        if let Some((name, array)) = header_of(raw) {
            let index = array.then(|| match counts.iter_mut().find(|(n, _)| *n == name) {
                Some((_, c)) => {
                    *c += 1;
                    *c - 1
                }
                None => {
                    counts.push((name.clone(), 1));
                    0
                }
            });
            current = (name, index);
        }
    }
    current
}

/// 1-based line of `key` inside `table`, or of the table's header when the key is absent.
pub fn locate(text: &str, table: Table<'_>, key: &str) -> Option<usize> {
    let mut header_line = table.name.is_empty().then_some(1);
    let mut in_table = table.name.is_empty();
    let mut seen = 0usize;
    for (i, raw) in text.lines().enumerate() {
        if let Some((name, array)) = header_of(raw) {
            in_table = false;
            if name == table.name {
                let matches = match table.index {
                    Some(want) if array => {
                        seen += 1;
                        seen - 1 == want
                    }
                    Some(_) => false,
                    None => !array,
                };
                if matches {
                    in_table = true;
                    header_line = Some(i + 1);
                }
            }
            continue;
        }
        if in_table && key_of(raw) == Some(key) {
            return Some(i + 1);
        }
    }
    header_line
}

/// Builds [`InputError::Invalid`] for `key` in `table`.
pub fn invalid(path: &Path, text: &str, table: Table<'_>, key: &str, problem: impl Into<String>, hint: impl Into<String>) -> InputError {
    InputError::Invalid {
        at: Location { file: path.to_path_buf(), line: locate(text, table, key), key: table.dotted(key) },
        problem: one_line(&problem.into()),
        hint: one_line(&hint.into()),
    }
}

/// Collapses a message to its first line.
pub fn one_line(message: &str) -> String {
    message.lines().next().unwrap_or("").trim().to_string()
}

/// Names quoted in backticks in a serde message, after its first one.
fn backticked(message: &str) -> Vec<String> {
    message.split('`').skip(1).step_by(2).map(str::to_string).collect()
}

/// Keys of earlier scene files and what replaced them.
pub const RENAMED_KEYS: [(&str, &str); 5] = [
    ("cell_size_um", "the plaque is a deformable mesh now: give its element size near the tip as `[cutting] mesh_um`"),
    ("criterion", "cutting is decided by a cut law now: `[cutting] cut_law = \"fracture-energy\"` (or \"none\")"),
    ("strength_MPa", "materials give their failure stress in kPa: `strength_kPa`"),
    ("toughness_J_per_m2", "the cut costs the material's fracture energy: `fracture_energy_J_per_m2`"),
    ("feed_per_stroke_um", "the catheter is force-controlled now: `[feed] preload_mN`, `apposition_stiffness_N_per_m` and `advance_per_stroke_um`"),
];

/// A hint for an unknown key `unknown` given the keys serde expected.
pub fn unknown_key_hint(unknown: &str, expected: &[String]) -> String {
    if let Some((_, why)) = RENAMED_KEYS.iter().find(|(old, _)| *old == unknown) {
        return format!("`{unknown}` is no longer read: {why}");
    }
    // Candidate stems: the key itself, and the key without its last `_word` (a wrong unit).
    let mut stems = vec![unknown];
    if let Some((stem, _)) = unknown.rsplit_once('_') {
        stems.push(stem);
    }
    let with_unit: Vec<&String> =
        expected.iter().filter(|e| e.as_str() != unknown && stems.iter().any(|stem| UNIT_SUFFIXES.iter().any(|(s, _)| e.as_str() == format!("{stem}{s}")))).collect();
    if let Some(first) = with_unit.first() {
        let unit = UNIT_SUFFIXES.iter().filter(|(s, _)| first.ends_with(s)).max_by_key(|(s, _)| s.len()).map(|(_, u)| *u).unwrap_or("its unit");
        return format!("did you mean `{first}`? every quantity carries its unit in the key name (here {unit})");
    }
    if expected.is_empty() {
        "remove the key: this table takes no keys".to_string()
    } else {
        format!("remove or rename the key; expected one of: {}", expected.join(", "))
    }
}

/// Turns a `toml` error into a one-line [`InputError::Invalid`] naming file, line, key, hint.
pub fn from_toml_error(path: &Path, text: &str, err: &toml::de::Error) -> InputError {
    let line = err.span().map(|s| line_of_offset(text, s.start)).unwrap_or(1);
    let message = one_line(err.message());
    let (table_name, index) = table_at_line(text, line);
    let table = Table { name: &table_name, index };
    let line_key = text.lines().nth(line.saturating_sub(1)).and_then(key_of).map(str::to_string);
    let names = backticked(&message);
    let (key, hint) = if message.starts_with("unknown field") {
        let unknown = names.first().cloned().unwrap_or_default();
        let hint = unknown_key_hint(&unknown, names.get(1..).unwrap_or(&[]));
        (unknown, hint)
    } else if message.starts_with("missing field") {
        let missing = names.first().cloned().unwrap_or_default();
        let hint = format!("add `{missing} = ...` to {}", if table_name.is_empty() { "the top of the file".to_string() } else { format!("[{table_name}]") });
        (missing, hint)
    } else if message.starts_with("duplicate key") {
        (line_key.unwrap_or_default(), "remove one of the two definitions".to_string())
    } else if message.starts_with("invalid type") || message.starts_with("invalid value") {
        let hint = "write quantities as numbers with the unit in the key (e.g. `diameter_um = 1900.0`), counts as integers, names as quoted strings";
        (line_key.unwrap_or_default(), hint.to_string())
    } else {
        (line_key.unwrap_or_default(), "fix the TOML syntax on this line (tables `[name]`, keys `name = value`, strings in quotes)".to_string())
    };
    // An unknown table's header is an unknown key of the level above, not a key of itself.
    let is_header = text.lines().nth(line.saturating_sub(1)).is_some_and(|l| l.trim_start().starts_with('['));
    let key = match (key.is_empty(), table_name.is_empty()) {
        (false, _) if is_header && message.starts_with("unknown field") => key,
        (false, _) => table.dotted(&key),
        (true, false) => table.dotted("").trim_end_matches('.').to_string(),
        (true, true) => "(top level)".to_string(),
    };
    InputError::Invalid { at: Location { file: path.to_path_buf(), line: Some(line), key }, problem: message, hint }
}

/// A number as a message shows it: plain where it reads well, in exponent form where the plain
/// form would run to hundreds of digits (1e308, 1e-300).
pub fn show_number(v: f64) -> String {
    let a = v.abs();
    if v != 0.0 && a.is_finite() && !(1e-4..1e7).contains(&a) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// The plausible range of a physical quantity in an input file, inclusive, in the file's unit,
/// with the physics it comes from (shown in the message).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plausible {
    /// Smallest accepted value.
    pub min: f64,
    /// Largest accepted value.
    pub max: f64,
    /// The file's unit of both.
    pub unit: &'static str,
    /// Where the range comes from.
    pub why: &'static str,
}

impl Plausible {
    /// A range, for the tables of constants.
    pub const fn new(min: f64, max: f64, unit: &'static str, why: &'static str) -> Self {
        Plausible { min, max, unit, why }
    }

    /// `value` when finite and inside; otherwise the problem and the hint of the message about `key`.
    pub fn admit(&self, key: &str, value: f64) -> Result<f64, (String, String)> {
        if value.is_finite() && value >= self.min && value <= self.max {
            return Ok(value);
        }
        let (lo, hi) = (show_number(self.min), show_number(self.max));
        // A dimensionless quantity has no unit to print.
        let unit = if self.unit.is_empty() { String::new() } else { format!(" {}", self.unit) };
        Err((format!("{}{unit} is outside the plausible {lo}–{hi}{unit} ({})", show_number(value), self.why), format!("give {key} between {lo} and {hi}{unit}")))
    }
}

/// Checks of single values, bound to one table of one file.
pub struct Checker<'a> {
    /// File path (messages only).
    pub path: &'a Path,
    /// File text (to find lines).
    pub text: &'a str,
    /// Table the keys belong to.
    pub table: Table<'a>,
}

impl Checker<'_> {
    /// An error about `key` of this table.
    pub fn invalid(&self, key: &str, problem: impl Into<String>, hint: impl Into<String>) -> InputError {
        invalid(self.path, self.text, self.table, key, problem, hint)
    }

    /// A finite value.
    ///
    /// # Errors
    /// When `value` is NaN or infinite.
    pub fn finite(&self, key: &str, value: f64, unit: &str) -> Result<f64, InputError> {
        if value.is_finite() {
            Ok(value)
        } else {
            Err(self.invalid(key, format!("must be finite, got {} {unit}", show_number(value)), "give a finite number"))
        }
    }

    /// A finite value > 0.
    ///
    /// # Errors
    /// When `value` is not finite or not positive.
    pub fn positive(&self, key: &str, value: f64, unit: &str) -> Result<f64, InputError> {
        if value.is_finite() && value > 0.0 {
            Ok(value)
        } else {
            Err(self.invalid(key, format!("must be positive, got {} {unit}", show_number(value)), "give a finite value greater than zero"))
        }
    }

    /// A finite value ≥ 0.
    ///
    /// # Errors
    /// When `value` is not finite or negative.
    pub fn non_negative(&self, key: &str, value: f64, unit: &str) -> Result<f64, InputError> {
        if value.is_finite() && value >= 0.0 {
            Ok(value)
        } else {
            Err(self.invalid(key, format!("must be zero or positive, got {} {unit}", show_number(value)), "give a finite value, zero or greater"))
        }
    }

    /// A finite value inside its plausible range (see [`Plausible`]).
    ///
    /// # Errors
    /// When `value` is not finite or lies outside `range`, naming the range, its unit and why.
    pub fn within(&self, key: &str, value: f64, range: &Plausible) -> Result<f64, InputError> {
        range.admit(key, value).map_err(|(problem, hint)| self.invalid(key, problem, hint))
    }

    /// A count inside its bound (at least `min`, at most `max`), so that no input runs for hours
    /// by accident.
    ///
    /// # Errors
    /// When `value` lies outside `min..=max`.
    pub fn count(&self, key: &str, value: u64, min: u64, max: u64, why: &str) -> Result<u64, InputError> {
        if (min..=max).contains(&value) {
            Ok(value)
        } else {
            Err(self.invalid(key, format!("{value} is outside {min}–{max} ({why})"), format!("give {key} between {min} and {max}")))
        }
    }

    /// A value that must be present for this kind of table.
    ///
    /// # Errors
    /// When `value` is `None`.
    pub fn required<T: Copy>(&self, key: &str, value: Option<T>, why: &str) -> Result<T, InputError> {
        value.ok_or_else(|| self.invalid(key, format!("missing: {why}"), format!("add `{key} = ...`")))
    }

    /// A value that must be absent for this kind of table.
    ///
    /// # Errors
    /// When `present` is true.
    pub fn unused(&self, key: &str, present: bool, why: &str) -> Result<(), InputError> {
        if present {
            Err(self.invalid(key, format!("not used {why}"), "remove the key"))
        } else {
            Ok(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_hint_suggests_suffixed_name() {
        let expected = vec!["shape".to_string(), "diameter_um".to_string(), "length_um".to_string()];
        assert!(unknown_key_hint("diameter", &expected).contains("`diameter_um`"));
        assert!(unknown_key_hint("diameter_mm", &expected).contains("`diameter_um`"));
        assert!(unknown_key_hint("colour", &expected).contains("expected one of"));
    }

    #[test]
    fn locates_keys_in_array_tables() {
        let text = "name = \"x\"\n[[plaque]]\nkind = \"a\"\n[[plaque]]\nkind = \"b\"\n[device]\nkind = 1\n";
        assert_eq!(locate(text, Table::array("plaque", 1), "kind"), Some(5));
        assert_eq!(locate(text, Table::array("plaque", 0), "kind"), Some(3));
        assert_eq!(locate(text, Table::plain("device"), "kind"), Some(7));
        assert_eq!(locate(text, Table::plain("device"), "absent"), Some(6));
        assert_eq!(locate(text, Table::plain(""), "name"), Some(1));
        assert_eq!(table_at_line(text, 5), ("plaque".to_string(), Some(1)));
    }
}
