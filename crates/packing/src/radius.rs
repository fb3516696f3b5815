//! Radius dispersion: how the diameter of each new sphere is drawn.
//!
//! The thesis (Lominé 2007 §3.3) uses a 20 % "dispersion", its JSTAT paper (Annex A, §5.1) 5 %,
//! and neither says what the percentage measures (see docs/thesis.md, "Size dispersion"). The
//! choice, recorded here and in `docs/packing.md`:
//!
//! - [`Distribution::Uniform`]: `d = D (1 + δ u)`, `u` uniform in `[-1, 1]`, so `δ` is the
//!   **relative half-width** of the diameter range (20 % means diameters in `[0.8 D, 1.2 D]`);
//! - [`Distribution::Gaussian`]: `d = D (1 + δ n)`, `n` standard normal truncated (by
//!   resampling) to `|n| ≤ 2`, so `δ` is the **relative standard deviation** before truncation.
//!
//! In both cases the mean diameter is exactly `D` (the distributions are symmetric).

use std::ops::Bound::{Excluded, Included};

use rand::RngExt;
use serde::{Deserialize, Serialize};

use crate::PackingError;

/// Shape of the diameter distribution (see the module docs for what `dispersion` means).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Distribution {
    /// Uniform in `[D(1-δ), D(1+δ)]`.
    #[default]
    Uniform,
    /// Normal with standard deviation `δ D`, truncated at two standard deviations.
    Gaussian,
}

/// Truncation of the Gaussian, in standard deviations.
const GAUSS_CUT: f64 = 2.0;

/// Draws diameters around a mean `D` with relative dispersion `δ`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiameterSampler {
    mean: f64,
    dispersion: f64,
    kind: Distribution,
}

impl DiameterSampler {
    /// A sampler with mean diameter `mean` (m) and relative dispersion `dispersion`.
    ///
    /// # Errors
    /// [`PackingError`] if `mean` is not finite and positive, or `dispersion` is not in
    /// `[0, 1)` (uniform) or `[0, 0.5)` (Gaussian, so the truncated diameter stays positive).
    pub fn new(mean: f64, dispersion: f64, kind: Distribution) -> Result<Self, PackingError> {
        tamis_core::check_positive("mean_diameter (m)", mean)?;
        // Open at the top: a uniform dispersion of 1, or a Gaussian one of 1/GAUSS_CUT, would
        // let the smallest diameter reach zero.
        let (what, limit) = match kind {
            Distribution::Uniform => ("dispersion (uniform distribution)", 1.0),
            Distribution::Gaussian => ("dispersion (Gaussian distribution)", 1.0 / GAUSS_CUT),
        };
        tamis_core::check_interval(what, dispersion, Included(0.0), Excluded(limit))?;
        Ok(Self {
            mean,
            dispersion,
            kind,
        })
    }

    /// Mean diameter, m.
    pub fn mean(&self) -> f64 {
        self.mean
    }

    /// Largest diameter this sampler can return, m.
    pub fn max(&self) -> f64 {
        match self.kind {
            Distribution::Uniform => self.mean * (1.0 + self.dispersion),
            Distribution::Gaussian => self.mean * (1.0 + GAUSS_CUT * self.dispersion),
        }
    }

    /// Smallest diameter this sampler can return, m.
    pub fn min(&self) -> f64 {
        match self.kind {
            Distribution::Uniform => self.mean * (1.0 - self.dispersion),
            Distribution::Gaussian => self.mean * (1.0 - GAUSS_CUT * self.dispersion),
        }
    }

    /// Draws one diameter, m.
    pub fn sample<R: rand::Rng + ?Sized>(&self, rng: &mut R) -> f64 {
        if self.dispersion == 0.0 {
            return self.mean;
        }
        let x = match self.kind {
            Distribution::Uniform => rng.random_range(-1.0..=1.0),
            Distribution::Gaussian => loop {
                // Box–Muller; resampling keeps the truncated law symmetric.
                let u1: f64 = 1.0 - rng.random::<f64>();
                let u2: f64 = rng.random::<f64>();
                let n = (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
                if n.abs() <= GAUSS_CUT {
                    break n;
                }
            },
        };
        self.mean * (1.0 + self.dispersion * x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_xoshiro::Xoshiro256PlusPlus;

    #[test]
    fn moments_match_the_definition() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
        let n = 200_000;
        for (kind, var) in [
            // Var of U[-1,1] is 1/3.
            (Distribution::Uniform, 1.0 / 3.0),
            // Truncated standard normal at ±2: 1 - 2·2·φ(2)/(2Φ(2)-1) = 0.7737.
            (Distribution::Gaussian, 0.773_741),
        ] {
            let s = DiameterSampler::new(2.0, 0.1, kind).unwrap();
            let xs: Vec<f64> = (0..n).map(|_| s.sample(&mut rng)).collect();
            let mean = xs.iter().sum::<f64>() / n as f64;
            let v = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
            assert!((mean - 2.0).abs() < 2e-3, "{kind:?} mean {mean}");
            let expect = var * (2.0 * 0.1f64).powi(2);
            assert!(
                (v / expect - 1.0).abs() < 0.02,
                "{kind:?} var {v} vs {expect}"
            );
            assert!(xs.iter().all(|&x| x >= s.min() && x <= s.max()));
        }
    }

    #[test]
    fn rejects_bad_dispersion() {
        for bad in [1.0, -0.1, f64::NAN] {
            let e = DiameterSampler::new(1.0, bad, Distribution::Uniform).unwrap_err();
            assert!(e.to_string().contains("dispersion"), "{e}");
        }
        assert!(DiameterSampler::new(1.0, 0.5, Distribution::Gaussian).is_err());
        assert!(DiameterSampler::new(0.0, 0.1, Distribution::Uniform).is_err());
    }
}
