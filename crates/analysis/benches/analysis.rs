//! Timing of the two costly estimators: a 100,000-point elution fit by (1.28) (target < 50 ms)
//! and the Rose index of 100,000 particles (target < 20 ms).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use rand::{RngExt, SeedableRng};
use rand_distr::{Distribution, Normal};
use rand_xoshiro::Xoshiro256PlusPlus;
use tamis_analysis::elution::{ElutionFitOptions, ElutionLaw, LawParams, fit_elution};
use tamis_analysis::mixing::{MixingOptions, Species, rose_index};

/// CPU time of the whole process (all threads), ns, from `/proc/self/stat` (utime + stime in
/// clock ticks, assumed 100 Hz), to separate the cost of the code from the wait caused by other
/// processes on a shared machine.
fn process_cpu_ns() -> Option<u64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the parenthesised command name; utime and stime are fields 14 and 15.
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = f.get(11)?.parse::<u64>().ok()? + f.get(12)?.parse::<u64>().ok()?;
    Some(ticks * 10_000_000)
}

/// Prints wall and CPU time per call of `f` over `n` calls.
fn report_cpu(name: &str, n: u32, mut f: impl FnMut()) {
    let (w0, c0) = (std::time::Instant::now(), process_cpu_ns());
    for _ in 0..n {
        f();
    }
    let wall = w0.elapsed().as_secs_f64() * 1e3 / n as f64;
    if let (Some(c0), Some(c1)) = (c0, process_cpu_ns()) {
        let cpu = (c1 - c0) as f64 * 1e-6 / n as f64;
        eprintln!("{name}: wall {wall:.2} ms, CPU {cpu:.2} ms per call ({n} calls)");
    }
}

fn elution(c: &mut Criterion) {
    let (x, p) = (0.16, LawParams::new(0.04, 2e-4));
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
    let noise = Normal::new(0.0, 0.01).unwrap();
    let n = 100_000;
    let t: Vec<f64> = (0..n).map(|i| 0.4 + 11.6 * i as f64 / n as f64).collect();
    let y: Vec<f64> = t
        .iter()
        .map(|&t| ElutionLaw::Advection.cumulative(x, &p, t) + noise.sample(&mut rng))
        .collect();
    let opts = ElutionFitOptions::default();
    let f = fit_elution(ElutionLaw::Advection, x, &t, &y, &opts).unwrap();
    eprintln!(
        "fit: V = {}, D = {}, {} passes, {:?}",
        f.velocity(),
        f.d_par(),
        f.iterations,
        f.termination
    );
    report_cpu("fit_elution_1.28_100k", 40, || {
        black_box(fit_elution(ElutionLaw::Advection, x, &t, &y, &opts).unwrap());
    });
    c.bench_function("fit_elution_1.28_100k", |b| {
        b.iter(|| {
            fit_elution(
                ElutionLaw::Advection,
                x,
                black_box(&t),
                black_box(&y),
                &opts,
            )
        })
    });
}

fn rose(c: &mut Criterion) {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(2);
    let mut pts = |n: usize| -> (Vec<f64>, Vec<f64>) {
        (0..n)
            .map(|_| (rng.random_range(-0.1..0.1), rng.random_range(-0.1..0.1)))
            .unzip()
    };
    let (ax, ay) = pts(50_000);
    let (bx, by) = pts(50_000);
    let opts = MixingOptions::default();
    report_cpu("rose_index_100k", 200, || {
        let a = Species::new(&ax, &ay, 1.0);
        let b = Species::new(&bx, &by, 1.0);
        black_box(rose_index(a, b, &opts).unwrap());
    });
    c.bench_function("rose_index_100k", |b| {
        b.iter(|| {
            rose_index(
                Species::new(black_box(&ax), &ay, 1.0),
                Species::new(black_box(&bx), &by, 1.0),
                &opts,
            )
        })
    });
}

criterion_group!(benches, elution, rose);
criterion_main!(benches);
