//! Input fuzzing shared by `tests/scene_fuzz.rs` (about 1000 mutants of every bundled file on
//! each `cargo test`) and `examples/fuzz.rs` (10⁵ and more, with counts): mutants of the key
//! lines of the bundled scene and design files, loaded, classified, and a few built and stepped.

#![allow(dead_code)]

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use microlancet::clearance::rng::Xoshiro256;
use microlancet::cutting::run_steps;
use microlancet::design::Design;
use microlancet::error::InputError;
use microlancet::scene::Scene;

/// Replacement values: negative, zero, huge, tiny, non-finite, wrong types.
const NUMBERS: [&str; 15] = ["-1.0", "0.0", "0", "-0.0", "1e308", "-1e308", "nan", "inf", "-inf", "NaN", "1e-300", "\"12\"", "[]", "99999999999", "4294967295"];
const JUNK: [&str; 8] = ["[", "]]", "=", "\"", "[[plaque]]", "[lumen]", "µ", "x = "];

/// A bundled input file.
#[derive(Debug, Clone)]
pub struct Bundled {
    /// File name under `scenes/`.
    pub name: String,
    /// Its text.
    pub text: String,
    /// A design file rather than a scene.
    pub is_design: bool,
}

/// Every bundled scene and design file, in name order.
pub fn bundled() -> Vec<Bundled> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir).expect("scenes/").flatten().map(|e| e.path()).filter(|p| p.extension().is_some_and(|e| e == "toml")).collect();
    files.sort();
    files
        .into_iter()
        .filter_map(|p| {
            let text = std::fs::read_to_string(&p).ok()?;
            let name = p.file_name()?.to_string_lossy().into_owned();
            // A study crosses scenes; it is not a scene itself.
            if name.contains("study") {
                return None;
            }
            Some(Bundled { is_design: text.contains("[geometry]"), name, text })
        })
        .collect()
}

fn pick<'a>(rng: &mut Xoshiro256, items: &'a [&'a str]) -> &'a str {
    items[index(rng, items.len())]
}

fn index(rng: &mut Xoshiro256, n: usize) -> usize {
    if n == 0 {
        0
    } else {
        (rng.next_u64() % n as u64) as usize
    }
}

/// Whether a line is a `key = value` line (not a comment, a header or a blank).
fn is_key_line(line: &str) -> bool {
    let t = line.trim_start();
    !t.starts_with('#') && !t.starts_with('[') && t.contains('=')
}

/// Replaces one number-looking token of a line's value.
fn mutate_number(line: &str, rng: &mut Xoshiro256) -> String {
    let Some(eq) = line.find('=') else { return line.to_string() };
    let starts: Vec<usize> = line
        .char_indices()
        .filter(|(i, c)| *i > eq && (c.is_ascii_digit() || *c == '-') && !line.as_bytes()[i - 1].is_ascii_alphanumeric() && line.as_bytes()[i - 1] != b'_')
        .map(|(i, _)| i)
        .collect();
    if starts.is_empty() {
        return format!("{} {}", &line[..=eq], pick(rng, &NUMBERS));
    }
    let s = starts[index(rng, starts.len())];
    let e = line[s..].find(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-' || c == 'e' || c == '+')).map_or(line.len(), |k| s + k);
    format!("{}{}{}", &line[..s], pick(rng, &NUMBERS), &line[e..])
}

/// Renames the key of a `key = value` line.
fn rename_key(line: &str, rng: &mut Xoshiro256) -> String {
    let Some((key, rest)) = line.split_once('=') else { return line.to_string() };
    let key = key.trim();
    let renamed = match rng.next_u64() % 3 {
        0 => key.rsplit_once('_').map_or(format!("{key}_x"), |(stem, _)| stem.to_string()),
        1 => format!("{key}_mm"),
        _ => "mystery".to_string(),
    };
    format!("{renamed} ={rest}")
}

/// One to three edits of the key lines: deleted, a number replaced, the key renamed, the line
/// duplicated, junk inserted before it, or the file truncated inside it.
pub fn mutate(text: &str, rng: &mut Xoshiro256) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    for _ in 0..1 + index(rng, 3) {
        let keys: Vec<usize> = (0..lines.len()).filter(|&i| is_key_line(&lines[i])).collect();
        if keys.is_empty() {
            break;
        }
        let i = keys[index(rng, keys.len())];
        match rng.next_u64() % 8 {
            0 => {
                lines.remove(i);
            }
            1..=3 => lines[i] = mutate_number(&lines[i], rng),
            4 => lines[i] = rename_key(&lines[i], rng),
            5 => {
                let copy = lines[i].clone();
                lines.insert(i, copy);
            }
            6 => lines.insert(i, pick(rng, &JUNK).to_string()),
            _ => {
                let cut = index(rng, lines[i].len());
                let cut = (0..=cut).rev().find(|&c| lines[i].is_char_boundary(c)).unwrap_or(0);
                lines[i].truncate(cut);
                lines.truncate(i + 1);
            }
        }
    }
    lines.join("\n")
}

/// What became of one mutant.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Outcome {
    /// Loaded.
    Accepted,
    /// Refused with a conforming one-line message.
    Rejected,
    /// A defect: a panic, a multi-line message, or one that names no key (or no line for a key
    /// the file has).
    Defect(String),
}

