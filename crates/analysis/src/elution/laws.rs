//! The cumulative elution laws fitted in the thesis (chapter 2, §1.5), in numerically stable
//! form.
//!
//! All laws describe the fraction `C(t)` of the batch that has left a bed of depth `x` (m) by
//! time `t` (s) for a batch entering at `x = 0`, `t = 0`. (1.28), (1.31) and (1.33) vanish for
//! `t ≤ 0`; (2.1) is a Gaussian in t and already holds `½erfc(√Pe/2)` at t = 0 (Pe = xV/D_∥).
//!
//! The products `e^{xV/D} erfc((x+Vt)/√(4Dt))` that appear in (1.28), (1.31) and (1.33)
//! overflow × underflow at large Péclet numbers `Pe = xV/D`. They are rewritten exactly, using
//! `b² − a² = xV/D` (for `a`, `b` the two erfc arguments), as `e^{−a²} erfcx(b)`, which stays
//! finite and accurate for any Péclet number (tested to Pe = 1e4).

use serde::{Deserialize, Serialize};
use statrs::function::erf::erfc;

use crate::special::erfcx;

const FRAC_1_SQRT_PI: f64 = 0.564_189_583_547_756_3;

/// A parameter of an elution law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Param {
    /// Percolation velocity V, m/s (> 0).
    V,
    /// Longitudinal dispersion coefficient D_∥, m²/s (> 0).
    DPar,
    /// Plateau C_0 of the injected signal (fraction of the batch; > 0). Fixed at 1 by default.
    C0,
    /// Retardation factor R (1.18) (> 0). Fixed at 1 by default: every law here depends on
    /// (V, D_∥, R) only through V/R and D_∥/R, so R cannot be fitted together with V and D_∥.
    R,
    /// First-order deposition rate K, 1/s (1.29).
    K,
    /// Zero-order production rate γ, 1/s in units of C (1.32).
    Gamma,
}

impl Param {
    /// Short name.
    pub fn name(self) -> &'static str {
        match self {
            Self::V => "V",
            Self::DPar => "D_par",
            Self::C0 => "C0",
            Self::R => "R",
            Self::K => "K",
            Self::Gamma => "gamma",
        }
    }
}

/// Which cumulative law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum ElutionLaw {
    /// (2.1) ≡ (1.39), pure diffusion about the mean time ⟨t⟩ = x/V (2.4):
    /// `C = (C₀/2)(1 + erf(V(t − ⟨t⟩)/(2√(D_∥⟨t⟩))))`. Bridgwater's single-particle law;
    /// assumes a Gaussian spread of arrival times of variance `2D_∥⟨t⟩/V²`.
    Diffusion,
    /// (1.28), the full form of (2.2) (Lominé 2007 §2.4 prints (2.2) without its first term; see
    /// docs/thesis.md, "(2.2) first term"):
    /// `C = (C₀/2)[erfc((x − Vt)/√(4D_∥t)) + e^{xV/D_∥} erfc((x + Vt)/√(4D_∥t))]`, the
    /// advection–dispersion equation (1.26) in a semi-infinite medium with a continuous
    /// injection at x = 0 (Van Genuchten & Alves 1982). With C₀ = 1 it is the inverse-Gaussian
    /// CDF of mean x/V and variance 2D_∥x/V³.
    Advection,
    /// (1.31), advection–dispersion with retardation R and first-order deposition K (1.29):
    /// `C = (C₀/2)[e^{x(V−β)/(2D)} erfc((Rx − βt)/√(4DRt)) + e^{x(V+β)/(2D)} erfc((Rx + βt)/√(4DRt))]`,
    /// `β = V√(1 + 4KD/V²)` (the H of (1.24) without its stray x; see docs/thesis.md, "(1.24)
    /// stray x"). Parameters V, D_∥, C₀, R, K. V, K and C₀ enter only through β and
    /// `C₀e^{xV/(2D)}`, so C₀ must be held (the default) for V and K to be determined.
    Deposition,
    /// (1.33) with the sign corrected ("−" before the last term, where Lominé 2007 §1.5.1 prints
    /// "+"; see docs/thesis.md, "(1.33) sign"), retardation R and zero-order production γ (1.32):
    /// `C = (C₀/2)[erfc(a) + e^{Vx/D} erfc(b)] + (γ/R)[t + (Rx−Vt)/(2V) erfc(a) − (Rx+Vt)/(2V) e^{Vx/D} erfc(b)]`,
    /// `a = (Rx−Vt)/√(4DRt)`, `b = (Rx+Vt)/√(4DRt)`. Parameters V, D_∥, C₀, R, γ.
    Production,
}

