//! Real roots of the contact polynomials: the quadratic (3.12) for moving pairs and the
//! quartic (3.13) for a moving sphere against a fixed one.
//!
//! [`RootMethod::Isolate`] (the default) isolates roots between turning points and converges
//! with safeguarded Newton/bisection; the closed forms — [Ferrari](ferrari), [Descartes](descartes),
//! [Neumark](neumark) and a [refined factorisation](factored) after Orellana & De Michele's
//! Algorithm 1010 — are selectable so accuracy and cost can be compared
//! (`docs/accuracy/event.md`). Whatever the method, contact times go through the same
//! overlap-and-approach rule ([`earliest_approach`]). [`cases`] builds the quartics the tests,
//! the `roots` bench and the `root_accuracy` example share.

pub mod cases;
pub mod cubic;
mod depressed;
pub mod descartes;
pub mod factored;
pub mod ferrari;
pub mod isolate;
pub mod neumark;
pub mod poly;
pub mod quadratic;

pub use isolate::{
    bracket_root, earliest_approach, earliest_approach_within, quartic_real_roots, real_roots_in,
};
pub use quadratic::quadratic_roots;

use serde::{Deserialize, Serialize};

use poly::horner;

/// Up to four real roots, ascending.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RootSet {
    roots: [f64; 4],
    len: usize,
}

impl RootSet {
    /// Appends a root (ignored if non-finite or already four).
    pub fn push(&mut self, x: f64) {
        if x.is_finite() && self.len < 4 {
            self.roots[self.len] = x;
            self.len += 1;
        }
    }

    /// Sorts ascending.
    pub fn sort(&mut self) {
        self.roots[..self.len].sort_by(f64::total_cmp);
    }

    /// The roots, ascending.
    pub fn as_slice(&self) -> &[f64] {
        &self.roots[..self.len]
    }
}

/// How the quartic (3.13) is solved.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum RootMethod {
    /// Root isolation between turning points + safeguarded Newton/bisection (default; never
    /// changes variables, so small roots keep their relative accuracy; see docs/thesis.md,
    /// "Quartic roots").
    #[default]
    Isolate,
    /// Ferrari's resolvent-cubic closed form.
    Ferrari,
    /// Descartes' factorisation.
    Descartes,
    /// Neumark's factorisation.
    Neumark,
    /// Refined factorisation + Newton polishing (after Orellana & De Michele 2020, Alg. 1010).
    Factored,
}

impl RootMethod {
    /// Every method, default first.
    pub const ALL: [RootMethod; 5] = [
        RootMethod::Isolate,
        RootMethod::Ferrari,
        RootMethod::Descartes,
        RootMethod::Neumark,
        RootMethod::Factored,
    ];

    /// Short name used in tables and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            RootMethod::Isolate => "isolate",
            RootMethod::Ferrari => "ferrari",
            RootMethod::Descartes => "descartes",
            RootMethod::Neumark => "neumark",
            RootMethod::Factored => "factored",
        }
    }

    /// All real roots of the quartic with ascending coefficients `c` (`c[4] ≠ 0`).
    pub fn quartic_roots(self, c: &[f64; 5]) -> RootSet {
        let l = c[4];
        let (a, b, cc, d) = (c[3] / l, c[2] / l, c[1] / l, c[0] / l);
        match self {
            RootMethod::Isolate => {
                let (r, n) = quartic_real_roots(c);
                let mut s = RootSet::default();
                for &x in &r[..n] {
                    s.push(x);
                }
                s
            }
            RootMethod::Ferrari => ferrari::ferrari(a, b, cc, d),
            RootMethod::Descartes => descartes::descartes(a, b, cc, d),
            RootMethod::Neumark => neumark::neumark(a, b, cc, d),
            RootMethod::Factored => factored::factored(a, b, cc, d),
        }
    }

    /// Earliest contact time `τ ≥ 0` of the quartic gap function `c` under the
    /// overlap-and-approach rule. The closed forms apply the rule to their root list: touching
    /// and approaching at 0 → 0; otherwise the first root `τ > 0` where `f' < 0`.
    pub fn earliest_contact(self, c: &[f64; 5]) -> Option<f64> {
        self.earliest_contact_within(c, f64::INFINITY)
    }

    /// [`earliest_contact`](Self::earliest_contact) restricted to `τ ≤ horizon`: the default
    /// method stops isolating there, which saves work when the engine knows it will re-predict
    /// (at the particle's next cell crossing) before the horizon.
    pub fn earliest_contact_within(self, c: &[f64; 5], horizon: f64) -> Option<f64> {
        match self {
            RootMethod::Isolate => earliest_approach_within(c, horizon),
            _ => earliest_from_roots(c, self.quartic_roots(c).as_slice())
                .filter(|&t| t <= horizon * (1.0 + 1e-9)),
        }
    }
}

/// The overlap-and-approach rule applied to a list of candidate roots (closed-form methods).
pub fn earliest_from_roots(c: &[f64; 5], roots: &[f64]) -> Option<f64> {
    let d = [c[1], 2.0 * c[2], 3.0 * c[3], 4.0 * c[4]];
    if horner(c, 0.0) <= 0.0 && c[1] < 0.0 {
        return Some(0.0);
    }
    roots
        .iter()
        .copied()
        .find(|&t| t > 0.0 && horner(&d, t) < 0.0)
}

#[cfg(test)]
mod tests {
    use super::cases::from_roots;
    use super::*;

    #[test]
    fn every_method_solves_a_well_conditioned_quartic() {
        let want = [-1.5, 0.25, 1.0, 2.5];
        let c = from_roots(want);
        for m in RootMethod::ALL {
            let r = m.quartic_roots(&c);
            assert_eq!(r.as_slice().len(), 4, "{m:?} {r:?}");
            for (g, w) in r.as_slice().iter().zip(want) {
                assert!((g - w).abs() < 1e-9, "{m:?} {r:?}");
            }
        }
    }

    #[test]
    fn every_method_handles_two_real_roots() {
        // (x − 1)(x − 3)(x² + 1)
        let c = [3.0, -4.0, 4.0, -4.0, 1.0];
        for m in RootMethod::ALL {
            let r = m.quartic_roots(&c);
            assert_eq!(r.as_slice().len(), 2, "{m:?} {r:?}");
            assert!((r.as_slice()[0] - 1.0).abs() < 1e-9, "{m:?} {r:?}");
            assert!((r.as_slice()[1] - 3.0).abs() < 1e-9, "{m:?} {r:?}");
        }
    }

    #[test]
    fn biquadratic_and_no_real_roots() {
        // (x² − 4)(x² − 1)
        let c = [4.0, 0.0, -5.0, 0.0, 1.0];
        for m in RootMethod::ALL {
            let r = m.quartic_roots(&c);
            assert_eq!(r.as_slice().len(), 4, "{m:?} {r:?}");
            assert!((r.as_slice()[0] + 2.0).abs() < 1e-9, "{m:?} {r:?}");
        }
        // (x² + 1)(x² + 4)
        let c = [4.0, 0.0, 5.0, 0.0, 1.0];
        for m in RootMethod::ALL {
            assert!(m.quartic_roots(&c).as_slice().is_empty(), "{m:?}");
        }
    }
}
