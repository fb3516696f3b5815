//! Walton–Braun tangential law of Mindlin–Deresiewicz type, thesis (3.41)–(3.42)
//! (Walton & Braun 1986, J. Rheol. 30:949; Mindlin & Deresiewicz 1953).

use tamis_core::{DVec3, check_non_negative, check_positive};

use crate::error::ContactError;
use crate::{Effective, TangentialLaw};

/// Walton–Braun incremental tangential law: F_t(t) = F_t(t − dt) + κ_t Δφ (3.41), with the
/// stiffness softening towards full sliding (3.42):
///
/// - while |F_t| increases: κ_t = k_t⁰ (1 − (F − F*)/(μ F_n − F*))^γ,
/// - while it decreases:    κ_t = k_t⁰ (1 − (F* − F)/(μ F_n + F*))^γ,
///
/// where F* is the force at the last reversal of slip (0 initially) and γ = 1/3 (Mindlin).
/// The force reaches μ F_n after a finite slip and stays there (gross sliding); it assumes F_n
/// changes little over a step, and is clamped to |F| ≤ μ F_n when F_n drops.
///
/// The thesis writes the law for a scalar force. It is applied here along the slip axis of the
/// contact (the direction of the first slip, kept in the current tangent plane each step):
/// slip along the axis follows (3.41)–(3.42) exactly, with reversals and F*; slip across the
/// axis loads with the initial stiffness k_t⁰ and turns the axis towards it (so gross sliding
/// in a new direction ends up opposing the new slip), the Coulomb cap bounding the whole
/// vector. The law is therefore exact for impacts whose tangential motion stays in one plane
/// (all the Chung & Ooi 2011 cases) and a reasonable generalisation otherwise (derived here,
/// not in the thesis; see docs/thesis.md, "Walton–Braun tangential in 3D"). When the load
/// returns to zero the axis is re-aimed along the slip.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WaltonBraunTangential {
    /// Initial tangential stiffness k_t⁰, N/m.
    pub k_t0: f64,
    /// Friction coefficient μ.
    pub mu: f64,
    /// Exponent γ (1/3 for Mindlin).
    pub gamma: f64,
}

/// Per-contact state of [`WaltonBraunTangential`].
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WaltonBraunTangentialHistory {
    /// Unit slip axis in the tangent plane (zero before the first slip).
    pub axis: DVec3,
    /// Signed tangential load along `axis`, N (the force on i is −load·axis).
    pub load: f64,
    /// Load at the last slip reversal F*, N.
    pub load_at_reversal: f64,
    /// Sign of the last slip increment (+1, −1; 0 before the first slip).
    pub direction: f64,
}

impl WaltonBraunTangential {
    /// Mindlin exponent γ = 1/3.
    pub const MINDLIN_GAMMA: f64 = 1.0 / 3.0;

    /// A law with initial stiffness `k_t0` (N/m, > 0), friction `mu` (≥ 0) and γ = 1/3.
    ///
    /// # Errors
    /// [`ContactError`] naming the bad value.
    pub fn new(k_t0: f64, mu: f64) -> Result<Self, ContactError> {
        Self::with_gamma(k_t0, mu, Self::MINDLIN_GAMMA)
    }

    /// A law with exponent `gamma` (> 0).
    ///
    /// # Errors
    /// [`ContactError`] naming the bad value.
    pub fn with_gamma(k_t0: f64, mu: f64, gamma: f64) -> Result<Self, ContactError> {
        check_positive("Walton-Braun initial tangential stiffness k_t0 (N/m)", k_t0)?;
        check_non_negative("Walton-Braun friction coefficient mu", mu)?;
        check_positive("Walton-Braun exponent gamma", gamma)?;
        Ok(Self { k_t0, mu, gamma })
    }

    /// Stiffness κ_t (3.42) for a load change in direction `sign` (±1).
    #[inline]
    fn stiffness(&self, load: f64, at_reversal: f64, cap: f64, sign: f64) -> f64 {
        let (num, den) = if sign > 0.0 {
            (load - at_reversal, cap - at_reversal)
        } else {
            (at_reversal - load, cap + at_reversal)
        };
        if den <= 0.0 {
            return 0.0;
        }
        let base = (1.0 - num / den).clamp(0.0, 1.0);
        self.k_t0 * base.powf(self.gamma)
    }
}

impl TangentialLaw for WaltonBraunTangential {
    type History = WaltonBraunTangentialHistory;
    const HAS_HISTORY: bool = true;
    const NAME: &'static str = "walton_braun_tangential";
    const NEEDS_ROTATION: bool = true;

