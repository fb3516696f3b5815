//! Viscoelastic Hertz normal law, thesis (3.22) (Brilliantov, Spahn, Hertzsch & Pöschel 1996).

use tamis_core::{check_non_negative, check_positive};

use crate::error::ContactError;
use crate::{Effective, Hertz, NormalLaw};

/// Viscoelastic Hertz law for spheres of one material (3.22):
/// F_n = k_n √R_eff (δ^{3/2} + ζ √δ dδ/dt), with k_n = 2E/(3(1 − ν²)) (Pa; equal to the Hertz
/// k_n of (3.21) for identical materials) and the dissipative constant ζ (s; Brilliantov's A).
///
/// The restitution depends on the impact speed: it rises towards 1 as the speed falls
/// (1 − e ∝ v^{1/5}). With `NO_ATTRACTION = true` (the default) the force is clamped at 0 as
/// in (3.33), so the contact ends where the force vanishes; `false` keeps (3.22) as printed.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ViscoelasticHertz<const NO_ATTRACTION: bool = true> {
    /// Elastic stiffness k_n, Pa.
    pub k_n: f64,
    /// Dissipative constant ζ, s.
    pub zeta: f64,
}

impl<const NO_ATTRACTION: bool> ViscoelasticHertz<NO_ATTRACTION> {
    /// A law with stiffness `k_n` (Pa, > 0) and dissipative constant `zeta` (s, ≥ 0).
    ///
    /// # Errors
    /// [`ContactError`] naming the bad value.
    pub fn new(k_n: f64, zeta: f64) -> Result<Self, ContactError> {
        check_positive("viscoelastic Hertz stiffness k_n (Pa)", k_n)?;
        check_non_negative("viscoelastic Hertz dissipative constant zeta (s)", zeta)?;
        Ok(Self { k_n, zeta })
    }

    /// The elastic part alone, (3.21) with the same k_n.
    #[inline]
    fn elastic(&self) -> Hertz {
        Hertz { k_n: self.k_n }
    }
}

impl<const NO_ATTRACTION: bool> NormalLaw for ViscoelasticHertz<NO_ATTRACTION> {
    type History = ();
    const HAS_HISTORY: bool = false;
    const NAME: &'static str = if NO_ATTRACTION {
        "viscoelastic_hertz"
    } else {
        "viscoelastic_hertz_as_printed"
    };

    #[inline]
    fn force(&self, overlap: f64, overlap_rate: f64, eff: &Effective, _h: &mut ()) -> f64 {
        let s = (eff.radius * overlap).sqrt();
        let f = self.k_n * s * (overlap + self.zeta * overlap_rate);
        if NO_ATTRACTION { f.max(0.0) } else { f }
    }

    /// Elastic part only: the [`Hertz`] energy (2/5) k_n √R_eff δ^{5/2}, J.
    #[inline]
    fn elastic_energy(&self, overlap: f64, eff: &Effective, h: &()) -> f64 {
        self.elastic().elastic_energy(overlap, eff, h)
    }

    /// The elastic Hertz time [`crate::derive::hertz_contact_time`] (an upper bound with damping).
    fn contact_time(&self, eff: &Effective, impact_speed: f64) -> f64 {
        self.elastic().contact_time(eff, impact_speed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reduces_to_hertz_without_rate_and_clamps() {
        let eff = Effective::sphere_plane(1e-5, 1e-3);
        let v = ViscoelasticHertz::<true>::new(1e10, 1e-6).unwrap();
        let h = crate::Hertz::new(1e10).unwrap();
        assert_eq!(
            v.force(1e-6, 0.0, &eff, &mut ()),
            h.force(1e-6, 0.0, &eff, &mut ())
        );
        assert_eq!(v.force(1e-6, -10.0, &eff, &mut ()), 0.0);
        let p = ViscoelasticHertz::<false>::new(1e10, 1e-6).unwrap();
        assert!(p.force(1e-6, -10.0, &eff, &mut ()) < 0.0);
    }
}
