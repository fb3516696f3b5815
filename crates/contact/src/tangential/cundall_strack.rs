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

#[cfg(test)]
mod tests {
    use super::*;

    /// Seen from j (normal, tangential velocity and spring all reversed), the force on j is
    /// the reaction of the force on i, and the springs stay each other's reverse; the
    /// unreversed spring would give another force, so the check can fail.
    #[test]
    fn the_swapped_spring_gives_the_reaction() {
        let law = CundallStrack::new(5e4, 0.3).unwrap();
        let eff = Effective::sphere_sphere(1e-5, 1e-5, 1e-3, 1e-3);
        let n = DVec3::new(0.0, 0.6, 0.8);
        let v_t = DVec3::new(0.2, 0.16, -0.12);
        for phi0 in [
            DVec3::new(1e-6, -2e-7, 1.5e-7),
            DVec3::new(-4e-5, 1e-5, 0.0),
        ] {
            let (mut a, mut b) = (phi0, CundallStrack::swapped(phi0));
            let f_i = law.force(2.0, v_t, n, 1e-6, &eff, &mut a);
            let f_j = law.force(2.0, -v_t, -n, 1e-6, &eff, &mut b);
            assert!(
                (f_i + f_j).length() <= 1e-12 * f_i.length(),
                "{f_i} vs {f_j}"
            );
            assert!((a + b).length() <= 1e-12 * a.length());
            let mut c = phi0;
            let wrong = law.force(2.0, -v_t, -n, 1e-6, &eff, &mut c);
            assert!((f_i + wrong).length() > 1e-3 * f_i.length());
        }
    }
}
