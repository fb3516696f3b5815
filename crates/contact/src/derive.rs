//! Parameter derivations of Lominé (2007) §3.5.3 and their inverses, evaluated per pair class
//! (particle–grain, particle–particle) when a scene is built.
//!
//! - LSD as printed: t_c (3.30)/(3.43), ν_n (3.44, sign-corrected), e_n (3.32);
//! - LSD with the max(0, ·) fix (3.33): the closed-form restitution and contact duration of
//!   Schwager & Pöschel (2007, Granular Matter 9:465) and their numerical inversion, with
//!   [`Targeting`] choosing between the thesis's way and the exact target;
//! - tangential spring: k_t (3.47) and ν_t ("a law like (3.44) with k_n replaced by k_t",
//!   [`TangentialDamping`] chooses the reading; see docs/thesis.md, "ν_t");
//! - Hertz: stiffness from E and ν (3.21), collision time and maximum overlap; the
//!   small-dissipation restitution of viscoelastic Hertz (3.22).
//!
//! Notation: ω₀ = √(k_n/m_ij), η = ν_n/(2 m_ij) (3.28), and the damping ratio
//! β = η/ω₀ = ν_n/(2√(k_n m_ij)).

use std::f64::consts::PI;
use std::ops::Bound::{Excluded, Included};

use tamis_core::{check_interval, check_positive};

use crate::error::{ContactError, restitution};

/// How a scene turns its target restitution e_n into the damping of an LSD law **with** the
/// max(0, ·) fix (3.33). For the law as printed (3.27) both are the same, (3.44). See
/// docs/thesis.md, "LSD form and damping".
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Targeting {
    /// (3.44), as the thesis did: the clamped law then realises a *higher* restitution than
    /// asked (0.25 for 0.1, 0.55 for 0.5, 0.845 for 0.84), given by
    /// [`lsd_no_attraction_restitution`]. Use it to reproduce the thesis.
    Thesis,
    /// The default: invert Schwager & Pöschel's closed form ([`lsd_no_attraction_damping`]) so
    /// the clamped law realises exactly the e_n asked for.
    #[default]
    Exact,
}

/// How ν_t is derived for the viscous Cundall–Strack law. Lominé 2007 §3.5.3 says only "by a
/// law like (3.44) with k_n replaced by k_t" (see docs/thesis.md, "ν_t").
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum TangentialDamping {
    /// The literal reading: ν_t = −2 √(k_t m_ij) ln e_n / √(ln² e_n + π²).
    Literal,
    /// The default, consistent with (3.45)–(3.47): the tangential oscillator has mass
    /// (2/7) m_ij and restitution e_t, so ν_t = −2 √(k_t (2/7) m_ij) ln e_t / √(ln² e_t + π²);
    /// with k_t from (3.47) its half period equals t_c and a sticking contact leaves with
    /// tangential restitution e_t.
    #[default]
    Consistent,
}

/// Contact duration of the LSD law (3.43): t_c = √((π² + ln² e_n) m_ij / k_n), s.
///
/// # Errors
/// [`ContactError`] for e_n outside (0, 1] or a non-positive stiffness (N/m) or mass (kg).
pub fn lsd_contact_time(e_n: f64, k_n: f64, m_ij: f64) -> Result<f64, ContactError> {
    let l = restitution("normal restitution e_n", e_n)?.ln();
    check_positive("normal stiffness k_n (N/m)", k_n)?;
    check_positive("effective mass m_ij (kg)", m_ij)?;
    Ok(((PI * PI + l * l) * m_ij / k_n).sqrt())
}

