//! About 1000 mutants of the key lines of every bundled scene and design file (deleted lines,
//! numbers turned negative, zero, huge or NaN, renamed keys, truncations, stray brackets) never
//! make the loader panic; every refusal is one line naming the file, the key, and the line where
//! the file has the key; the first accepted mutants of each scene build a Rapier world and step
//! it without a panic, a non-finite state or a divergence.

use crate::fuzz_support;

/// Mutants per bundled file.
const PER_FILE: usize = 1000;
/// Accepted mutants built and stepped per scene (a world takes a while to build).
const BUILT_PER_FILE: usize = 6;
/// Steps of each built world.
const STEPS: usize = 3;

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
}
