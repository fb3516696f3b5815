//! Gear predictor–corrector for a second-order ODE (Gear 1971; Allen & Tildesley 1987 §3.2.2 and
//! Appendix E; Lominé 2007 §3.5.3).
//!
//! The `K`-value scheme (the thesis's "order" K) carries the scaled derivatives
//! `q_n = dt^n r^(n) / n!`, n = 0..K−1. One step:
//!
//! ```text
//! predict:  q_j^p = Σ_{m≥j} C(m, j) q_m                         (Taylor series, Pascal triangle)
//! forces:   a = F(r^p, r'^p) / m
//! error:    Δq_2 = (dt²/2) (a − r''^p)                          (3.53) scaled
//! correct:  q_n^c = q_n^p + C_n Δq_2
//! ```
//!
//! Lominé 2007 §3.5.3 prints the correction factors as 1, 1/dt, 2/dt², 3/dt³, 4/dt⁴; that is a
//! misprint (see docs/thesis.md, "Gear factorials"): the correct factors are n!/dt^n, which the
//! scaled form above uses implicitly.
//!
//! Coefficients C_n for a second-order ODE (Gear 1971, Allen & Tildesley Table E.1, thesis):
//!
//! | K | C_0 | C_1 | C_2 | C_3 | C_4 | C_5 |
//! |---|---|---|---|---|---|---|
//! | 3 | 0 | 1 | 1 | | | |
//! | 4 | 1/6 | 5/6 | 1 | 1/3 | | |
//! | 5 | 19/120 | 3/4 | 1 | 1/2 | 1/12 | |
//! | 6 | 3/20 | 251/360 | 1 | 11/18 | 1/6 | 1/60 |
//!
//! # Convergence order
//! K counts the values kept, not the convergence order. Neither the thesis nor Allen & Tildesley
//! state a global order for these coefficient sets, so [`Integrator::ORDER`] is the global order
//! of positions that the tests measure on the harmonic oscillator (sup-norm error over ten
//! periods/2π, four halvings of dt, `crates/harness/tests/integrators_order.rs`):
//!
//! | K | velocity-independent force, exact start-up ([`Gear::push_with_derivatives`]) | start-up with r''' = … = 0 ([`Integrator::push`]) | linear dashpot `−c r'` |
//! |---|---|---|---|
//! | 3 | 2 | 2 | 2 |
//! | 4 | 4 | 4 | 2 |
//! | 5 | 5 | 4 | 2 |
//! | 6 | 6 | 4 | 2 |
//!
//! Two lessons for DEM: (i) a zero start-up of the higher derivatives is a one-off O(dt⁴) error
//! in the Nordsieck vector that caps the order at 4, and every contact onset is such an event
//! (the force jumps in its derivatives, Tuley et al. 2010; Danby et al. 2013); (ii) the
//! coefficients are those for r'' = f(r); with a velocity-dependent force the scheme is only
//! second order, like velocity Verlet.
//!
//! # Force-time velocity
//! The forces see the predicted velocity r'^p, a Taylor extrapolation of order K − 2 — the main
//! reason Gear schemes resolve a dashpot better than velocity Verlet at equal dt, up to the
//! contact-onset discontinuity, across which higher derivatives are wrong (Tuley et al. 2010).
//!
//! # Rotation
//! With `ROT = true` the same scheme integrates ω as the first derivative of an implicit
//! rotation vector whose value is never needed for spheres: q_1 = ω dt, q_2 = ω' dt²/2, …
//!
//! # Time step changes
//! The stored q_n are scaled with the dt of the last step; when `dt` changes they are rescaled
//! by (dt_new/dt_old)^n before predicting (exact for the polynomial the scheme carries).

use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::{IntegrateError, Integrator, State, check_columns};

