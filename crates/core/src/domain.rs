//! The simulation box: an axis-aligned box, periodic per axis, with minimum-image helpers.
//!
//! Percolation scenes are periodic in x and y and bounded in z (the floor under the bed at
//! z = 0, Lominé 2007 §3.3). Bed–particle interactions use lateral periodic images; whether
//! particle–particle interactions are periodic is an engine option (not in the thesis's
//! event-driven method, §3.4.3).

use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::CoreError;

/// An axis-aligned box `[lo, hi)` with per-axis periodicity. Lengths in metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Domain {
    lo: DVec3,
    hi: DVec3,
    periodic: [bool; 3],
}

impl Domain {
    /// A box from `lo` to `hi` with the given periodic axes.
    ///
    /// # Errors
    /// [`CoreError`] if a bound is not finite or `hi <= lo` along an axis.
    pub fn new(lo: DVec3, hi: DVec3, periodic: [bool; 3]) -> Result<Self, CoreError> {
        crate::check_finite_vec("domain lo", lo)?;
        crate::check_finite_vec("domain hi", hi)?;
        for axis in 0..3 {
            if hi[axis] <= lo[axis] {
                return Err(CoreError::EmptyDomain {
                    axis,
                    lo: lo[axis],
                    hi: hi[axis],
                });
            }
        }
        Ok(Self { lo, hi, periodic })
    }

    /// The usual percolation box: `[0, lx) × [0, ly)` periodic, `z` in `[0, lz)` bounded.
    ///
    /// # Errors
    /// As [`Domain::new`].
    pub fn laterally_periodic(lx: f64, ly: f64, lz: f64) -> Result<Self, CoreError> {
        Self::new(DVec3::ZERO, DVec3::new(lx, ly, lz), [true, true, false])
    }

    /// Lower corner, m.
    pub fn lo(&self) -> DVec3 {
        self.lo
    }

    /// Upper corner, m.
    pub fn hi(&self) -> DVec3 {
        self.hi
    }

    /// Edge lengths, m.
    pub fn lengths(&self) -> DVec3 {
        self.hi - self.lo
    }

    /// Which axes are periodic.
    pub fn periodic(&self) -> [bool; 3] {
        self.periodic
    }

    /// Returns a copy with a different upper z bound (e.g. to make room above a bed).
    ///
    /// # Errors
    /// As [`Domain::new`].
    pub fn with_hi_z(&self, hi_z: f64) -> Result<Self, CoreError> {
        let mut hi = self.hi;
        hi.z = hi_z;
        Self::new(self.lo, hi, self.periodic)
    }

    /// Minimum-image form of a separation vector `d = a - b`: along periodic axes the
    /// component is folded into `[-L/2, L/2]`.
    #[inline]
    pub fn min_image(&self, mut d: DVec3) -> DVec3 {
        let l = self.lengths();
        for axis in 0..3 {
            if self.periodic[axis] {
                let la = l[axis];
                d[axis] -= la * (d[axis] / la).round();
            }
        }
        d
    }

    /// Minimum-image separation `a - b`.
    #[inline]
    pub fn delta(&self, a: DVec3, b: DVec3) -> DVec3 {
        self.min_image(a - b)
    }

    /// Squared minimum-image distance between `a` and `b`, m².
    #[inline]
    pub fn distance_squared(&self, a: DVec3, b: DVec3) -> f64 {
        self.delta(a, b).length_squared()
    }

    /// Folds `p` into the box along periodic axes (non-periodic components are unchanged).
    #[inline]
    pub fn wrap(&self, mut p: DVec3) -> DVec3 {
        let l = self.lengths();
        for axis in 0..3 {
            if self.periodic[axis] {
                let mut x = (p[axis] - self.lo[axis]).rem_euclid(l[axis]);
                // rem_euclid can return exactly L for tiny negative inputs.
                if x >= l[axis] {
                    x = 0.0;
                }
                p[axis] = self.lo[axis] + x;
            }
        }
        p
    }

    /// Whether `p` lies in the box along every non-periodic axis (periodic axes always pass).
    #[inline]
    pub fn contains(&self, p: DVec3) -> bool {
        (0..3).all(|a| self.periodic[a] || self.inside_axis(p, a))
    }

    /// First non-periodic axis along which `p` lies outside, if any.
    pub fn outside_axis(&self, p: DVec3) -> Option<usize> {
        (0..3).find(|&a| !self.periodic[a] && !self.inside_axis(p, a))
    }

    #[inline]
    fn inside_axis(&self, p: DVec3, a: usize) -> bool {
        p[a] >= self.lo[a] && p[a] < self.hi[a]
    }

    /// Volume of the box, m³.
    pub fn volume(&self) -> f64 {
        let l = self.lengths();
        l.x * l.y * l.z
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn rejects_empty_and_nan() {
        assert!(Domain::new(DVec3::ZERO, DVec3::new(1.0, 0.0, 1.0), [false; 3]).is_err());
        assert!(Domain::new(DVec3::ZERO, DVec3::new(f64::NAN, 1.0, 1.0), [false; 3]).is_err());
        let e = Domain::laterally_periodic(1.0, -1.0, 1.0).unwrap_err();
        assert!(e.to_string().contains("hi[1]"), "{e}");
    }

    #[test]
    fn min_image_folds_periodic_axes_only() {
        let d = Domain::laterally_periodic(1.0, 2.0, 3.0).unwrap();
        let m = d.min_image(DVec3::new(0.9, -1.5, 2.5));
        assert!((m.x + 0.1).abs() < 1e-15);
        assert!((m.y - 0.5).abs() < 1e-15);
        assert_eq!(m.z, 2.5);
    }

    proptest! {
        #[test]
        fn min_image_is_shortest(ax in -5.0..5.0f64, ay in -5.0..5.0f64, bx in -5.0..5.0f64, by in -5.0..5.0f64) {
            let d = Domain::laterally_periodic(1.3, 0.7, 1.0).unwrap();
            let a = DVec3::new(ax, ay, 0.2);
            let b = DVec3::new(bx, by, 0.4);
            let m = d.delta(a, b);
            prop_assert!(m.x.abs() <= 0.65 + 1e-12 && m.y.abs() <= 0.35 + 1e-12);
            // Brute force over images.
            let mut best = f64::INFINITY;
            for i in -10..=10 { for j in -20..=20 {
                let img = a - b + DVec3::new(i as f64 * 1.3, j as f64 * 0.7, 0.0);
                best = best.min(img.length_squared());
            }}
            prop_assert!((m.length_squared() - best).abs() < 1e-9);
        }

        #[test]
        fn wrap_lands_inside(x in -100.0..100.0f64, y in -100.0..100.0f64) {
            let d = Domain::laterally_periodic(1.3, 0.7, 1.0).unwrap();
            let p = d.wrap(DVec3::new(x, y, 0.5));
            prop_assert!(p.x >= 0.0 && p.x < 1.3 && p.y >= 0.0 && p.y < 0.7);
            prop_assert!(d.delta(p, DVec3::new(x, y, 0.5)).length() < 1e-9);
        }
    }
}