/// LSD damping for restitution e_n (3.44), sign-corrected (Lominé 2007 §3.5.3 prints it without
/// the minus sign, but ln e_n < 0; see docs/thesis.md, "(3.44) sign"):
/// ν_n = −2 √(k_n m_ij) ln e_n / √(ln² e_n + π²), N·s/m.
///
/// # Errors
/// [`ContactError`] for e_n outside (0, 1] or a non-positive stiffness or mass.
pub fn lsd_damping(e_n: f64, k_n: f64, m_ij: f64) -> Result<f64, ContactError> {
    let l = restitution("normal restitution e_n", e_n)?.ln();
    check_positive("normal stiffness k_n (N/m)", k_n)?;
    check_positive("effective mass m_ij (kg)", m_ij)?;
    Ok(-2.0 * (k_n * m_ij).sqrt() * l / (l * l + PI * PI).sqrt())
}

/// Inverse of (3.43): the stiffness k_n (N/m) giving contact time `t_c` (s) at restitution
/// e_n for mass m_ij.
///
/// # Errors
/// [`ContactError`] for a bad restitution, time or mass.
pub fn lsd_stiffness_for_contact_time(t_c: f64, e_n: f64, m_ij: f64) -> Result<f64, ContactError> {
    let l = restitution("normal restitution e_n", e_n)?.ln();
    check_positive("contact time t_c (s)", t_c)?;
    check_positive("effective mass m_ij (kg)", m_ij)?;
    Ok((PI * PI + l * l) * m_ij / (t_c * t_c))
}

/// Damping ratio β = ν_n / (2 √(k_n m_ij)) (< 1: under-damped).
#[inline]
pub fn damping_ratio(k_n: f64, nu_n: f64, m_ij: f64) -> f64 {
    nu_n / (2.0 * (k_n * m_ij).sqrt())
}

/// Contact duration of the LSD law as printed (3.30): t_c = π (k_n/m_ij − η²)^{−1/2}, s;
/// infinite when the damping is critical or above (the overlap then never returns to zero).
pub fn lsd_contact_time_from_damping(k_n: f64, nu_n: f64, m_ij: f64) -> f64 {
    let eta = nu_n / (2.0 * m_ij);
    let w2 = k_n / m_ij - eta * eta;
    if w2 > 0.0 {
        PI / w2.sqrt()
    } else {
        f64::INFINITY
    }
}

/// Restitution of the LSD law as printed (3.32): e_n = exp(−ν_n t_c/(2 m_ij)), with t_c from
/// (3.30); 0 at or above critical damping. Inverse of [`lsd_damping`].
pub fn lsd_restitution(k_n: f64, nu_n: f64, m_ij: f64) -> f64 {
    let b = damping_ratio(k_n, nu_n, m_ij);
    if b < 1.0 {
        (-PI * b / (1.0 - b * b).sqrt()).exp()
    } else {
        0.0
    }
}

/// Restitution of the LSD law **with** the max(0, ·) fix (3.33) as a function of the damping
/// ratio β (Schwager & Pöschel 2007, derived here from (3.28)).
///
/// From δ(0) = 0, δ'(0) = v₀ the contact ends when the force k δ + ν δ' first vanishes — not
/// when δ = 0 — after which the spheres separate freely. With ω = ω₀√(1 − β²), the force is
/// ∝ e^{−ηt}((ω² − η²) sin ωt + 2ηω cos ωt), which vanishes at ωt* = π − 2 arctan(η/ω), where
/// δ'(t*) = −v₀ e^{−ηt*}. Hence
///
/// - β < 1: e = exp(−(β/√(1−β²)) · (π − 2 arctan(β/√(1−β²)))) = exp(−2 r arctan(1/r)),
///   r = β/√(1−β²);
/// - β = 1: e = e^{−2};
/// - β > 1 (over-damped, roots λ± = η ± κ, κ = ω₀√(β²−1)): e = (λ₋/λ₊)^{η/κ}
///   = exp(−2 (β/√(β²−1)) artanh(√(β²−1)/β)).
///
/// Monotone from 1 (β = 0) to 0 (β → ∞). Compared with (3.32), e = 0.1 → 0.2526,
/// 0.5 → 0.5503, 0.84 → 0.8452.
pub fn no_attraction_restitution(beta: f64) -> f64 {
    if beta <= 0.0 {
        1.0
    } else if beta < 1.0 {
        let r = beta / (1.0 - beta * beta).sqrt();
        (-2.0 * r * (1.0 / r).atan()).exp()
    } else if beta == 1.0 {
        (-2.0f64).exp()
    } else {
        let s = (beta * beta - 1.0).sqrt();
        (-2.0 * (beta / s) * (s / beta).atanh()).exp()
    }
}