/// Values of every parameter a law may use (unused ones are ignored).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LawParams {
    /// V, m/s.
    pub v: f64,
    /// D_∥, m²/s.
    pub d_par: f64,
    /// C₀.
    pub c0: f64,
    /// R.
    pub r: f64,
    /// K, 1/s.
    pub k: f64,
    /// γ, 1/s.
    pub gamma: f64,
}

impl LawParams {
    /// V and D_∥ with C₀ = R = 1 and K = γ = 0.
    pub fn new(v: f64, d_par: f64) -> Self {
        Self {
            v,
            d_par,
            c0: 1.0,
            r: 1.0,
            k: 0.0,
            gamma: 0.0,
        }
    }

    /// The value of `p`.
    pub fn get(&self, p: Param) -> f64 {
        match p {
            Param::V => self.v,
            Param::DPar => self.d_par,
            Param::C0 => self.c0,
            Param::R => self.r,
            Param::K => self.k,
            Param::Gamma => self.gamma,
        }
    }

    /// Sets `p`.
    pub fn set(&mut self, p: Param, value: f64) {
        match p {
            Param::V => self.v = value,
            Param::DPar => self.d_par = value,
            Param::C0 => self.c0 = value,
            Param::R => self.r = value,
            Param::K => self.k = value,
            Param::Gamma => self.gamma = value,
        }
    }
}

impl ElutionLaw {
    /// Every law, for iteration.
    pub const ALL: [ElutionLaw; 4] = [
        Self::Diffusion,
        Self::Advection,
        Self::Deposition,
        Self::Production,
    ];

    /// Thesis equation number.
    pub fn equation(self) -> &'static str {
        match self {
            Self::Diffusion => "(2.1)",
            Self::Advection => "(1.28)",
            Self::Deposition => "(1.31)",
            Self::Production => "(1.33)",
        }
    }

    /// The parameters of this law, in the order used by fits.
    pub fn params(self) -> &'static [Param] {
        match self {
            Self::Diffusion | Self::Advection => &[Param::V, Param::DPar, Param::C0],
            Self::Deposition => &[Param::V, Param::DPar, Param::C0, Param::R, Param::K],
            Self::Production => &[Param::V, Param::DPar, Param::C0, Param::R, Param::Gamma],
        }
    }

    /// `C(t)` at depth `x` (m) for parameters `p`. NaN if a parameter is out of its domain.
    pub fn cumulative(self, x: f64, p: &LawParams, t: f64) -> f64 {
        let names = self.params();
        let mut v = [0.0; 5];
        for (slot, &q) in v.iter_mut().zip(names) {
            *slot = p.get(q);
        }
        let v = &v[..names.len()];
        eval(self, x, v, t, None, exp_peclet(self, x, v))
    }
}

impl ElutionLaw {
    /// The exit-time density `dC/dt` at `t` (s⁻¹), to compare a fit with a transit-time
    /// distribution (Fig 2.9): the pulse solution (1.27) for (1.28),
    /// `x/√(4πD_∥t³) exp(−(x − Vt)²/(4D_∥t))` times C₀; a central difference of
    /// [`ElutionLaw::cumulative`] for the other laws. 0 for `t ≤ 0`.
    pub fn density(self, x: f64, p: &LawParams, t: f64) -> f64 {
        if t <= 0.0 {
            return 0.0;
        }
        if self == Self::Advection {
            let (v, d) = (p.v, p.d_par);
            return p.c0 * x / (4.0 * std::f64::consts::PI * d * t.powi(3)).sqrt()
                * (-(x - v * t).powi(2) / (4.0 * d * t)).exp();
        }
        let h = 1e-5 * t;
        (self.cumulative(x, p, t + h) - self.cumulative(x, p, t - h)) / (2.0 * h)
    }
}

/// `e^{xV/D}` for (1.28) when it is safely representable (Pe ≤ 600), else NaN (use the
/// scaled form). Constant over a pass, so fits compute it once.
pub(crate) fn exp_peclet(law: ElutionLaw, x: f64, p: &[f64]) -> f64 {
    let pe = x * p[0] / p[1];
    if law == ElutionLaw::Advection && pe <= 600.0 {
        pe.exp()
    } else {
        f64::NAN
    }
}

