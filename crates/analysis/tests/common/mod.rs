//! Set-up shared by the integration tests: point clouds for the mixing index and synthetic
//! elution curves at the bed depth of the thesis scenes.
#![allow(dead_code)]

use rand::{RngExt, SeedableRng};
use rand_distr::{Distribution, Normal};
use rand_xoshiro::Xoshiro256PlusPlus;
use tamis_analysis::AnalysisError;
use tamis_analysis::elution::{ElutionFit, ElutionFitOptions, ElutionLaw, LawParams, fit_elution};
use tamis_analysis::mixing::Species;

/// Depth of the synthetic curves: bed height H = 10 D at D = 16 mm, m.
pub const X: f64 = 0.16;

/// `n` points uniform in the disc of radius `r` centred at `(cx, 0)`.
pub fn disc(rng: &mut Xoshiro256PlusPlus, n: usize, r: f64, cx: f64) -> (Vec<f64>, Vec<f64>) {
    (0..n)
        .map(|_| {
            loop {
                let (x, y) = (rng.random_range(-r..r), rng.random_range(-r..r));
                if x * x + y * y <= r * r {
                    break (cx + x, y);
                }
            }
        })
        .unzip()
}

/// The positions of two species drawn from one generator: first `a`, then `b`.
pub struct TwoDiscs {
    /// Species A, `(x, y)`, m.
    pub a: (Vec<f64>, Vec<f64>),
    /// Species B, `(x, y)`, m.
    pub b: (Vec<f64>, Vec<f64>),
}

impl TwoDiscs {
    /// `na` points of A in the disc of radius `r` centred at `(ca, 0)`, then `nb` points of B
    /// in the disc centred at `(cb, 0)` (see [`disc`]).
    pub fn new(
        rng: &mut Xoshiro256PlusPlus,
        r: f64,
        (na, ca): (usize, f64),
        (nb, cb): (usize, f64),
    ) -> Self {
        let a = disc(rng, na, r, ca);
        let b = disc(rng, nb, r, cb);
        Self { a, b }
    }

    /// The two species with particle masses `ma` and `mb`.
    pub fn species(&self, ma: f64, mb: f64) -> (Species<'_>, Species<'_>) {
        (
            Species::new(&self.a.0, &self.a.1, ma),
            Species::new(&self.b.0, &self.b.1, mb),
        )
    }
}

/// Relative difference |a − b| / |b|.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// The exact cumulative curve of `law` at depth [`X`] at times `t`.
pub fn exact_curve(law: ElutionLaw, p: &LawParams, t: &[f64]) -> Vec<f64> {
    t.iter().map(|&t| law.cumulative(X, p, t)).collect()
}

/// The cumulative curve of `law` at depth [`X`] plus Gaussian noise of standard deviation
/// 0.01, drawn in order of `t` from a generator seeded with `seed`.
pub fn noisy_curve(law: ElutionLaw, p: &LawParams, t: &[f64], seed: u64) -> Vec<f64> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let noise = Normal::new(0.0, 0.01).unwrap();
    t.iter()
        .map(|&t| law.cumulative(X, p, t) + noise.sample(&mut rng))
        .collect()
}

/// Fits `law` to `(t, c)` at depth [`X`] with the default options.
pub fn fit_default(law: ElutionLaw, t: &[f64], c: &[f64]) -> Result<ElutionFit, AnalysisError> {
    fit_elution(law, X, t, c, &ElutionFitOptions::default())
}
