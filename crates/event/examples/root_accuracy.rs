//! What accuracy costs: worst error, misses and ns per quartic for every root method, on the
//! hard cases and on 100,000 random parabola–sphere cases. Prints the markdown tables of
//! `docs/accuracy/event.md`.
//!
//! `cargo run --release -p tamis-event --example root_accuracy [-- cases]`
//!
//! References: hard cases have closed forms; random cases are referenced to the default
//! method's root polished by Newton steps evaluated in double-double arithmetic on the same
//! f64 coefficients (so the table measures the solvers, not the coefficient rounding).

use std::hint::black_box;
use std::time::Instant;

use tamis_core::DVec3;
use tamis_event::RootMethod;
use tamis_event::predict::quartic_coefficients;
use tamis_event::roots::cases::{PERCOLATION_SIGMA, from_roots, random_parabola_sphere};
use tamis_event::roots::poly::{horner, two_prod, two_sum};

const G: f64 = 9.81;
const GV: DVec3 = DVec3::new(0.0, 0.0, -G);

#[derive(Clone, Copy)]
struct Dd(f64, f64);

fn dd_add(a: Dd, b: Dd) -> Dd {
    let (s, e) = two_sum(a.0, b.0);
    let e = e + a.1 + b.1;
    let (h, l) = two_sum(s, e);
    Dd(h, l)
}

fn dd_mul(a: Dd, b: Dd) -> Dd {
    let (p, e) = two_prod(a.0, b.0);
    let e = e + a.0 * b.1 + a.1 * b.0;
    let (h, l) = two_sum(p, e);
    Dd(h, l)
}

/// f(τ) in double-double for f64 coefficients (ascending).
fn dd_horner(c: &[f64; 5], t: Dd) -> Dd {
    let mut acc = Dd(0.0, 0.0);
    for &ck in c.iter().rev() {
        acc = dd_add(dd_mul(acc, t), Dd(ck, 0.0));
    }
    acc
}

fn polish(c: &[f64; 5], t: f64) -> f64 {
    let d = [c[1], 2.0 * c[2], 3.0 * c[3], 4.0 * c[4]];
    let mut x = Dd(t, 0.0);
    for _ in 0..4 {
        let f = dd_horner(c, x);
        let df = horner(&d, x.0);
        if df == 0.0 {
            break;
        }
        x = dd_add(x, Dd(-(f.0 + f.1) / df, 0.0));
    }
    x.0 + x.1
}

/// (name, quartic, expected earliest contact or None)
type Case = (String, [f64; 5], Option<f64>);

fn hard_cases() -> Vec<Case> {
    let mut v = Vec::new();
    let sigma = PERCOLATION_SIGMA;
    for k in 3..=12 {
        let x = sigma + sigma * 10f64.powi(-k);
        let gap = x - sigma;
        let vz = 0.5;
        let want = 2.0 * gap / (vz + (vz * vz + 2.0 * G * gap).sqrt());
        let c = quartic_coefficients(
            DVec3::new(0.0, 0.0, x),
            DVec3::new(0.0, 0.0, -vz),
            GV,
            sigma,
        );
        v.push((format!("tiny head-on 1e-{k} σ"), c, Some(want)));
    }
    let s = 1.0 / 1024.0;
    for k in 3..=12 {
        let x = 4.0 * s + 5.0 * s * 10f64.powi(-k);
        let c = quartic_coefficients(
            DVec3::new(x, 3.0 * s, 0.0),
            DVec3::new(-1.0, 0.0, 0.0),
            GV,
            5.0 * s,
        );
        v.push((format!("tiny oblique 1e-{k} σ"), c, Some(x - 4.0 * s)));
    }
    for vz in [1.0, 1e-1, 1e-2, 1e-3, 1e-4] {
        let c = quartic_coefficients(
            DVec3::new(0.0, 0.0, sigma),
            DVec3::new(0.0, 0.0, vz),
            GV,
            sigma,
        );
        v.push((format!("apex re-hit v = {vz}"), c, Some(2.0 * vz / G)));
    }
    let h = 0.03;
    for k in 4..=12 {
        let b = sigma * (1.0 - 10f64.powi(-k));
        let zc = ((sigma - b) * (sigma + b)).sqrt();
        let c = quartic_coefficients(DVec3::new(b, 0.0, h), DVec3::ZERO, GV, sigma);
        v.push((
            format!("grazing 1e-{k} σ"),
            c,
            Some((2.0 * (h - zc) / G).sqrt()),
        ));
    }
    v
}

