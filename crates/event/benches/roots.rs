//! ns per quartic for every root method (random parabola–sphere cases of the percolation
//! scene's size), and the cost of one moving–moving quadratic prediction.
//!
//! `cargo bench -p tamis-event --bench roots -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use tamis_event::RootMethod;
use tamis_event::predict::pair_contact;
use tamis_event::roots::cases::random_parabola_sphere;

fn bench(c: &mut Criterion) {
    let set = random_parabola_sphere(1000, 7);
    let mut g = c.benchmark_group("earliest_contact_x1000");
    for m in RootMethod::ALL {
        g.bench_function(m.name(), |b| {
            b.iter(|| {
                let mut acc = 0.0;
                for case in &set {
                    if let Some(t) = m.earliest_contact(black_box(&case.quartic)) {
                        acc += t;
                    }
                }
                acc
            })
        });
    }
    g.bench_function("pair_quadratic", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for case in &set {
                if let Some(t) = pair_contact(black_box(case.r), black_box(case.v), 0.0016) {
                    acc += t;
                }
            }
            acc
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