/// Binomial coefficients C(m, j) for m, j < 6.
const BINOM: [[f64; 6]; 6] = [
    [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [1.0, 1.0, 0.0, 0.0, 0.0, 0.0],
    [1.0, 2.0, 1.0, 0.0, 0.0, 0.0],
    [1.0, 3.0, 3.0, 1.0, 0.0, 0.0],
    [1.0, 4.0, 6.0, 4.0, 1.0, 0.0],
    [1.0, 5.0, 10.0, 10.0, 5.0, 1.0],
];

/// Corrector coefficients C_0..C_5 of the `k`-value scheme (the table of Lominé 2007 §3.5.3).
pub const fn coefficients(k: usize) -> [f64; 6] {
    match k {
        3 => [0.0, 1.0, 1.0, 0.0, 0.0, 0.0],
        4 => [1.0 / 6.0, 5.0 / 6.0, 1.0, 1.0 / 3.0, 0.0, 0.0],
        5 => [19.0 / 120.0, 3.0 / 4.0, 1.0, 1.0 / 2.0, 1.0 / 12.0, 0.0],
        6 => [
            3.0 / 20.0,
            251.0 / 360.0,
            1.0,
            11.0 / 18.0,
            1.0 / 6.0,
            1.0 / 60.0,
        ],
        _ => panic!("Gear order must be 3, 4, 5 or 6"),
    }
}

/// Higher scaled derivatives q_2..q_{K−1} of one particle (unused tail entries stay zero).
type Higher = [DVec3; 4];

/// `K`-value Gear predictor–corrector, K ∈ {3, 4, 5, 6}; see the module docs.
///
/// Its saved state ([`Integrator::save`]) is the integrator itself: the scaled higher
/// derivatives and the dt they are scaled with.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Gear<const K: usize, const ROT: bool> {
    /// q_2..q_{K−1} of translation, scaled with `scale`.
    q: Vec<Higher>,
    /// q_2..q_{K−1} of rotation (rotation only).
    qr: Vec<Higher>,
    /// The dt the stored derivatives are scaled with (1 before the first step).
    scale: f64,
}

impl<const K: usize, const ROT: bool> Default for Gear<K, ROT> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const K: usize, const ROT: bool> Gear<K, ROT> {
    const C: [f64; 6] = coefficients(K);

    /// An empty integrator. `K` outside 3..=6 fails to compile.
    pub fn new() -> Self {
        const { assert!(K >= 3 && K <= 6, "Gear order K must be 3, 4, 5 or 6") };
        Self {
            q: Vec::new(),
            qr: Vec::new(),
            scale: 1.0,
        }
    }

    /// Appends a particle whose higher derivatives are known: `d = [r'', r''', r'''', r^(5)]`
    /// (m/s², m/s³, …) and `dr` the same for ω (`[ω', ω'', ω''', ω'''']`, rotation only).
    /// Entries beyond the scheme's K − 1 are ignored. With exact derivatives the start-up error
    /// vanishes; [`Integrator::push`] sets the derivatives above r'' to zero, an O(dt³) error in
    /// q_3 that limits the measured global order on smooth problems.
    pub fn push_with_derivatives(&mut self, d: [DVec3; 4], dr: [DVec3; 4]) {
        let mut f = [0.0; 4];
        let mut fact = 2.0;
        for m in 0..4 {
            f[m] = self.scale.powi(m as i32 + 2) / fact;
            fact *= (m + 3) as f64;
        }
        let scaled = |d: [DVec3; 4]| {
            let mut h = [DVec3::ZERO; 4];
            for m in 0..K - 2 {
                h[m] = d[m] * f[m];
            }
            h
        };
        self.q.push(scaled(d));
        if ROT {
            self.qr.push(scaled(dr));
        }
    }

    /// Rescales the stored derivatives from `self.scale` to `dt`.
    #[cold]
    fn rescale(&mut self, dt: f64) {
        let r = dt / self.scale;
        let mut f = [1.0; 4];
        for m in 0..4 {
            f[m] = r.powi(m as i32 + 2);
        }
        for h in self.q.iter_mut().chain(self.qr.iter_mut()) {
            for m in 0..4 {
                h[m] *= f[m];
            }
        }
        self.scale = dt;
    }

    /// Pascal-triangle prediction of one channel; `x` is `None` for rotation.
    #[inline(always)]
    fn predict_one(x: Option<&mut DVec3>, v: &mut DVec3, h: &mut Higher, dt: f64) {
        let mut q = [DVec3::ZERO; 6];
        let first = if x.is_some() { 0 } else { 1 };
        if let Some(x) = &x {
            q[0] = **x;
        }
        q[1] = *v * dt;
        q[2..K].copy_from_slice(&h[..K - 2]);
        for j in first..K - 1 {
            let mut s = q[j];
            for m in j + 1..K {
                s += BINOM[m][j] * q[m];
            }
            q[j] = s;
        }
        if let Some(x) = x {
            *x = q[0];
        }
        *v = q[1] / dt;
        h[..K - 2].copy_from_slice(&q[2..K]);
    }

    /// Correction of one channel with the acceleration `a` evaluated at the prediction.
    #[inline(always)]
    fn correct_one(x: Option<&mut DVec3>, v: &mut DVec3, h: &mut Higher, a: DVec3, dt: f64) {
        let d = a * (0.5 * dt * dt) - h[0];
        if let Some(x) = x {
            *x += Self::C[0] * d;
        }
        *v += d * (Self::C[1] / dt);
        for m in 2..K {
            h[m - 2] += Self::C[m] * d;
        }
    }
}