/// Evaluates law `law` at `t` with parameters `p` in `law.params()` order; optionally the
/// analytic gradient (Diffusion and Advection) or a central-difference one (the others).
/// `exp_pe` is [`exp_peclet`] at `p`.
#[inline]
pub(crate) fn eval(
    law: ElutionLaw,
    x: f64,
    p: &[f64],
    t: f64,
    grad: Option<&mut [f64]>,
    exp_pe: f64,
) -> f64 {
    match law {
        ElutionLaw::Diffusion => diffusion(x, p, t, grad),
        ElutionLaw::Advection => advection(x, p, t, grad, exp_pe),
        ElutionLaw::Deposition => {
            if let Some(g) = grad {
                let scale = [p[0], p[1], p[2], p[3], p[0] / x];
                crate::levenberg_marquardt::numeric_grad(|q| deposition(x, q, t), p, &scale, g);
            }
            deposition(x, p, t)
        }
        ElutionLaw::Production => {
            if let Some(g) = grad {
                // γ is a rate of C: its scale is C₀ per transit time.
                let scale = [p[0], p[1], p[2], p[3], p[2] * p[0] / x];
                crate::levenberg_marquardt::numeric_grad(|q| production(x, q, t), p, &scale, g);
            }
            production(x, p, t)
        }
    }
}

#[inline]
fn zero_grad(grad: Option<&mut [f64]>) -> f64 {
    if let Some(g) = grad {
        g.iter_mut().for_each(|v| *v = 0.0);
    }
    0.0
}

/// (2.1): C = (C₀/2) erfc(−z), z = (Vt − x)√V / (2√(D x)).
#[inline]
fn diffusion(x: f64, p: &[f64], t: f64, grad: Option<&mut [f64]>) -> f64 {
    let (v, d, c0) = (p[0], p[1], p[2]);
    let z = (v * t - x) * v.sqrt() / (2.0 * (d * x).sqrt());
    let base = 0.5 * erfc(-z);
    if let Some(g) = grad {
        let dcdz = c0 * FRAC_1_SQRT_PI * (-z * z).exp();
        g[0] = dcdz * (t * v.sqrt() / (2.0 * (d * x).sqrt()) + z / (2.0 * v));
        g[1] = dcdz * (-z / (2.0 * d));
        g[2] = base;
    }
    c0 * base
}

/// (1.28) with analytic gradient. With `a = (x−Vt)/s`, `b = (x+Vt)/s`, `s = √(4Dt)`,
/// `T₂ = e^{xV/D} erfc(b) = e^{−a²} erfcx(b)`:
/// `∂C/∂V = (C₀/2)(x/D)T₂` (the erfc derivatives cancel) and
/// `∂C/∂D = (C₀/2)[2x e^{−a²}/(√π D s) − (xV/D²)T₂]`.
#[inline]
fn advection(x: f64, p: &[f64], t: f64, grad: Option<&mut [f64]>, exp_pe: f64) -> f64 {
    if t <= 0.0 {
        return zero_grad(grad);
    }
    let (v, d, c0) = (p[0], p[1], p[2]);
    let s = (4.0 * d * t).sqrt();
    let a = (x - v * t) / s;
    let b = (x + v * t) / s;
    // e^{Pe} erfc(b) directly while e^{Pe} is representable and erfc(b) has not underflowed
    // (saves two exponentials); otherwise the scaled form e^{−a²} erfcx(b).
    let direct = exp_pe.is_finite() && b < 26.0;
    let t2 = if direct {
        exp_pe * erfc(b)
    } else {
        (-a * a).exp() * erfcx(b)
    };
    let base = 0.5 * (erfc(a) + t2);
    if let Some(g) = grad {
        let e = (-a * a).exp();
        g[0] = 0.5 * c0 * (x / d) * t2;
        g[1] = 0.5 * c0 * (2.0 * x * e * FRAC_1_SQRT_PI / (d * s) - x * v / (d * d) * t2);
        g[2] = base;
    }
    c0 * base
}

