//! Cundall–Strack tangential spring with a Coulomb cap, thesis (3.39)–(3.40)
//! (Cundall & Strack 1979, Géotechnique 29:47), and its viscous variant (Silbert et al. 2001,
//! Phys. Rev. E 64:051302), the thesis's production choice (§3.5.3).

use tamis_core::{DVec3, check_non_negative, check_positive};

use crate::error::ContactError;
use crate::{Effective, SpringRotation, TangentialLaw};

/// Cundall–Strack law: a tangential spring φ = ∫ V^t dt (3.39), integrated from first touch,
/// with F_t = −k_t φ − ν_t V^t capped at μ F_n (3.40).
///
/// - `nu_t = 0` is (3.40) as printed; `nu_t > 0` is the viscous variant of Silbert et al.
///   (2001) used by the thesis, with k_t from (3.47) ([`crate::derive::tangential_stiffness`])
///   and ν_t from (3.44) with k_n → k_t ([`crate::derive::tangential_damping`]).
/// - The spring vector φ is the per-contact history. Each step it is first brought into the
///   current tangent plane — by default projected, then rescaled to keep its length
///   ([`SpringRotation::Rotate`]); LIGGGHTS only projects ([`SpringRotation::Project`]) — then
///   advanced by V^t dt.
/// - When |F_t| would exceed μ F_n the contact slides: F_t is scaled onto the Coulomb disc and
///   the spring is truncated to φ = −F_t/k_t (Silbert et al. 2001), so |k_t φ| ≤ μ F_n.
///
/// (3.40) writes the force along t = V^t/|V^t|; the vector spring above points along −φ
/// instead, which is what makes static friction possible (the thesis's ψ sign).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CundallStrack {
    /// Tangential stiffness k_t, N/m.
    pub k_t: f64,
    /// Tangential damping ν_t, N·s/m (0 for the plain law).
    pub nu_t: f64,
    /// Friction coefficient μ.
    pub mu: f64,
    /// How the spring follows the tangent plane (default: rotate, keeping its length).
    #[serde(default)]
    pub rotation: SpringRotation,
}

impl CundallStrack {
    /// The plain law (3.40): stiffness `k_t` (N/m, > 0), friction `mu` (≥ 0).
    ///
    /// # Errors
    /// [`ContactError`] naming the bad value.
    pub fn new(k_t: f64, mu: f64) -> Result<Self, ContactError> {
        Self::viscous(k_t, 0.0, mu)
    }

    /// The viscous variant (Silbert et al. 2001): stiffness `k_t` (N/m, > 0), damping `nu_t`
    /// (N·s/m, ≥ 0), friction `mu` (≥ 0).
    ///
    /// # Errors
    /// [`ContactError`] naming the bad value.
    pub fn viscous(k_t: f64, nu_t: f64, mu: f64) -> Result<Self, ContactError> {
        check_positive("Cundall-Strack tangential stiffness k_t (N/m)", k_t)?;
        check_non_negative("Cundall-Strack tangential damping nu_t (N s/m)", nu_t)?;
        check_non_negative("Cundall-Strack friction coefficient mu", mu)?;
        Ok(Self {
            k_t,
            nu_t,
            mu,
            rotation: SpringRotation::Rotate,
        })
    }
}

impl TangentialLaw for CundallStrack {
    /// The spring elongation φ, m, in the tangent plane.
    type History = DVec3;
    const HAS_HISTORY: bool = true;
    const NAME: &'static str = "cundall_strack";
    const NEEDS_ROTATION: bool = true;

    #[inline]
    fn force(
        &self,
        f_n: f64,
        v_t: DVec3,
        n: DVec3,
        dt: f64,
        _eff: &Effective,
        spring: &mut DVec3,
    ) -> DVec3 {
        let phi = match self.rotation {
            SpringRotation::Rotate => super::into_plane(*spring, n),
            SpringRotation::Project => *spring - spring.dot(n) * n,
        } + v_t * dt;
        let trial = -self.k_t * phi - self.nu_t * v_t;
        let cap = self.mu * f_n.abs();
        if trial.length_squared() > cap * cap {
            let f = super::cap_force(trial, cap);
            *spring = -f / self.k_t;
            f
        } else {
            *spring = phi;
            trial
        }
    }

    /// −φ: the elongation of j relative to i.
    fn swapped(spring: DVec3) -> DVec3 {
        -spring
    }

    /// ½ k_t |φ|², J (the viscous part ν_t V^t stores nothing).
    #[inline]
    fn elastic_energy(&self, spring: &DVec3) -> f64 {
        0.5 * self.k_t * spring.length_squared()
    }

    fn with_spring_rotation(mut self, rotation: SpringRotation) -> Self {
        self.rotation = rotation;
        self
    }
}
