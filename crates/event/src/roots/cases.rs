//! Reproducible quartics for testing and comparing the root methods: polynomials built from
//! known roots, and seeded random parabola–sphere contacts (3.13) of the percolation scene's
//! size. Shared by the unit tests, the `roots` bench and the `root_accuracy` example
//! (`docs/accuracy/event.md`), so they all measure the same cases.

use glam::DVec3;
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

use crate::predict::quartic_coefficients;

/// Contact distance R + r of the percolation scene (8 mm grain + 0.8 mm particle), m.
pub const PERCOLATION_SIGMA: f64 = 0.0088;

/// Ascending coefficients of the monic quartic `(x − r₀)(x − r₁)(x − r₂)(x − r₃)`.
pub fn from_roots(roots: [f64; 4]) -> [f64; 5] {
    let mut c = [1.0, 0.0, 0.0, 0.0, 0.0];
    for (deg, &ri) in roots.iter().enumerate() {
        let mut nc = [0.0; 5];
        for k in 0..=deg {
            nc[k + 1] += c[k];
            nc[k] -= ri * c[k];
        }
        c = nc;
    }
    c
}

/// A sphere in free flight under gravity relative to a fixed sphere, and its gap quartic.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParabolaSphere {
    /// Position relative to the fixed sphere's centre, m.
    pub r: DVec3,
    /// Velocity, m/s.
    pub v: DVec3,
    /// Ascending coefficients of the gap function (3.13) for gravity 9.81 m/s² along −z and
    /// contact distance [`PERCOLATION_SIGMA`].
    pub quartic: [f64; 5],
}

/// `n` random parabola–sphere cases from `seed`: positions uniform in the cube of half-side
/// 3σ around the fixed centre and outside contact, velocity components uniform in (−1, 1) m/s
/// (speeds up to ~1.7 m/s); every other case is aimed at the sphere, so about half collide.
/// The same `(n, seed)` gives the same cases, and a longer list starts with the shorter one.
pub fn random_parabola_sphere(n: usize, seed: u64) -> Vec<ParabolaSphere> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let sigma = PERCOLATION_SIGMA;
    let gravity = DVec3::new(0.0, 0.0, -9.81);
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        let r = DVec3::new(
            rng.random_range(-3.0..3.0),
            rng.random_range(-3.0..3.0),
            rng.random_range(-3.0..3.0),
        ) * sigma;
        if r.length() <= sigma {
            continue;
        }
        let mut v = DVec3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        if out.len() % 2 == 0 {
            v = -r.normalize() * v.length() + 0.3 * v;
        }
        out.push(ParabolaSphere {
            r,
            v,
            quartic: quartic_coefficients(r, v, gravity, sigma),
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::roots::poly::horner;

    #[test]
    fn from_roots_vanishes_at_its_roots() {
        let r = [-1.5, 0.25, 1.0, 2.5];
        let c = from_roots(r);
        assert_eq!(c[4], 1.0);
        for x in r {
            assert!(horner(&c, x).abs() < 1e-14, "{x}");
        }
        // Vieta: c₀ = r₀r₁r₂r₃, c₃ = −Σ rᵢ.
        assert_eq!(c[0], -1.5 * 0.25 * 1.0 * 2.5);
        assert_eq!(c[3], -(-1.5 + 0.25 + 1.0 + 2.5));
    }

    #[test]
    fn random_cases_are_seeded_outside_contact_and_about_half_collide() {
        let a = random_parabola_sphere(200, 7);
        assert_eq!(a, random_parabola_sphere(200, 7));
        assert_eq!(a[..50], random_parabola_sphere(50, 7)[..]);
        assert_ne!(a, random_parabola_sphere(200, 8));
        assert!(a.iter().all(|c| c.r.length() > PERCOLATION_SIGMA));
        let hits = a
            .iter()
            .filter(|c| {
                super::super::RootMethod::Isolate
                    .earliest_contact(&c.quartic)
                    .is_some()
            })
            .count();
        assert!((60..=160).contains(&hits), "{hits} of 200 collide");
    }
}