/// The file name mutants are loaded under.
pub const FUZZ_PATH: &str = "fuzz/input.toml";

/// Loads a mutant as a scene or a design and classifies the result.
pub fn load(mutated: &str, is_design: bool) -> (Outcome, Option<Scene>) {
    let path = Path::new(FUZZ_PATH);
    let result = catch_unwind(AssertUnwindSafe(|| if is_design { Design::from_toml_str(mutated, path).map(|_| None) } else { Scene::from_toml_str(mutated, path).map(Some) }));
    match result {
        Err(_) => (Outcome::Defect("the loader panicked".into()), None),
        Ok(Ok(scene)) => (Outcome::Accepted, scene),
        Ok(Err(e)) => (check_message(&e, mutated), None),
    }
}

/// A conforming message is one line naming the file, and for a value error the key, with the
/// line whenever the file has that key.
fn check_message(e: &InputError, mutated: &str) -> Outcome {
    let msg = e.to_string();
    if msg.contains('\n') {
        return Outcome::Defect(format!("multi-line message: {msg:?}"));
    }
    if !msg.starts_with(FUZZ_PATH) {
        return Outcome::Defect(format!("names no file: {msg}"));
    }
    if let InputError::Invalid { at, .. } = e {
        if at.key.is_empty() {
            return Outcome::Defect(format!("names no key: {msg}"));
        }
        let leaf = at.key.rsplit('.').next().unwrap_or(&at.key);
        let leaf = leaf.split('[').next().unwrap_or(leaf);
        let in_file = mutated.lines().any(|l| is_key_line(l) && l.split('=').next().is_some_and(|k| k.trim() == leaf));
        if in_file && at.line.is_none() {
            return Outcome::Defect(format!("names no line for a key the file has: {msg}"));
        }
    }
    if !msg.contains("hint:") && !matches!(e, InputError::Parse { .. }) {
        return Outcome::Defect(format!("no hint: {msg}"));
    }
    Outcome::Rejected
}

/// Builds an accepted scene's world and steps it; a non-finite state or a divergence is a
/// defect (the loader should have refused the input), any other error must be one line.
pub fn build_and_step(scene: &Scene, steps: usize) -> Outcome {
    match catch_unwind(AssertUnwindSafe(|| run_steps(scene, steps).map(|_| ()))) {
        Err(_) => Outcome::Defect("building or stepping panicked".into()),
        Ok(Ok(())) => Outcome::Accepted,
        Ok(Err(e)) => {
            let msg = e.to_string();
            if msg.contains('\n') || msg.is_empty() {
                Outcome::Defect(format!("multi-line or empty error {msg:?}"))
            } else if msg.contains("non-finite") || msg.contains("diverged") {
                Outcome::Defect(format!("accepted input diverged: {msg}"))
            } else {
                Outcome::Rejected
            }
        }
    }
}

/// Counts over a fuzz run.
#[derive(Debug, Default, Clone)]
pub struct Counts {
    /// Mutants loaded.
    pub accepted: usize,
    /// Mutants refused with conforming messages.
    pub rejected: usize,
    /// Accepted mutants built and stepped.
    pub stepped: usize,
    /// Of those, refused when built (a one-line error, not a divergence).
    pub refused_at_build: usize,
    /// Defects, with the mutant that showed each (the first few kept).
    pub defects: Vec<(String, String)>,
    /// Number of defects in all.
    pub defect_count: usize,
}

impl Counts {
    fn record(&mut self, outcome: Outcome, mutated: &str, file: &str) {
        match outcome {
            Outcome::Accepted => {}
            Outcome::Rejected => {}
            Outcome::Defect(why) => {
                self.defect_count += 1;
                if self.defects.len() < 5 {
                    self.defects.push((format!("{file}: {why}"), mutated.to_string()));
                }
            }
        }
    }
}

/// `per_file` mutants of every bundled file from `seed`; the first `build_per_file` accepted
/// scene mutants of each file are built and stepped `steps` times.
pub fn run(per_file: usize, build_per_file: usize, steps: usize, seed: u64) -> Counts {
    let mut rng = Xoshiro256::from_seed(seed);
    let mut counts = Counts::default();
    for file in bundled() {
        let mut built = 0;
        for _ in 0..per_file {
            let mutated = mutate(&file.text, &mut rng);
            let (outcome, scene) = load(&mutated, file.is_design);
            match &outcome {
                Outcome::Accepted => counts.accepted += 1,
                Outcome::Rejected => counts.rejected += 1,
                Outcome::Defect(_) => {}
            }
            counts.record(outcome, &mutated, &file.name);
            if let Some(scene) = scene.filter(|_| built < build_per_file) {
                built += 1;
                counts.stepped += 1;
                let stepped = build_and_step(&scene, steps);
                if stepped == Outcome::Rejected {
                    counts.refused_at_build += 1;
                }
                counts.record(stepped, &mutated, &file.name);
            }
        }
    }
    counts
}
