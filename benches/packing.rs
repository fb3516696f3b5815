//! Powell deposition speed (target: 100,000 spheres in under 10 s on a 2-core machine).
//!
//! `cargo bench -p tamis-packing --bench packing -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use tamis_packing::{Distribution, PowellParams, generate};

fn bench_powell(c: &mut Criterion) {
    let mut g = c.benchmark_group("powell");
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(20));
    for (count, dispersion) in [(20_000, 0.05), (20_000, 0.2), (100_000, 0.05)] {
        let p = PowellParams::cubic(count, 0.016)
            .with_dispersion(dispersion, Distribution::Uniform)
            .with_seed(1);
        g.bench_function(format!("{count}_spheres_dispersion_{dispersion}"), |b| {
            b.iter(|| {
                let packing = generate(black_box(&p)).expect("valid parameters");
                assert_eq!(packing.len(), count);
                packing.report.top
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench_powell);
criterion_main!(benches);