/// Restitution of an LSD law with the max(0, ·) fix (3.33) and parameters k_n (N/m),
/// ν_n (N·s/m), m_ij (kg): [`no_attraction_restitution`] of β.
pub fn lsd_no_attraction_restitution(k_n: f64, nu_n: f64, m_ij: f64) -> f64 {
    no_attraction_restitution(damping_ratio(k_n, nu_n, m_ij))
}

/// Contact duration of the LSD law with the max(0, ·) fix (s): the time t* at which the force
/// vanishes (see [`no_attraction_restitution`]):
/// t* = 2 arctan(ω/η)/ω for β < 1, 2/ω₀ for β = 1, 2 artanh(κ/η)/κ for β > 1.
/// Shorter than (3.30) whenever ν_n > 0.
pub fn lsd_no_attraction_contact_time(k_n: f64, nu_n: f64, m_ij: f64) -> f64 {
    let w0 = (k_n / m_ij).sqrt();
    let eta = nu_n / (2.0 * m_ij);
    let b = eta / w0;
    if b < 1.0 {
        let w = w0 * (1.0 - b * b).sqrt();
        2.0 * w.atan2(eta) / w
    } else if b == 1.0 {
        2.0 / w0
    } else {
        let k = w0 * (b * b - 1.0).sqrt();
        2.0 * (k / eta).atanh() / k
    }
}

