//! Coulomb sliding friction, thesis (3.36) (Coulomb 1781).

use tamis_core::{DVec3, check_non_negative, check_positive};

use crate::error::ContactError;

/// Coulomb friction F_t = −μ F_n t (3.36), t = V^t/|V^t| (3.19).
///
/// (3.36) is indeterminate at V^t = 0 (see docs/thesis.md, "Coulomb at V^t = 0"); it is
/// regularised by a linear ramp below the slip speed
/// `v_reg` (m/s): F_t = −μ F_n V^t / max(|V^t|, v_reg). The ramp keeps |F_t| ≤ μ F_n, gives
/// F_t = 0 at V^t = 0 and removes the sign chatter of the bare law; pick `v_reg` well below
/// the slip speeds of interest (e.g. 1e-6 m/s). No static friction, no history.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Coulomb {
    /// Friction coefficient μ ≥ 0.
    pub mu: f64,
    /// Regularisation speed v_reg > 0, m/s.
    pub v_reg: f64,
}

impl Coulomb {
    /// A law with friction coefficient `mu` (≥ 0) and regularisation speed `v_reg` (m/s, > 0).
    ///
    /// # Errors
    /// [`ContactError`] naming the bad value.
    pub fn new(mu: f64, v_reg: f64) -> Result<Self, ContactError> {
        check_non_negative("Coulomb friction coefficient mu", mu)?;
        check_positive("Coulomb regularisation speed v_reg (m/s)", v_reg)?;
        Ok(Self { mu, v_reg })
    }

    /// F_t on i for normal force `f_n` (N) and tangential velocity `v_t` (m/s).
    #[inline]
    fn slip_force(&self, f_n: f64, v_t: DVec3) -> DVec3 {
        let speed = v_t.length().max(self.v_reg);
        v_t * (-self.mu * f_n.abs() / speed)
    }
}

history_free_law!(Coulomb, "coulomb");
