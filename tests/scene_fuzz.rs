//! Mutated scene texts (deleted lines, numbers turned negative, zero, huge or NaN, renamed
//! keys, truncations, stray brackets) never make the loader panic, and every error is one line
//! that names the file; the accepted ones build a Rapier world and step it without a panic,
//! any error again one line.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;

use microlancet::clearance::rng::Xoshiro256;
use microlancet::cutting::run_steps;
use microlancet::scene::Scene;

const ITERATIONS_PER_SCENE: usize = 150;
/// Accepted mutants built and stepped, over all scenes (a debug build takes a while per world).
const WORLDS_BUILT: usize = 40;
/// Steps of each built world.
const STEPS: usize = 3;
const NUMBERS: [&str; 14] = ["-1.0", "0.0", "0", "-0.0", "1e308", "-1e308", "nan", "inf", "-inf", "NaN", "1e-300", "\"12\"", "[]", "99999999999"];
const JUNK: [&str; 8] = ["[", "]]", "=", "\"", "[[plaque]]", "[lumen]", "µ", "x = "];

fn pick<'a>(rng: &mut Xoshiro256, items: &'a [&'a str]) -> &'a str {
    items[(rng.next_u64() % items.len() as u64) as usize]
}

fn index(rng: &mut Xoshiro256, n: usize) -> usize {
    if n == 0 {
        0
    } else {
        (rng.next_u64() % n as u64) as usize
    }
}

/// Replaces one number-looking token of a line.
fn mutate_number(line: &str, rng: &mut Xoshiro256) -> String {
    let starts: Vec<usize> = line
        .char_indices()
        .filter(|(i, c)| (c.is_ascii_digit() || *c == '-') && (*i == 0 || !line.as_bytes()[i - 1].is_ascii_alphanumeric() && line.as_bytes()[i - 1] != b'_'))
        .map(|(i, _)| i)
        .collect();
    if starts.is_empty() {
        return line.to_string();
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

fn mutate(text: &str, rng: &mut Xoshiro256) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    for _ in 0..1 + index(rng, 3) {
        let i = index(rng, lines.len());
        match rng.next_u64() % 7 {
            0 if !lines.is_empty() => {
                lines.remove(i);
            }
            1 | 2 if !lines.is_empty() => lines[i] = mutate_number(&lines[i], rng),
            3 if !lines.is_empty() => lines[i] = rename_key(&lines[i], rng),
            4 if !lines.is_empty() => {
                let copy = lines[i].clone();
                lines.insert(index(rng, lines.len()), copy);
            }
            5 => lines.insert(i, pick(rng, &JUNK).to_string()),
            _ => {
                let joined = lines.join("\n");
                let mut cut = index(rng, joined.len());
                while !joined.is_char_boundary(cut) {
                    cut -= 1;
                }
                lines = joined[..cut].lines().map(str::to_string).collect();
            }
        }
    }
    lines.join("\n")
}

#[test]
fn mutated_scenes_never_panic_and_errors_are_one_line() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut texts: Vec<String> = vec![];
    for entry in std::fs::read_dir(&dir).expect("scenes/") {
        let path = entry.expect("entry").path();
        if path.extension().and_then(|e| e.to_str()) == Some("toml") && path.file_name().and_then(|n| n.to_str()) != Some("paper-design.toml") {
            texts.push(std::fs::read_to_string(&path).expect("readable"));
        }
    }
    texts.sort();
    let mut rng = Xoshiro256::from_seed(0x5eed);
    let (mut rejected, mut accepted) = (0, 0);
    // The first accepted mutants of every scene, spread evenly over the scenes.
    let per_scene = WORLDS_BUILT.div_ceil(texts.len().max(1));
    let mut to_build: Vec<(Scene, String)> = vec![];
    for text in &texts {
        let mut kept = 0;
        for _ in 0..ITERATIONS_PER_SCENE {
            let mutated = mutate(text, &mut rng);
            let result = catch_unwind(|| Scene::from_toml_str(&mutated, Path::new("fuzz/scene.toml")));
            match result {
                Err(_) => panic!("the loader panicked on:\n{mutated}"),
                Ok(Ok(scene)) => {
                    accepted += 1;
                    if kept < per_scene && to_build.len() < WORLDS_BUILT {
                        kept += 1;
                        to_build.push((scene, mutated));
                    }
                }
                Ok(Err(e)) => {
                    let msg = e.to_string();
                    assert!(!msg.contains('\n'), "multi-line error {msg:?} for:\n{mutated}");
                    assert!(msg.starts_with("fuzz/scene.toml"), "error does not name the file: {msg}");
                    assert!(msg.contains("hint:") || msg.contains("cannot read"), "error without a hint: {msg}\nfor:\n{mutated}");
                    rejected += 1;
                }
            }
        }
    }
    assert!(rejected > accepted / 4, "mutations too gentle: {rejected} rejected, {accepted} accepted");
    assert!(to_build.len() >= WORLDS_BUILT.min(accepted) / 2, "only {} accepted mutants to build", to_build.len());
    let (mut built, mut refused) = (0, 0);
    for (scene, mutated) in &to_build {
        match catch_unwind(AssertUnwindSafe(|| build_and_step(scene))) {
            Err(_) => panic!("building or stepping the world panicked on:\n{mutated}"),
            Ok(Ok(())) => built += 1,
            Ok(Err(msg)) => {
                assert!(!msg.is_empty() && !msg.contains('\n'), "multi-line or empty error {msg:?} for:\n{mutated}");
                refused += 1;
            }
        }
    }
    assert!(built > 0, "no accepted mutant built a world ({refused} of {} refused)", to_build.len());
}

/// Builds the scene's world and steps it [`STEPS`] times; the first error as text.
fn build_and_step(scene: &Scene) -> Result<(), String> {
    run_steps(scene, STEPS).map(|_| ()).map_err(|e| e.to_string())
}
