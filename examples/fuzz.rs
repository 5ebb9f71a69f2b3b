//! Fuzzes the loaders with N mutants of the bundled scene and design files and reports counts:
//! accepted, refused (one line, naming the key and its line), built and stepped, and defects
//! (panics, multi-line or keyless messages, divergence of an accepted file).
//!
//! `cargo run --release --example fuzz -- 100000 [SEED]`; exit 1 when any defect is found.

#[path = "../tests/fuzz_support/mod.rs"]
mod fuzz_support;

fn main() -> std::process::ExitCode {
    let mut args = std::env::args().skip(1);
    let total: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(100_000);
    let seed: u64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(1);
    let files = fuzz_support::bundled().len().max(1);
    let per_file = total.div_ceil(files);
    let start = std::time::Instant::now();
    let counts = fuzz_support::run(per_file, 20, 3, seed);
    println!("mutants            {} ({per_file} of each of {files} files, seed {seed})", per_file * files);
    println!("accepted           {}", counts.accepted);
    println!("refused            {} (one line, naming file, key and line)", counts.rejected);
    println!("built and stepped  {} ({} refused when built)", counts.stepped, counts.refused_at_build);
    println!("defects            {}", counts.defect_count);
    println!("time               {:.1} s", start.elapsed().as_secs_f64());
    for (why, mutant) in &counts.defects {
        println!("\n{why}\n--- mutant ---\n{mutant}");
    }
    if counts.defect_count == 0 {
        std::process::ExitCode::SUCCESS
    } else {
        std::process::ExitCode::from(1)
    }
}