/// The damping ratio β ≥ 0 at which the max(0, ·) LSD law realises restitution `e_n`:
/// the inverse of [`no_attraction_restitution`], by bracketing and bisection to round-off.
///
/// # Errors
/// [`ContactError`] for e_n outside (0, 1].
pub fn no_attraction_damping_ratio(e_n: f64) -> Result<f64, ContactError> {
    restitution("normal restitution e_n", e_n)?;
    if e_n == 1.0 {
        return Ok(0.0);
    }
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    while no_attraction_restitution(hi) > e_n {
        lo = hi;
        hi *= 2.0;
        if hi > 1e300 {
            break;
        }
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if no_attraction_restitution(mid) > e_n {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(0.5 * (lo + hi))
}

/// LSD damping ν_n (N·s/m) at which the max(0, ·) law (3.33) realises restitution e_n exactly
/// for stiffness k_n (N/m) and mass m_ij (kg) ([`Targeting::Exact`]).
///
/// # Errors
/// [`ContactError`] for a bad restitution, stiffness or mass.
pub fn lsd_no_attraction_damping(e_n: f64, k_n: f64, m_ij: f64) -> Result<f64, ContactError> {
    check_positive("normal stiffness k_n (N/m)", k_n)?;
    check_positive("effective mass m_ij (kg)", m_ij)?;
    Ok(2.0 * no_attraction_damping_ratio(e_n)? * (k_n * m_ij).sqrt())
}

/// Tangential stiffness (3.47): k_t = (2/7) ((π² + ln² e_t)/(π² + ln² e_n)) k_n, N/m, which
/// makes the tangential half period (3.46) equal t_c (3.43).
///
/// # Errors
/// [`ContactError`] for a restitution outside (0, 1] or a non-positive k_n.
pub fn tangential_stiffness(k_n: f64, e_n: f64, e_t: f64) -> Result<f64, ContactError> {
    let ln = restitution("normal restitution e_n", e_n)?.ln();
    let lt = restitution("tangential restitution e_t (for ln e_t)", e_t)?.ln();
    check_positive("normal stiffness k_n (N/m)", k_n)?;
    Ok(2.0 / 7.0 * (PI * PI + lt * lt) / (PI * PI + ln * ln) * k_n)
}

/// Inverse of (3.47): the tangential restitution e_t that a stiffness ratio k_t/k_n implies
/// at normal restitution e_n; `None` when k_t/k_n < (2/7) π²/(π² + ln² e_n) (no real e_t).
pub fn tangential_restitution_from_stiffness(k_t: f64, k_n: f64, e_n: f64) -> Option<f64> {
    let ln = e_n.ln();
    let x = 3.5 * k_t / k_n * (PI * PI + ln * ln) - PI * PI;
    (x >= 0.0 && x.is_finite()).then(|| (-x.sqrt()).exp())
}

/// Tangential damping ν_t (N·s/m) of the viscous Cundall–Strack law, "a law like (3.44) with
/// k_n replaced by k_t" (§3.5.3), read as `how` says (default [`TangentialDamping::Consistent`]).
///
/// # Errors
/// [`ContactError`] for a bad restitution, stiffness or mass.
pub fn tangential_damping(
    k_t: f64,
    e_n: f64,
    e_t: f64,
    m_ij: f64,
    how: TangentialDamping,
) -> Result<f64, ContactError> {
    match how {
        TangentialDamping::Literal => lsd_damping(e_n, k_t, m_ij),
        TangentialDamping::Consistent => {
            check_positive("effective mass m_ij (kg)", m_ij)?;
            lsd_damping(e_t, k_t, 2.0 / 7.0 * m_ij)
        }
    }
}

/// Hertz stiffness of (3.21): k_n = (4/3) ((1 − ν_i²)/E_i + (1 − ν_j²)/E_j)⁻¹, Pa
/// (= (4/3) E*). Young's moduli in Pa, Poisson ratios in (−1, 0.5].
///
/// # Errors
/// [`ContactError`] naming a non-positive modulus or a Poisson ratio out of range.
pub fn hertz_stiffness(e_i: f64, nu_i: f64, e_j: f64, nu_j: f64) -> Result<f64, ContactError> {
    check_positive("Young's modulus E_i (Pa)", e_i)?;
    check_positive("Young's modulus E_j (Pa)", e_j)?;
    for (what, nu) in [("Poisson ratio nu_i", nu_i), ("Poisson ratio nu_j", nu_j)] {
        check_interval(what, nu, Excluded(-1.0), Included(0.5))?;
    }
    Ok(4.0 / 3.0 / ((1.0 - nu_i * nu_i) / e_i + (1.0 - nu_j * nu_j) / e_j))
}

/// ∫₀¹ (1 − x^{5/2})^{−1/2} dx = √π Γ(7/5)/Γ(9/10), the Hertz collision-time integral.
pub const HERTZ_TIME_INTEGRAL: f64 = 1.471_637_592_162_353;

/// Maximum overlap of an elastic Hertz collision (m): δ_max = (5 m_ij v²/(4 K))^{2/5} with
/// K = k_n √R_eff (energy balance ½ m v² = (2/5) K δ_max^{5/2}).
pub fn hertz_max_overlap(k_n: f64, m_ij: f64, r_eff: f64, impact_speed: f64) -> f64 {
    let k = k_n * r_eff.sqrt();
    (1.25 * m_ij * impact_speed * impact_speed / k).powf(0.4)
}

/// Duration of an elastic Hertz collision (s) at normal impact speed v (m/s):
/// t_c = 2 I δ_max / v with I = [`HERTZ_TIME_INTEGRAL`], i.e.
/// t_c = 3.2181 (m_ij/(k_n √R_eff))^{2/5} v^{−1/5} = 2.8683 (m_ij²/(R_eff E*² v))^{1/5}
/// (Hertz 1882; Johnson 1985 §11.4). Infinite when v ≤ 0.
pub fn hertz_contact_time(k_n: f64, m_ij: f64, r_eff: f64, impact_speed: f64) -> f64 {
    if impact_speed <= 0.0 {
        return f64::INFINITY;
    }
    2.0 * HERTZ_TIME_INTEGRAL * hertz_max_overlap(k_n, m_ij, r_eff, impact_speed) / impact_speed
}

/// First coefficient of the viscoelastic restitution series, C₁ = 2 (5/4)^{3/5} J with
/// J = ∫₀¹ √y √(1 − y^{5/2}) dy = (2/5) B(3/5, 3/2): the dissipated energy
/// ∫ k_n √R_eff ζ √δ (dδ/dt)² dt along the elastic Hertz trajectory, divided by m v².
/// Equals the 1.15344 of Ramírez, Pöschel, Brilliantov & Schwager (1999, Phys. Rev. E
/// 60:4465).
pub const VISCOELASTIC_C1: f64 = 1.153_448_858_095_288;

/// Second coefficient of that series, C₂ = 0.798685 (Ramírez et al. 1999).
pub const VISCOELASTIC_C2: f64 = 0.798_685;

/// Small-dissipation restitution of the viscoelastic Hertz law (3.22) **as printed** (no
/// clamp): e ≈ 1 − C₁ x + C₂ x², with x = ζ (k_n √R_eff / m_ij)^{2/5} v^{1/5}
/// (Brilliantov et al. 1996; Ramírez et al. 1999). Accurate to O(x³) for x ≪ 1; the law
/// clamped at zero force agrees to first order only. Units: k_n in Pa, ζ in s, m_ij in kg,
/// R_eff in m, v in m/s.
pub fn viscoelastic_hertz_restitution(k_n: f64, zeta: f64, m_ij: f64, r_eff: f64, v: f64) -> f64 {
    let x = viscoelastic_hertz_parameter(k_n, zeta, m_ij, r_eff, v);
    1.0 - VISCOELASTIC_C1 * x + VISCOELASTIC_C2 * x * x
}

/// The expansion parameter x = ζ (k_n √R_eff / m_ij)^{2/5} v^{1/5} of
/// [`viscoelastic_hertz_restitution`] (dimensionless).
pub fn viscoelastic_hertz_parameter(k_n: f64, zeta: f64, m_ij: f64, r_eff: f64, v: f64) -> f64 {
    zeta * (k_n * r_eff.sqrt() / m_ij).powf(0.4) * v.powf(0.2)
}

#[cfg(test)]
mod tests {
    use super::*;

    const K: f64 = 2e5;
    const M: f64 = 4.084e-6;

    #[test]
    fn thesis_derived_contact_times() {
        // (3.43) with the k_npp, k_npg of Lominé 2007 §3.5.3 for steel, d = 1 mm:
        // t_c(pp, 0.99) ≈ 6.35e-6 s (m_ij = m/2), t_c(pg, 0.84) ≈ 1.42e-5 s.
        let pp = lsd_contact_time(0.99, 5e5, M / 2.0).unwrap();
        let pg = lsd_contact_time(0.84, 2e5, M).unwrap();
        assert!((pp - 6.35e-6).abs() < 0.01e-6, "{pp}");
        assert!((pg - 1.42e-5).abs() < 0.01e-5, "{pg}");
    }

    #[test]
    fn lsd_round_trips() {
        for &e in &[0.05, 0.1, 0.3, 0.5, 0.84, 0.99, 1.0] {
            let nu = lsd_damping(e, K, M).unwrap();
            assert!(nu >= 0.0);
            let back = lsd_restitution(K, nu, M);
            assert!((back - e).abs() < 1e-12, "{e} {back}");
            let t1 = lsd_contact_time(e, K, M).unwrap();
            let t2 = lsd_contact_time_from_damping(K, nu, M);
            assert!((t1 - t2).abs() < 1e-12 * t1, "{t1} {t2}");
            let k = lsd_stiffness_for_contact_time(t1, e, M).unwrap();
            assert!((k - K).abs() < 1e-9 * K);
        }
        assert!(lsd_damping(0.0, K, M).is_err());
        assert!(lsd_damping(1.1, K, M).is_err());
        assert!(lsd_damping(0.5, -K, M).is_err());
    }

    #[test]
    fn schwager_poschel_reference_values() {
        for &(e32, expected) in &[(0.1, 0.25), (0.5, 0.55), (0.84, 0.845)] {
            let nu = lsd_damping(e32, K, M).unwrap();
            let e = lsd_no_attraction_restitution(K, nu, M);
            assert!((e - expected).abs() < 5e-3, "{e32} -> {e}");
        }
        assert_eq!(no_attraction_restitution(0.0), 1.0);
        // Continuity at critical damping.
        let below = no_attraction_restitution(1.0 - 1e-9);
        let above = no_attraction_restitution(1.0 + 1e-9);
        assert!((below - (-2.0f64).exp()).abs() < 1e-6);
        assert!((above - (-2.0f64).exp()).abs() < 1e-6);
        // Monotone decreasing.
        let mut last = 1.0;
        for i in 1..400 {
            let e = no_attraction_restitution(i as f64 * 0.01);
            assert!(e < last, "{i}");
            last = e;
        }
    }

    /// Fine-step RK4 of m δ'' = −max(0, k δ + ν δ'), from δ = 0, δ' = v₀, until the force
    /// vanishes (then the spheres fly apart): returns (e, t*).
    fn integrate_clamped(k: f64, nu: f64, m: f64) -> (f64, f64) {
        let v0 = 1.0;
        let tc = lsd_contact_time_from_damping(k, nu, m).min(10.0 * (m / k).sqrt());
        let h = tc * 1e-5;
        let acc = |d: f64, v: f64| -(k * d + nu * v).max(0.0) / m;
        let (mut d, mut v, mut t) = (0.0f64, v0, 0.0f64);
        loop {
            let (k1d, k1v) = (v, acc(d, v));
            let (k2d, k2v) = (v + 0.5 * h * k1v, acc(d + 0.5 * h * k1d, v + 0.5 * h * k1v));
            let (k3d, k3v) = (v + 0.5 * h * k2v, acc(d + 0.5 * h * k2d, v + 0.5 * h * k2v));
            let (k4d, k4v) = (v + h * k3v, acc(d + h * k3d, v + h * k3v));
            let nd = d + h / 6.0 * (k1d + 2.0 * k2d + 2.0 * k3d + k4d);
            let nv = v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
            let f_old = k * d + nu * v;
            let f_new = k * nd + nu * nv;
            if t > 0.0 && f_new <= 0.0 {
                // Linear interpolation of the zero crossing.
                let s = f_old / (f_old - f_new);
                return ((v + s * (nv - v)).abs() / v0, t + s * h);
            }
            d = nd;
            v = nv;
            t += h;
        }
    }

    #[test]
    fn schwager_poschel_matches_fine_integration() {
        for &beta in &[0.05, 0.3, 0.59, 0.9, 1.0, 1.5, 3.0] {
            let nu = 2.0 * beta * (K * M).sqrt();
            let (e_num, t_num) = integrate_clamped(K, nu, M);
            let e = lsd_no_attraction_restitution(K, nu, M);
            let t = lsd_no_attraction_contact_time(K, nu, M);
            assert!((e - e_num).abs() < 1e-6, "beta {beta}: {e} vs {e_num}");
            assert!((t - t_num).abs() < 1e-5 * t, "beta {beta}: {t} vs {t_num}");
        }
    }

    #[test]
    fn exact_targeting_round_trips() {
        for &e in &[0.05, 0.1, 0.2, 0.5, 0.84, 0.99, 1.0] {
            let nu = lsd_no_attraction_damping(e, K, M).unwrap();
            let back = lsd_no_attraction_restitution(K, nu, M);
            assert!((back - e).abs() < 1e-12, "{e} {back}");
        }
        assert!(no_attraction_damping_ratio(0.0).is_err());
    }

    #[test]
    fn tangential_derivations() {
        let kt = tangential_stiffness(K, 0.84, 0.84).unwrap();
        assert!((kt - 2.0 / 7.0 * K).abs() < 1e-9);
        let kt = tangential_stiffness(K, 0.9, 0.5).unwrap();
        let et = tangential_restitution_from_stiffness(kt, K, 0.9).unwrap();
        assert!((et - 0.5).abs() < 1e-12);
        // (3.46) with k_t from (3.47) equals t_c (3.43).
        let ln_t = 0.5f64.ln();
        let tau = ((PI * PI + ln_t * ln_t) * 2.0 / 7.0 * M / kt).sqrt();
        assert!((tau - lsd_contact_time(0.9, K, M).unwrap()).abs() < 1e-15);
        let consistent =
            tangential_damping(kt, 0.9, 0.5, M, TangentialDamping::Consistent).unwrap();
        assert!((lsd_restitution(kt, consistent, 2.0 / 7.0 * M) - 0.5).abs() < 1e-12);
        let literal = tangential_damping(kt, 0.9, 0.5, M, TangentialDamping::Literal).unwrap();
        assert!((lsd_restitution(kt, literal, M) - 0.9).abs() < 1e-12);
        assert!(tangential_stiffness(K, 0.9, 0.0).is_err());
    }

    #[test]
    fn viscoelastic_first_coefficient_by_quadrature() {
        // J = ∫₀¹ √y √(1 − y^{5/2}) dy, midpoint rule after y = 1 − u² near the end point.
        let n = 400_000;
        let mut j = 0.0;
        for i in 0..n {
            let u = (i as f64 + 0.5) / n as f64;
            let y: f64 = 1.0 - u * u;
            j += 2.0 * u * y.sqrt() * (1.0 - y.powf(2.5)).sqrt() / n as f64;
        }
        let c1 = 2.0 * 1.25f64.powf(0.6) * j;
        assert!((c1 - VISCOELASTIC_C1).abs() < 1e-6, "{c1}");
        assert!((VISCOELASTIC_C1 - 1.15344).abs() < 1e-5);
    }

    #[test]
    fn hertz_derivations() {
        let k = hertz_stiffness(210e9, 0.3, 210e9, 0.3).unwrap();
        assert!((k - 4.0 / 3.0 * 210e9 / 2.0 / 0.91).abs() < 1.0);
        assert!(hertz_stiffness(210e9, 0.6, 210e9, 0.3).is_err());
        assert!(hertz_stiffness(-1.0, 0.3, 210e9, 0.3).is_err());
        // The time integral by midpoint quadrature after x = 1 − u² (removes the singularity).
        let n = 200_000;
        let mut s = 0.0;
        for i in 0..n {
            let u = (i as f64 + 0.5) / n as f64;
            let x: f64 = 1.0 - u * u;
            s += 2.0 * u / (1.0 - x.powf(2.5)).sqrt() / n as f64;
        }
        assert!((s - HERTZ_TIME_INTEGRAL).abs() < 1e-6, "{s}");
        // The classic 2.868 (m²/(R E*² v))^{1/5} form.
        let (m, r, v) = (1e-5, 1e-3, 0.7);
        let e_star = 0.75 * k;
        let classic = 2.868 * (m * m / (r * e_star * e_star * v)).powf(0.2);
        let t = hertz_contact_time(k, m, r, v);
        assert!((t / classic - 1.0).abs() < 1e-3, "{t} {classic}");
        assert_eq!(hertz_contact_time(k, m, r, 0.0), f64::INFINITY);
    }
}