/// (1.31) in stable form: the second term is `exp(x(V−β)/(2D) − a²) erfcx(b)`.
fn deposition(x: f64, p: &[f64], t: f64) -> f64 {
    if t <= 0.0 {
        return 0.0;
    }
    let (v, d, c0, r, k) = (p[0], p[1], p[2], p[3], p[4]);
    let kappa = 4.0 * k * d / (v * v);
    let root = (1.0 + kappa).sqrt();
    let beta = v * root;
    // V − β without cancellation.
    let v_minus_beta = -v * kappa / (1.0 + root);
    let s = (4.0 * d * r * t).sqrt();
    let a = (r * x - beta * t) / s;
    let b = (r * x + beta * t) / s;
    let lead = x * v_minus_beta / (2.0 * d);
    0.5 * c0 * (lead.exp() * erfc(a) + (lead - a * a).exp() * erfcx(b))
}

/// (1.33), sign-corrected, in stable form.
fn production(x: f64, p: &[f64], t: f64) -> f64 {
    if t <= 0.0 {
        return 0.0;
    }
    let (v, d, c0, r, gamma) = (p[0], p[1], p[2], p[3], p[4]);
    let s = (4.0 * d * r * t).sqrt();
    let a = (r * x - v * t) / s;
    let b = (r * x + v * t) / s;
    let ea = erfc(a);
    let t2 = (-a * a).exp() * erfcx(b);
    0.5 * c0 * (ea + t2)
        + gamma / r * (t + (r * x - v * t) / (2.0 * v) * ea - (r * x + v * t) / (2.0 * v) * t2)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Direct (unscaled) form of (1.28), valid at moderate Péclet numbers.
    fn advection_direct(x: f64, v: f64, d: f64, t: f64) -> f64 {
        let s = (4.0 * d * t).sqrt();
        0.5 * (erfc((x - v * t) / s) + (x * v / d).exp() * erfc((x + v * t) / s))
    }

    #[test]
    fn advection_matches_direct_form_and_inverse_gaussian() {
        let (x, v, d) = (0.16, 0.05, 2e-4); // Pe = 40
        for i in 1..200 {
            let t = i as f64 * 0.05;
            let p = LawParams::new(v, d);
            let c = ElutionLaw::Advection.cumulative(x, &p, t);
            assert!((c - advection_direct(x, v, d, t)).abs() < 1e-13, "t = {t}");
        }
        // Mean of the pdf: ∫(1 − C)dt = x/V.
        let n = 200_000;
        let dt = 40.0 / n as f64;
        let mean: f64 = (0..n)
            .map(|i| {
                1.0 - ElutionLaw::Advection.cumulative(
                    x,
                    &LawParams::new(v, d),
                    (i as f64 + 0.5) * dt,
                )
            })
            .sum::<f64>()
            * dt;
        assert!((mean - x / v).abs() < 1e-6 * x / v, "{mean}");
    }

    #[test]
    fn stable_at_huge_peclet() {
        let (x, v) = (0.2, 0.1);
        for pe in [1e2, 1e3, 1e4, 1e6] {
            let d = x * v / pe;
            let p = LawParams {
                k: 1e-3,
                gamma: 1e-3,
                ..LawParams::new(v, d)
            };
            let mut prev = 0.0;
            for i in 0..=400 {
                let t = i as f64 * 0.01;
                for law in ElutionLaw::ALL {
                    let c = law.cumulative(x, &p, t);
                    assert!(c.is_finite() && c >= -1e-15, "{law:?} Pe={pe} t={t}: {c}");
                }
                let c = ElutionLaw::Advection.cumulative(x, &p, t);
                assert!(c >= prev - 1e-15 && c <= 1.0 + 1e-12);
                prev = c;
            }
            // The front sits at t = x/V: half the batch is out there (to O(1/√Pe)).
            let mid = ElutionLaw::Advection.cumulative(x, &p, x / v);
            assert!((mid - 0.5).abs() < 2.0 / pe.sqrt(), "Pe={pe}: {mid}");
        }
    }

    #[test]
    fn density_is_the_derivative_of_the_curve() {
        let (x, p) = (0.16, LawParams::new(0.04, 2e-4));
        for law in ElutionLaw::ALL {
            // ∫₀ᵗ density = C(t) (midpoint rule).
            let (n, tmax) = (20_000, 6.0);
            let dt = tmax / n as f64;
            let integral: f64 = (0..n)
                .map(|i| law.density(x, &p, (i as f64 + 0.5) * dt))
                .sum::<f64>()
                * dt;
            // (2.1) is Gaussian in t: it already holds ½erfc(√Pe/2) at t = 0.
            let c = law.cumulative(x, &p, tmax) - law.cumulative(x, &p, 1e-300);
            assert!((integral - c).abs() < 1e-6, "{law:?}: {integral} vs {c}");
        }
    }

    #[test]
    fn general_laws_reduce_to_advection() {
        let (x, v, d) = (0.14, 0.07, 3e-4);
        let p = LawParams::new(v, d);
        for i in 1..100 {
            let t = i as f64 * 0.04;
            let c = ElutionLaw::Advection.cumulative(x, &p, t);
            assert!((ElutionLaw::Deposition.cumulative(x, &p, t) - c).abs() < 1e-13);
            assert!((ElutionLaw::Production.cumulative(x, &p, t) - c).abs() < 1e-13);
        }
    }

    #[test]
    fn retardation_is_a_rescaling() {
        // C(V, D, R, ·) = C(V/R, D/R, 1, ·/R): why R is fixed by default.
        let x = 0.1;
        let p = LawParams {
            r: 1.7,
            k: 0.05,
            gamma: 0.02,
            ..LawParams::new(0.06, 2e-4)
        };
        let q = LawParams {
            r: 1.0,
            v: p.v / p.r,
            d_par: p.d_par / p.r,
            k: p.k / p.r,
            gamma: p.gamma / p.r,
            c0: 1.0,
        };
        for law in [ElutionLaw::Deposition, ElutionLaw::Production] {
            for i in 1..60 {
                let t = i as f64 * 0.1;
                let (a, b) = (law.cumulative(x, &p, t), law.cumulative(x, &q, t));
                assert!((a - b).abs() < 1e-12, "{law:?} t={t}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn deposition_and_production_solve_their_pde() {
        // Finite-difference residual of R C_t = D C_xx − V C_x − K C + γ at interior points.
        let (v, d, r, k, g) = (0.05, 3e-4, 1.3, 0.2, 0.0);
        let check = |law: ElutionLaw, k: f64, g: f64| {
            let p = LawParams {
                r,
                k,
                gamma: g,
                ..LawParams::new(v, d)
            };
            let c = |x: f64, t: f64| law.cumulative(x, &p, t);
            let (hx, ht) = (1e-4, 1e-4);
            for &(x, t) in &[(0.05, 1.0), (0.1, 2.0), (0.08, 3.0)] {
                let ct = (c(x, t + ht) - c(x, t - ht)) / (2.0 * ht);
                let cx = (c(x + hx, t) - c(x - hx, t)) / (2.0 * hx);
                let cxx = (c(x + hx, t) - 2.0 * c(x, t) + c(x - hx, t)) / (hx * hx);
                let res = r * ct - (d * cxx - v * cx - k * c(x, t) + g);
                let scale = (r * ct).abs() + (v * cx).abs() + 1e-3;
                assert!(
                    res.abs() < 1e-4 * scale.max(1.0),
                    "{law:?} x={x} t={t}: {res}"
                );
            }
            // Boundary: C(0, t) = C₀.
            assert!((c(1e-12, 1.0) - 1.0).abs() < 1e-6);
        };
        check(ElutionLaw::Deposition, k, g);
        check(ElutionLaw::Production, 0.0, 0.03);
    }

    #[test]
    fn analytic_gradients_match_numeric() {
        let x = 0.16;
        for law in [ElutionLaw::Diffusion, ElutionLaw::Advection] {
            let p = [0.05, 2e-4, 0.9];
            for &t in &[0.5, 2.0, 3.2, 5.0, 9.0] {
                let mut g = [0.0; 3];
                let mut gn = [0.0; 3];
                eval(law, x, &p, t, Some(&mut g), exp_peclet(law, x, &p));
                crate::levenberg_marquardt::numeric_grad(
                    |q| eval(law, x, q, t, None, exp_peclet(law, x, q)),
                    &p,
                    &p,
                    &mut gn,
                );
                for j in 0..3 {
                    let scale = gn[j].abs().max(1e-8 * p[j].recip());
                    assert!(
                        (g[j] - gn[j]).abs() < 1e-5 * scale,
                        "{law:?} t={t} j={j}: {g:?} vs {gn:?}"
                    );
                }
            }
        }
    }
}