    #[inline]
    fn force(
        &self,
        f_n: f64,
        v_t: DVec3,
        n: DVec3,
        dt: f64,
        _eff: &Effective,
        h: &mut WaltonBraunTangentialHistory,
    ) -> DVec3 {
        let cap = self.mu * f_n.abs();
        let slip = v_t * dt;
        let mut axis = super::into_plane(h.axis, n);
        if h.load == 0.0 || axis == DVec3::ZERO {
            let l = slip.length();
            if l == 0.0 {
                *h = WaltonBraunTangentialHistory::default();
                return DVec3::ZERO;
            }
            axis = slip / l;
            *h = WaltonBraunTangentialHistory {
                axis,
                ..Default::default()
            };
        }
        let load = h.load.clamp(-cap, cap);
        let at_rev = h.load_at_reversal.clamp(-cap, cap);
        let d = slip.dot(axis);
        let (mut load, mut at_rev) = (load, at_rev);
        if d != 0.0 {
            let sign = d.signum();
            if h.direction != 0.0 && sign != h.direction {
                at_rev = load;
            }
            h.direction = sign;
            load = (load + self.stiffness(load, at_rev, cap, sign) * d).clamp(-cap, cap);
        }
        // Slip across the axis loads a virgin direction (initial stiffness) and turns the axis,
        // keeping the signed-load convention; the Coulomb cap then bounds the whole vector.
        let perp = slip - d * axis;
        if load != 0.0 && perp != DVec3::ZERO {
            let s = load.signum();
            let t = load * axis + self.k_t0 * perp;
            let l = t.length();
            axis = t * (s / l);
            load = s * l.min(cap);
        }
        h.axis = axis;
        h.load = load;
        h.load_at_reversal = at_rev;
        -load * axis
    }

    /// The slip axis reversed: the force on j is +load·axis, so seen from j the same load acts
    /// along −axis; loads, the reversal load and the slip direction along the axis are kept.
    fn swapped(mut h: WaltonBraunTangentialHistory) -> WaltonBraunTangentialHistory {
        h.axis = -h.axis;
        h
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn eff() -> Effective {
        Effective::sphere_plane(1e-5, 1e-3)
    }

    #[test]
    fn monotonic_loading_saturates_at_coulomb_after_finite_slip() {
        let law = WaltonBraunTangential::new(1e5, 0.5).unwrap();
        let mut h = WaltonBraunTangentialHistory::default();
        let f_n = 1.0;
        let (v, dt) = (DVec3::X * 1e-3, 1e-6);
        // Closed form for γ = 1/3: (1 − F/μF_n)^{2/3} = 1 − (2/3) k s/(μ F_n).
        let mut s = 0.0f64;
        let mut f = DVec3::ZERO;
        for _ in 0..10_000 {
            f = law.force(f_n, v, DVec3::Z, dt, &eff(), &mut h);
            s += 1e-9;
            let x = 1.0 - (2.0 / 3.0) * 1e5 * s / 0.5;
            let exact = if x > 0.0 {
                0.5 * (1.0 - x.powf(1.5))
            } else {
                0.5
            };
            assert!((f.x.abs() - exact).abs() < 2e-3, "s={s} {} {exact}", f.x);
            assert!(f.length() <= 0.5 + 1e-15);
        }
        assert!(f.x < 0.0 && (f.x + 0.5).abs() < 1e-12);
    }

    #[test]
    fn sliding_in_a_new_direction_turns_the_force() {
        let law = WaltonBraunTangential::new(1e5, 0.5).unwrap();
        let mut h = WaltonBraunTangentialHistory::default();
        // Saturate along +x, then slide along +y.
        for _ in 0..100 {
            law.force(1.0, DVec3::X, DVec3::Z, 1e-6, &eff(), &mut h);
        }
        let mut f = DVec3::ZERO;
        for _ in 0..200 {
            f = law.force(1.0, DVec3::Y, DVec3::Z, 1e-6, &eff(), &mut h);
            assert!(f.length() <= 0.5 * (1.0 + 1e-12));
            assert!(f.z.abs() < 1e-15);
        }
        assert!((f.length() - 0.5).abs() < 1e-12);
        assert!(f.y < -0.49 && f.x.abs() < 0.05, "{f}");
    }

    #[test]
    fn reversal_unloads_with_initial_stiffness() {
        let law = WaltonBraunTangential::new(1e5, 0.5).unwrap();
        let mut h = WaltonBraunTangentialHistory::default();
        for _ in 0..100 {
            law.force(1.0, DVec3::X, DVec3::Z, 1e-9, &eff(), &mut h);
        }
        let before = h.load;
        let f = law.force(1.0, -DVec3::X, DVec3::Z, 1e-9, &eff(), &mut h);
        assert_eq!(h.load_at_reversal, before);
        // Just after the reversal κ = k_t0.
        assert!(((before - (-f.x)) - 1e5 * 1e-9).abs() < 1e-9);
    }
}
