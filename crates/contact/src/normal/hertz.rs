//! Elastic Hertz normal law, thesis (3.21) (Hertz 1882; Landau & Lifshitz 1967).

use tamis_core::check_positive;

use crate::derive;
use crate::error::ContactError;
use crate::{Effective, NormalLaw};

/// Hertz normal law F_n = k_n √R_eff δ^{3/2} (3.21), with
/// k_n = (4/3) ((1 − ν_i²)/E_i + (1 − ν_j²)/E_j)⁻¹ in Pa ([`derive::hertz_stiffness`]).
/// Conservative: no dissipation, no history.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Hertz {
    /// Hertz stiffness k_n = (4/3) E*, Pa.
    pub k_n: f64,
}

impl Hertz {
    /// A law with stiffness `k_n` (Pa, > 0).
    ///
    /// # Errors
    /// [`ContactError`] if `k_n` is not positive.
    pub fn new(k_n: f64) -> Result<Self, ContactError> {
        check_positive("Hertz stiffness k_n (Pa)", k_n)?;
        Ok(Self { k_n })
    }

    /// A law for two materials (Young's moduli in Pa, Poisson ratios in (−1, 0.5)).
    ///
    /// # Errors
    /// [`ContactError`] for a non-positive modulus or a Poisson ratio out of range.
    pub fn from_materials(e_i: f64, nu_i: f64, e_j: f64, nu_j: f64) -> Result<Self, ContactError> {
        Self::new(derive::hertz_stiffness(e_i, nu_i, e_j, nu_j)?)
    }
}

impl NormalLaw for Hertz {
    type History = ();
    const HAS_HISTORY: bool = false;
    const NAME: &'static str = "hertz";

    #[inline]
    fn force(&self, overlap: f64, _rate: f64, eff: &Effective, _h: &mut ()) -> f64 {
        self.k_n * (eff.radius * overlap).sqrt() * overlap
    }

    /// (2/5) k_n √R_eff δ^{5/2}, J.
    #[inline]
    fn elastic_energy(&self, overlap: f64, eff: &Effective, _h: &()) -> f64 {
        0.4 * self.k_n * (eff.radius * overlap).sqrt() * overlap * overlap
    }

    /// Hertz collision time [`derive::hertz_contact_time`]; infinite for a zero impact speed.
    fn contact_time(&self, eff: &Effective, impact_speed: f64) -> f64 {
        derive::hertz_contact_time(self.k_n, eff.mass, eff.radius, impact_speed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn force_is_derivative_of_energy() {
        let h = Hertz::new(1e10).unwrap();
        let eff = Effective::sphere_sphere(1e-5, 2e-5, 1e-3, 2e-3);
        let d = 1e-6;
        let eps = 1e-12;
        let de = (h.elastic_energy(d + eps, &eff, &()) - h.elastic_energy(d - eps, &eff, &()))
            / (2.0 * eps);
        let f = h.force(d, 0.0, &eff, &mut ());
        assert!((de - f).abs() < 1e-6 * f, "{de} {f}");
    }
}
