//! About 1000 mutants of the key lines of every bundled scene and design file (deleted lines,
//! numbers turned negative, zero, huge or NaN, renamed keys, truncations, stray brackets) never
//! make the loader panic; every refusal is one line naming the file, the key, and the line where
//! the file has the key; the first accepted mutants of each scene build a Rapier world and step
//! it without a panic, and the first of each is stepped far enough (130 steps) that a scene known
//! to diverge (the calcified nodule at 2000 steps per stroke, at step 122) is caught, without a
//! non-finite state or a divergence.

use crate::fuzz_support;

/// Mutants per bundled file.
const PER_FILE: usize = 1000;
/// Accepted mutants built and stepped per scene (a world takes a while to build).
const BUILT_PER_FILE: usize = 6;
/// Steps of each built world (these check that an accepted mutant builds and steps at all).
const STEPS: usize = 3;
/// Steps of the first accepted mutant of each scene: the calcified nodule at 2000 steps per
/// stroke (a known divergence, the tip ringing on the stiff contact) diverges at t = 305 µs,
/// step 122 of 2.5 µs; 130 steps reveal it (3 steps, as before, did not).
const DIVERGENCE_STEPS: usize = 130;
// The whole fuzz test costs about 9 s of CPU (6000 mutants loaded twice, 30 worlds stepped 3
// times, 5 stepped 130 times); the divergence check about 3.5 s.

#[test]
fn mutated_inputs_are_refused_in_one_line_by_key_or_run_without_divergence() {
    let counts = fuzz_support::run(PER_FILE, BUILT_PER_FILE, STEPS, 0x5eed);
    let shown: Vec<String> = counts.defects.iter().map(|(why, mutant)| format!("{why}\n--- mutant ---\n{mutant}\n")).collect();
    println!(
        "{} accepted, {} refused, {} stepped ({} refused when built), {} defects",
        counts.accepted, counts.rejected, counts.stepped, counts.refused_at_build, counts.defect_count
    );
    assert_eq!(counts.defect_count, 0, "{} defects, first ones:\n{}", counts.defect_count, shown.join("\n"));
    assert!(counts.rejected > counts.accepted / 4, "mutations too gentle: {counts:?}");
    assert!(counts.stepped > counts.refused_at_build, "no accepted mutant built a world: {counts:?}");
    // The same seed: the first accepted mutant of each scene again, stepped DIVERGENCE_STEPS.
    let long = fuzz_support::run(PER_FILE, 1, DIVERGENCE_STEPS, 0x5eed);
    let shown: Vec<String> = long.defects.iter().map(|(why, mutant)| format!("{why}\n--- mutant ---\n{mutant}\n")).collect();
    println!("{} stepped {DIVERGENCE_STEPS} steps ({} refused when built), {} defects", long.stepped, long.refused_at_build, long.defect_count);
    assert_eq!(long.defect_count, 0, "{} defects over {DIVERGENCE_STEPS} steps, first ones:\n{}", long.defect_count, shown.join("\n"));
    assert!(long.stepped >= 5, "fewer than one long-stepped mutant per scene: {long:?}");
}

#[test]
fn the_long_step_count_catches_a_known_divergence() {
    // The check the fuzz applies to a stepped mutant sees a scene that does diverge: the
    // nodule at 2000 steps per stroke (README: its scene steps 8000 times because of this).
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let path = dir.join("calcified-nodule.toml");
    let text = std::fs::read_to_string(&path).expect("readable");
    assert!(text.contains("steps_per_stroke = 8000"), "scenes/calcified-nodule.toml no longer steps 8000 times per stroke");
    let scene = microlancet::scene::Scene::from_toml_str(&text.replace("steps_per_stroke = 8000", "steps_per_stroke = 2000"), &path).expect("loads");
    match fuzz_support::build_and_step(&scene, DIVERGENCE_STEPS) {
        fuzz_support::Outcome::Defect(why) => assert!(why.contains("diverged"), "{why}"),
        other => panic!("the nodule at 2000 steps per stroke ran {DIVERGENCE_STEPS} steps without a divergence: {other:?}"),
    }
}