impl<const K: usize, const ROT: bool> Integrator for Gear<K, ROT> {
    const NAME: &'static str = match K {
        3 => "gear3",
        4 => "gear4",
        5 => "gear5",
        _ => "gear6",
    };
    const ROTATION: bool = ROT;
    const ORDER: u32 = match K {
        3 => 2,
        4 => 4,
        5 => 5,
        _ => 6,
    };
    type Saved = Self;

    fn len(&self) -> usize {
        self.q.len()
    }

    fn in_free_flight(&self, i: usize, gravity: DVec3, omega: DVec3) -> bool {
        // The prediction of a parabola has q_2 = g dt²/2 and zero higher derivatives; after a
        // contact the corrector leaves transients that decay geometrically. Below 1e-12 of
        // the parabola's own terms, dropping them changes positions by less than round-off.
        let s2 = 0.5 * self.scale * self.scale;
        let tol = 1e-12 * (gravity * s2).length();
        let h = &self.q[i];
        if (h[0] - gravity * s2).length() > tol || h[1..K - 2].iter().any(|d| d.length() > tol) {
            return false;
        }
        if ROT {
            let tol_r = 1e-12 * omega.length() * self.scale;
            if self.qr[i][..K - 2].iter().any(|d| d.length() > tol_r) {
                return false;
            }
        }
        true
    }

    fn push(&mut self, acc0: DVec3, alpha0: DVec3) {
        let s2 = 0.5 * self.scale * self.scale;
        self.q
            .push([acc0 * s2, DVec3::ZERO, DVec3::ZERO, DVec3::ZERO]);
        if ROT {
            self.qr
                .push([alpha0 * s2, DVec3::ZERO, DVec3::ZERO, DVec3::ZERO]);
        }
    }

    fn swap_remove(&mut self, i: usize) {
        self.q.swap_remove(i);
        if ROT {
            self.qr.swap_remove(i);
        }
    }

    fn clear(&mut self) {
        self.q.clear();
        self.qr.clear();
    }

    fn permute(&mut self, order: &[usize]) {
        crate::gather(&mut self.q, order);
        crate::gather(&mut self.qr, order);
    }

    fn save(&self) -> Self {
        self.clone()
    }

    fn load(&mut self, saved: Self) -> Result<(), IntegrateError> {
        check_columns::<Self>("qr", saved.q.len(), saved.qr.len())?;
        if !(saved.scale.is_finite() && saved.scale > 0.0) {
            return Err(IntegrateError::BadState {
                scheme: Self::NAME,
                detail: format!(
                    "derivative scale dt = {:e} s must be finite and > 0",
                    saved.scale
                ),
            });
        }
        // Entries beyond q_{K-1} are never written: non-zero ones mean another K wrote the state.
        let n = saved.q.len();
        let tail = saved
            .q
            .iter()
            .chain(&saved.qr)
            .position(|h| h[K - 2..].iter().any(|d| *d != DVec3::ZERO));
        if let Some(i) = tail.map(|i| i % n) {
            return Err(IntegrateError::BadState {
                scheme: Self::NAME,
                detail: format!(
                    "particle {i} carries derivatives beyond q_{} (state of a higher-order scheme)",
                    K - 1
                ),
            });
        }
        *self = saved;
        Ok(())
    }

    #[inline]
    fn predict(&mut self, st: &mut State<'_>, dt: f64) {
        if dt != self.scale {
            self.rescale(dt);
        }
        let n = self.q.len();
        let (pos, vel, q) = (&mut st.pos[..n], &mut st.vel[..n], &mut self.q[..n]);
        for i in 0..n {
            Self::predict_one(Some(&mut pos[i]), &mut vel[i], &mut q[i], dt);
        }
        if ROT {
            let (om, qr) = (&mut st.omega[..n], &mut self.qr[..n]);
            for i in 0..n {
                Self::predict_one(None, &mut om[i], &mut qr[i], dt);
            }
        }
    }

    #[inline]
    fn correct(&mut self, st: &mut State<'_>, acc: &[DVec3], alpha: &[DVec3], dt: f64) {
        let n = self.q.len();
        let (pos, vel, q, acc) = (
            &mut st.pos[..n],
            &mut st.vel[..n],
            &mut self.q[..n],
            &acc[..n],
        );
        for i in 0..n {
            Self::correct_one(Some(&mut pos[i]), &mut vel[i], &mut q[i], acc[i], dt);
        }
        if ROT {
            let (om, qr, al) = (&mut st.omega[..n], &mut self.qr[..n], &alpha[..n]);
            for i in 0..n {
                Self::correct_one(None, &mut om[i], &mut qr[i], al[i], dt);
            }
        }
    }
}
