//! Walton–Braun hysteretic (plastic) normal law, thesis (3.34)–(3.35) and Fig. 3.12
//! (Walton & Braun 1986, J. Rheol. 30:949).

use tamis_core::check_positive;

use crate::error::ContactError;
use crate::{Effective, NormalLaw};

/// Walton–Braun normal law (3.34): F = k₁ δ while loading (dδ/dt ≥ 0), F = k₂ (δ − δ₀) while
/// unloading (dδ/dt < 0), with **k₁ ≤ k₂** (the thesis text says the approach stiffness is the
/// larger one; that contradicts k₁ < k₂ and e_n = √(k₁/k₂), so the loading stiffness k₁ is the
/// smaller; Lominé 2007 §3.5.2, see docs/thesis.md, "Walton–Braun stiffnesses").
/// δ₀ = δ_max (1 − k₁/k₂) follows from continuity at δ_max.
///
/// Closed forms for a binary collision: t_c = (π/2)(√(m_ij/k₁) + √(m_ij/k₂)) (3.35) and
/// e_n = √(k₁/k₂).
///
/// Load paths of Fig. 3.12, all kept by [`WaltonBraunHistory`]:
/// - (a)/(b) first loading along k₁ δ;
/// - (c) unloading along k₂ (δ − δ₀); the mechanical contact ends (F = 0) at δ = δ₀ > 0;
/// - reloading before the contact has ended goes back up k₂ (δ − δ₀) until it meets k₁ δ,
///   then follows k₁ δ (path (b));
/// - (f) reloading after the contact has ended but before full separation (0 < δ < δ₀)
///   follows k₂ (δ − δ′) from the overlap δ′ where reloading starts (the thesis does not
///   define δ′; see docs/thesis.md, "Walton–Braun path (f)") until it meets k₁ δ, then k₁ δ;
/// - after full separation (δ ≤ 0) the engine drops the history, so a new contact restarts on
///   k₁ δ with no plastic memory.
///
/// Unloading that starts anywhere (on k₁ δ or on a reloading line) follows a k₂ line through
/// the current (δ, F) point, so the force is continuous in time.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WaltonBraun {
    /// Loading stiffness k₁, N/m.
    pub k1: f64,
    /// Unloading/reloading stiffness k₂ ≥ k₁, N/m.
    pub k2: f64,
}

/// Per-contact state of [`WaltonBraun`].
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WaltonBraunHistory {
    /// Overlap at which the current k₂ line gives zero force (δ₀ after unloading from δ_max,
    /// δ′ after a detached unloading), m.
    pub delta_ref: f64,
    /// Whether the contact is on an unloading branch.
    pub unloading: bool,
}

impl WaltonBraun {
    /// A law with loading stiffness `k1` and unloading stiffness `k2` (N/m, 0 < k1 ≤ k2).
    ///
    /// # Errors
    /// [`ContactError`] for a non-positive stiffness or k1 > k2.
    pub fn new(k1: f64, k2: f64) -> Result<Self, ContactError> {
        check_positive("Walton-Braun loading stiffness k1 (N/m)", k1)?;
        check_positive("Walton-Braun unloading stiffness k2 (N/m)", k2)?;
        if k1 > k2 {
            return Err(ContactError::StiffnessOrder { k1, k2 });
        }
        Ok(Self { k1, k2 })
    }

    /// A law with loading stiffness `k1` (N/m) and restitution `e_n` ∈ (0, 1]: k₂ = k₁/e_n².
    ///
    /// # Errors
    /// [`ContactError`] for a bad stiffness or restitution.
    pub fn from_restitution(k1: f64, e_n: f64) -> Result<Self, ContactError> {
        crate::error::restitution("Walton-Braun restitution e_n", e_n)?;
        Self::new(k1, k1 / (e_n * e_n))
    }

    /// Restitution √(k₁/k₂).
    pub fn restitution(&self) -> f64 {
        (self.k1 / self.k2).sqrt()
    }

    #[inline]
    fn loading_force(&self, overlap: f64, h: &WaltonBraunHistory) -> f64 {
        (self.k1 * overlap)
            .min(self.k2 * (overlap - h.delta_ref))
            .max(0.0)
    }
}

impl NormalLaw for WaltonBraun {
    type History = WaltonBraunHistory;
    const HAS_HISTORY: bool = true;
    const NAME: &'static str = "walton_braun";

    #[inline]
    fn force(
        &self,
        overlap: f64,
        overlap_rate: f64,
        _eff: &Effective,
        h: &mut WaltonBraunHistory,
    ) -> f64 {
        if overlap_rate >= 0.0 {
            h.unloading = false;
            return self.loading_force(overlap, h);
        }
        if !h.unloading {
            // New unloading line through the current point of the loading curve.
            let f = self.loading_force(overlap, h);
            h.delta_ref = overlap - f / self.k2;
            h.unloading = true;
        }
        let f = self.k2 * (overlap - h.delta_ref);
        if f < 0.0 {
            // Mechanical contact over; a later reload starts from here (path (f)).
            h.delta_ref = overlap;
            0.0
        } else {
            f
        }
    }

    /// Energy recoverable along the active branch, F²/(2k), J.
    fn elastic_energy(&self, overlap: f64, _eff: &Effective, h: &WaltonBraunHistory) -> f64 {
        if h.unloading {
            let x = (overlap - h.delta_ref).max(0.0);
            0.5 * self.k2 * x * x
        } else {
            let f = self.loading_force(overlap, h);
            let k = if f < self.k1 * overlap {
                self.k2
            } else {
                self.k1
            };
            0.5 * f * f / k
        }
    }

