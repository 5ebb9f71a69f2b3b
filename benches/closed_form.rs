//! Closed-form evaluation speed: pose, tip and ρ_k over many Δu (seeded inputs).

use criterion::{criterion_group, BatchSize, Criterion, Throughput};
use microlancet::kinematics::Linkage;
use std::hint::black_box;

fn seeded_du(n: usize) -> Vec<f64> {
    // SplitMix64, so every run evaluates the same Δu ∈ [−20, 5] µm.
    let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
    (0..n)
        .map(|_| {
            s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = s;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^= z >> 31;
            -20.0 + 25.0 * (z >> 11) as f64 / (1u64 << 53) as f64
        })
        .collect()
}

fn closed_form(c: &mut Criterion) {
    let linkage = Linkage::paper();
    let n = 100_000;
    let du = seeded_du(n);
    let mut g = c.benchmark_group("closed_form");
    g.throughput(Throughput::Elements(n as u64));
    g.bench_function("batch tip + rho_k, 1e5 du", |b| {
        let (mut x, mut y, mut r) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        b.iter(|| {
            linkage.evaluate_batch(black_box(&du), &mut x, &mut y, &mut r).expect("in range");
            black_box((&x, &y, &r));
        })
    });
    g.bench_function("scalar pose + rho_k, 1e5 du", |b| {
        b.iter_batched(
            || du.clone(),
            |du| {
                let mut acc = 0.0;
                for &d in &du {
                    let p = linkage.pose(d).expect("in range");
                    acc += p.n.x + linkage.rho_k(d).expect("in range");
                }
                black_box(acc)
            },
            BatchSize::LargeInput,
        )
    });
    g.finish();
}

criterion_group!(benches, closed_form);
