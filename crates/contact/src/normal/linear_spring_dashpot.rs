//! Linear spring–dashpot (LSD) normal law, thesis (3.25)–(3.33): the production law of the
//! thesis (Cundall & Strack 1979; Walton 1982; Pöschel & Herrmann 1995).

use tamis_core::{check_non_negative, check_positive};

use crate::derive;
use crate::error::ContactError;
use crate::{Effective, NormalLaw};

/// Linear spring–dashpot normal law F_n = k_n δ + ν_n dδ/dt (3.27).
///
/// - `NO_ATTRACTION = false` ([`Lsd`]): the law as printed (3.27); during unloading the force
///   can become attractive while the spheres still overlap.
/// - `NO_ATTRACTION = true` ([`LsdNoAttraction`]): the fix (3.33),
///   F_n = max{0, k_n δ + ν_n dδ/dt}; the force is never attractive, the contact ends where the
///   force vanishes, and the restitution is Schwager & Pöschel's (2007)
///   ([`derive::lsd_no_attraction_restitution`]) rather than (3.32).
///
/// Units: `k_n` in N/m, `nu_n` in N·s/m. The damping is stored per pair class (thesis
/// §3.5.3, computed for the class's m_ij by [`derive::lsd_damping`]); the kernel does not read
/// `eff`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LinearSpringDashpot<const NO_ATTRACTION: bool> {
    /// Normal stiffness k_n, N/m (thesis: k_npg = 2e5, k_npp = 5e5).
    pub k_n: f64,
    /// Normal damping ν_n, N·s/m (3.26).
    pub nu_n: f64,
}

/// The LSD law as printed, (3.27).
pub type Lsd = LinearSpringDashpot<false>;
/// The LSD law with the max(0, ·) fix, (3.33).
pub type LsdNoAttraction = LinearSpringDashpot<true>;

impl<const NO_ATTRACTION: bool> LinearSpringDashpot<NO_ATTRACTION> {
    /// A law from its stiffness `k_n` (N/m, > 0) and damping `nu_n` (N·s/m, ≥ 0).
    ///
    /// # Errors
    /// [`ContactError`] naming a non-positive stiffness or a negative damping.
    pub fn new(k_n: f64, nu_n: f64) -> Result<Self, ContactError> {
        check_positive("LSD normal stiffness k_n (N/m)", k_n)?;
        check_non_negative("LSD normal damping nu_n (N s/m)", nu_n)?;
        Ok(Self { k_n, nu_n })
    }

    /// A law reaching restitution `e_n` ∈ (0, 1] for a pair of effective mass `m_ij` (kg) with
    /// stiffness `k_n` (N/m), the damping chosen by `target`:
    ///
    /// - for [`Lsd`], (3.44) (sign-corrected) is exact whatever `target`;
    /// - for [`LsdNoAttraction`], [`derive::Targeting::Thesis`] uses (3.44) too (as the thesis
    ///   did, so the realised restitution is higher, e.g. 0.55 for 0.5), while
    ///   [`derive::Targeting::Exact`] inverts Schwager & Pöschel's closed form so the realised
    ///   restitution is `e_n`.
    ///
    /// # Errors
    /// [`ContactError`] for e_n outside (0, 1] or a non-positive stiffness or mass.
    pub fn from_restitution(
        e_n: f64,
        k_n: f64,
        m_ij: f64,
        target: derive::Targeting,
    ) -> Result<Self, ContactError> {
        let nu_n = if NO_ATTRACTION && target == derive::Targeting::Exact {
            derive::lsd_no_attraction_damping(e_n, k_n, m_ij)?
        } else {
            derive::lsd_damping(e_n, k_n, m_ij)?
        };
        Self::new(k_n, nu_n)
    }
}

impl<const NO_ATTRACTION: bool> NormalLaw for LinearSpringDashpot<NO_ATTRACTION> {
    type History = ();
    const HAS_HISTORY: bool = false;
    const NAME: &'static str = if NO_ATTRACTION {
        "lsd_no_attraction"
    } else {
        "lsd"
    };

    #[inline]
    fn force(&self, overlap: f64, overlap_rate: f64, _eff: &Effective, _h: &mut ()) -> f64 {
        let f = self.k_n * overlap + self.nu_n * overlap_rate;
        if NO_ATTRACTION { f.max(0.0) } else { f }
    }

    #[inline]
    fn elastic_energy(&self, overlap: f64, _eff: &Effective, _h: &()) -> f64 {
        0.5 * self.k_n * overlap * overlap
    }

    /// (3.30) for the law as printed; for the max(0, ·) variant the shorter duration until the
    /// force vanishes ([`derive::lsd_no_attraction_contact_time`]).
    fn contact_time(&self, eff: &Effective, _impact_speed: f64) -> f64 {
        if NO_ATTRACTION {
            derive::lsd_no_attraction_contact_time(self.k_n, self.nu_n, eff.mass)
        } else {
            derive::lsd_contact_time_from_damping(self.k_n, self.nu_n, eff.mass)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn printed_law_can_attract_fixed_law_cannot() {
        let eff = Effective::sphere_plane(1e-3, 1e-3);
        let a = Lsd::new(1e5, 1.0).unwrap();
        let b = LsdNoAttraction::new(1e5, 1.0).unwrap();
        // δ = 1e-6 m, dδ/dt = −1 m/s: k δ = 0.1 N, ν δ' = −1 N.
        assert!((a.force(1e-6, -1.0, &eff, &mut ()) + 0.9).abs() < 1e-12);
        assert_eq!(b.force(1e-6, -1.0, &eff, &mut ()), 0.0);
        assert!((b.force(1e-6, 1.0, &eff, &mut ()) - 1.1).abs() < 1e-12);
    }

    #[test]
    fn validation() {
        assert!(Lsd::new(-1.0, 0.0).unwrap_err().to_string().contains("-1"));
        assert!(Lsd::new(1.0, -0.5).is_err());
        assert!(Lsd::new(f64::NAN, 0.5).is_err());
    }
}