    /// (3.35): t_c = (π/2)(√(m_ij/k₁) + √(m_ij/k₂)).
    fn contact_time(&self, eff: &Effective, _impact_speed: f64) -> f64 {
        std::f64::consts::FRAC_PI_2 * ((eff.mass / self.k1).sqrt() + (eff.mass / self.k2).sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const K1: f64 = 1e5;
    const K2: f64 = 4e5;

    fn law() -> WaltonBraun {
        WaltonBraun::new(K1, K2).unwrap()
    }

    fn eff() -> Effective {
        Effective::sphere_plane(1e-5, 1e-3)
    }

    /// Drives the law along a sequence of overlaps, deriving the rate from successive values.
    fn drive(law: &WaltonBraun, h: &mut WaltonBraunHistory, from: f64, to: f64) -> Vec<(f64, f64)> {
        let n = 100;
        let mut out = Vec::new();
        let step = (to - from) / n as f64;
        for k in 1..=n {
            let d = from + step * k as f64;
            out.push((d, law.force(d, step.signum(), &eff(), h)));
        }
        out
    }

    #[test]
    fn path_a_b_loading_follows_k1() {
        let (l, mut h) = (law(), WaltonBraunHistory::default());
        for (d, f) in drive(&l, &mut h, 0.0, 1e-5) {
            assert!((f - K1 * d).abs() < 1e-9 * K1 * d, "{d} {f}");
        }
    }

    #[test]
    fn path_c_unloading_follows_k2_to_delta0() {
        let (l, mut h) = (law(), WaltonBraunHistory::default());
        let dmax = 1e-5;
        drive(&l, &mut h, 0.0, dmax);
        let d0 = dmax * (1.0 - K1 / K2);
        // Unloading starts at the first step below dmax; continuity fixes the line there.
        for (d, f) in drive(&l, &mut h, dmax, d0) {
            let expected = K2 * (d - h.delta_ref);
            assert!((f - expected).abs() < 1e-9, "{d} {f} {expected}");
        }
        assert!(
            (h.delta_ref - d0).abs() < 2e-2 * dmax,
            "{} {d0}",
            h.delta_ref
        );
        // Below δ₀ the mechanical contact is over.
        assert_eq!(l.force(0.5 * d0, -1.0, &eff(), &mut h), 0.0);
    }

    #[test]
    fn reloading_before_end_returns_on_k2_then_k1() {
        let (l, mut h) = (law(), WaltonBraunHistory::default());
        let dmax = 1e-5;
        drive(&l, &mut h, 0.0, dmax);
        drive(&l, &mut h, dmax, 0.9 * dmax);
        let d0 = h.delta_ref;
        assert!(d0 > 0.0 && d0 < 0.9 * dmax);
        for (d, f) in drive(&l, &mut h, 0.9 * dmax, 1.2 * dmax) {
            let expected = (K2 * (d - d0)).min(K1 * d);
            assert!((f - expected).abs() < 1e-9, "{d} {f} {expected}");
        }
        // At 1.2 dmax the curve is back on k1 δ (path (b)).
        let f = l.force(1.2 * dmax, 1.0, &eff(), &mut h);
        assert!((f - K1 * 1.2 * dmax).abs() < 1e-9);
    }

    #[test]
    fn path_f_reloading_after_end_starts_at_reload_overlap() {
        let (l, mut h) = (law(), WaltonBraunHistory::default());
        let dmax = 1e-5;
        drive(&l, &mut h, 0.0, dmax);
        let d0 = dmax * (1.0 - K1 / K2);
        let d_reload = 0.3 * d0;
        drive(&l, &mut h, dmax, d_reload);
        assert!((h.delta_ref - d_reload).abs() < 1e-15);
        for (d, f) in drive(&l, &mut h, d_reload, dmax) {
            let expected = (K2 * (d - d_reload)).min(K1 * d);
            assert!((f - expected).abs() < 1e-9, "{d} {f} {expected}");
        }
    }

    #[test]
    fn new_contact_after_separation_forgets_plasticity() {
        let l = law();
        let mut h = WaltonBraunHistory::default();
        drive(&l, &mut h, 0.0, 1e-5);
        drive(&l, &mut h, 1e-5, 1e-6);
        // Full separation: the engine drops the history.
        h = WaltonBraunHistory::default();
        let f = l.force(1e-6, 1.0, &eff(), &mut h);
        assert!((f - K1 * 1e-6).abs() < 1e-12);
    }

    #[test]
    fn validation_and_closed_forms() {
        assert!(matches!(
            WaltonBraun::new(2.0, 1.0),
            Err(ContactError::StiffnessOrder { .. })
        ));
        let l = WaltonBraun::from_restitution(1e5, 0.5).unwrap();
        assert!((l.k2 - 4e5).abs() < 1e-6);
        assert!((l.restitution() - 0.5).abs() < 1e-15);
        let m = 1e-5;
        let t = l.contact_time(&Effective::sphere_plane(m, 1e-3), 1.0);
        let expected = std::f64::consts::FRAC_PI_2 * ((m / 1e5).sqrt() + (m / 4e5).sqrt());
        assert!((t - expected).abs() < 1e-18);
    }
}