fn suite_cases() -> Vec<(String, [f64; 5], f64)> {
    vec![
        (
            "clustered 1, 1+1e-3, 1+2e-3, 2".into(),
            from_roots([1.0, 1.001, 1.002, 2.0]),
            1.0,
        ),
        (
            "clustered 1e-3 ± 1e-6".into(),
            from_roots([1e-3, 1e-3 + 1e-6, 1e-3 + 2e-6, 1.0]),
            1e-3,
        ),
        (
            "spread 1e-6, 1e-3, 1, 1e3".into(),
            from_roots([1e-6, 1e-3, 1.0, 1e3]),
            1e-6,
        ),
        (
            "spread 1e-9, 1e-5, 0.1, 50".into(),
            from_roots([1e-9, 1e-5, 0.1, 50.0]),
            1e-9,
        ),
        (
            "double 1 (−3, 1, 1, 2)".into(),
            from_roots([-3.0, 1.0, 1.0, 2.0]),
            1.0,
        ),
        (
            "triple 2 (0.5 first)".into(),
            from_roots([0.5, 2.0, 2.0, 2.0]),
            0.5,
        ),
        (
            "two complex + 1e-4, 3".into(),
            {
                // (x − 1e-4)(x − 3)(x² + 2x + 5)
                let q = [5.0, 2.0, 1.0];
                let p = [3e-4, -3.0001, 1.0];
                let mut c = [0.0; 5];
                for i in 0..3 {
                    for j in 0..3 {
                        c[i + j] += p[i] * q[j];
                    }
                }
                c
            },
            1e-4,
        ),
    ]
}

fn ns_per_call(m: RootMethod, cases: &[[f64; 5]]) -> f64 {
    let reps = 3;
    let mut best = f64::INFINITY;
    for _ in 0..reps {
        let t = Instant::now();
        let mut acc = 0.0;
        for c in cases {
            if let Some(x) = m.earliest_contact(black_box(c)) {
                acc += x;
            }
        }
        black_box(acc);
        best = best.min(t.elapsed().as_secs_f64() * 1e9 / cases.len() as f64);
    }
    best
}

/// The header row of a table with one column per root method.
fn print_method_header() {
    print!("| case |");
    for m in RootMethod::ALL {
        print!(" {} |", m.name());
    }
    println!();
    println!("|---|{}", "---|".repeat(RootMethod::ALL.len()));
}

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(100_000);
    let hard = hard_cases();
    let suite = suite_cases();
    let random: Vec<[f64; 5]> = random_parabola_sphere(n, 2024)
        .iter()
        .map(|case| case.quartic)
        .collect();
    println!("### Hard cases (earliest contact under the overlap-and-approach rule)\n");
    print_method_header();
    let mut worst_hard = [0.0f64; 5];
    let mut miss_hard = [0usize; 5];
    for (name, c, want) in &hard {
        print!("| {name} |");
        for (k, m) in RootMethod::ALL.iter().enumerate() {
            let got = m.earliest_contact(c);
            match (got, want) {
                (Some(g), Some(w)) => {
                    let e = ((g - w) / w).abs();
                    if e > 1e-2 {
                        miss_hard[k] += 1;
                        print!(" wrong ({g:.2e}) |");
                    } else {
                        worst_hard[k] = worst_hard[k].max(e);
                        print!(" {e:.1e} |");
                    }
                }
                (None, Some(_)) => {
                    miss_hard[k] += 1;
                    print!(" **miss** |");
                }
                _ => print!(" – |"),
            }
        }
        println!();
    }
    println!("\n### Quartic suite (smallest positive real root, relative error)\n");
    print_method_header();
    for (name, c, want) in &suite {
        print!("| {name} |");
        for m in RootMethod::ALL {
            let r = m.quartic_roots(c);
            match r.as_slice().iter().copied().find(|&x| x > 0.0) {
                Some(g) => print!(" {:.1e} |", ((g - want) / want).abs()),
                None => print!(" **miss** |"),
            }
        }
        println!();
    }
    // Random parabola–sphere cases.
    let mut worst = [0.0f64; 5];
    let mut misses = [0usize; 5];
    let mut false_hits = [0usize; 5];
    let mut contacts = 0;
    for c in &random {
        let reference = RootMethod::Isolate
            .earliest_contact(c)
            .map(|t| if t > 0.0 { polish(c, t) } else { t });
        if reference.is_some() {
            contacts += 1;
        }
        for (k, m) in RootMethod::ALL.iter().enumerate() {
            match (m.earliest_contact(c), reference) {
                (Some(g), Some(w)) => {
                    let e = if w == 0.0 {
                        g.abs()
                    } else {
                        ((g - w) / w).abs()
                    };
                    if e > 1e-3 {
                        misses[k] += 1;
                    } else {
                        worst[k] = worst[k].max(e);
                    }
                }
                (None, Some(_)) => misses[k] += 1,
                (Some(_), None) => false_hits[k] += 1,
                (None, None) => {}
            }
        }
    }
    println!("\n### Summary ({n} random parabola–sphere cases, {contacts} with a contact)\n");
    println!(
        "| method | ns / quartic (random set) | worst rel. error, hard cases | wrong/missed hard cases | worst rel. error, random | wrong/missed random | spurious random |"
    );
    println!("|---|---|---|---|---|---|---|");
    for (k, m) in RootMethod::ALL.iter().enumerate() {
        println!(
            "| {} | {:.0} | {:.1e} | {} / {} | {:.1e} | {} | {} |",
            m.name(),
            ns_per_call(*m, &random),
            worst_hard[k],
            miss_hard[k],
            hard.len(),
            worst[k],
            misses[k],
            false_hits[k]
        );
    }
}
