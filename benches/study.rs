//! Per-case overhead of a design study against the cost of a case: the bookkeeping (case by
//! mixed radix, seed, row into columns and Parquet, amortised over 1000 rows), the case's scene
//! (TOML edits and the full scene validation) and a whole analytic case of the bundled study.

use std::path::Path;

use criterion::{criterion_group, Criterion};
use microlancet::study::cases::{case_at, case_scene, CaseBuilder};
use microlancet::study::seed::case_seed;
use microlancet::study::{rows_to_columns, run_case, Study};
use std::hint::black_box;

fn study(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/lumen-study.toml");
    let s = Study::from_path(&path).expect("bundled study");
    let scratch = std::env::temp_dir().join(format!("microlancet-bench-study-{}", std::process::id()));
    let builder = CaseBuilder::new(&s, &scratch).expect("scaled designs");
    // Seeded inputs: 1000 rows of the study (case 137's, re-indexed) for the table cost.
    let row = run_case(&s, 137, &builder);
    let rows: Vec<_> = (0..1000u64).map(|i| microlancet::study::Row { case: i, ..row.clone() }).collect();
    let mut g = c.benchmark_group("study");
    g.bench_function("bookkeeping per case (case, seed, columns + Parquet / 1000)", |b| {
        let mut i = 0u64;
        b.iter(|| {
            i = (i + 1) % 1000;
            black_box(case_at(&s, i));
            black_box(case_seed(s.seed, i));
        })
    });
    g.bench_function("1000 rows to columns and Parquet", |b| b.iter(|| black_box(microlancet::columns::write_parquet(&rows_to_columns(&s, &rows).columns).expect("encode"))));
    g.bench_function("case scene (TOML edits + scene validation)", |b| {
        let case = case_at(&s, 137).expect("case");
        b.iter(|| black_box(case_scene(&s, &case, &builder).expect("scene")))
    });
    g.sample_size(10);
    g.bench_function("whole analytic case (closed form, clearance, force margin, 8 draws)", |b| b.iter(|| black_box(run_case(&s, 137, &builder))));
    g.finish();
    let _ = std::fs::remove_dir_all(&scratch);
}

criterion_group!(benches, study);
