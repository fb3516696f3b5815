//! Haff–Werner viscous friction capped by Coulomb, thesis (3.37)–(3.38)
//! (Haff & Werner 1986, Powder Technol. 48:239).

use tamis_core::{DVec3, check_non_negative};

use crate::error::ContactError;

/// Haff–Werner law F_t = −min(ν_t |V^t|, μ F_n) t (3.38), the viscous law F_t = −ν_t V^t
/// (3.37) capped by Coulomb: a regularised Coulomb law (Fig. 3.14b) with no static friction
/// and no history. ν_t (N·s/m) has no measurable counterpart and must be fitted.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct HaffWerner {
    /// Tangential viscosity ν_t, N·s/m.
    pub nu_t: f64,
    /// Friction coefficient μ.
    pub mu: f64,
}

impl HaffWerner {
    /// A law with viscosity `nu_t` (N·s/m, ≥ 0) and friction coefficient `mu` (≥ 0).
    ///
    /// # Errors
    /// [`ContactError`] naming the bad value.
    pub fn new(nu_t: f64, mu: f64) -> Result<Self, ContactError> {
        check_non_negative("Haff-Werner tangential viscosity nu_t (N s/m)", nu_t)?;
        check_non_negative("Haff-Werner friction coefficient mu", mu)?;
        Ok(Self { nu_t, mu })
    }

    /// F_t on i for normal force `f_n` (N) and tangential velocity `v_t` (m/s).
    #[inline]
    fn slip_force(&self, f_n: f64, v_t: DVec3) -> DVec3 {
        super::cap_force(-self.nu_t * v_t, self.mu * f_n.abs())
    }
}

history_free_law!(HaffWerner, "haff_werner");
