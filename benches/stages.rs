//! Criterion benchmarks of every stage (placeholder until the performance issue).
#![allow(missing_docs)]
use criterion::{criterion_group, criterion_main, Criterion};

fn star(n: usize) -> Vec<[f64; 2]> {
    (0..n)
        .map(|i| {
            let a = i as f64 / n as f64 * std::f64::consts::TAU;
            let r = 50.0 * (1.0 + 0.3 * (3.0 * a).cos());
            [r * a.cos(), r * a.sin()]
        })
        .collect()
}

fn bench_detect(c: &mut Criterion) {
    let s = star(400);
    let p = recontour::Params::default();
    c.bench_function("detect/100", |b| {
        b.iter(|| recontour::detect(&s, &s, &p).unwrap())
    });
}

criterion_group!(benches, bench_detect);
criterion_main!(benches);
