//! Position (Störmer) Verlet, thesis (3.48)–(3.52); Verlet (1967).
//!
//! Summing the Taylor expansions (3.48) of x(t+dt) and (3.49) of x(t−dt) gives (3.50) and the
//! update (3.51)
//!
//! ```text
//! x(t+dt) = 2 x(t) − x(t−dt) + a(t) dt²,
//! ```
//!
//! with the central-difference velocity (3.52) `V(t) = (x(t+dt) − x(t−dt)) / 2dt + O(dt²)`.
//! The scheme is time-reversible (dt → −dt leaves (3.50) unchanged), its global error in
//! position is O(dt²) (Henrici 1962), and its long-time energy drift is low.
//!
//! # Storage
//! Instead of x(t−dt) the scheme keeps the displacement `d = x(t) − x(t−dt)`, which is (3.51)
//! rewritten as `x(t+dt) = x(t) + d + a dt²`. Keeping the difference rather than the old
//! position makes the state invariant under the engine's periodic wrapping of `pos` and keeps
//! one fewer large number in the cancellation.
//!
//! # Start-up
//! A freshly pushed particle has no x(−dt); at its first `correct` the scheme builds it from
//! (3.49) truncated at the acceleration term, `x(−dt) = x(0) − v(0) dt + a(0) dt²/2`, with the
//! acceleration actually evaluated at t = 0 (forces are evaluated at x(t) itself, so `predict` is
//! a no-op and the first `acc` is exactly a(0)).
//!
//! # Force-time velocity
//! (3.52) is known only one step late, but a dashpot needs V(t) before x(t+dt). The estimate
//! exposed in `st.vel` while forces are evaluated is `d/dt + a(t−dt) dt/2`, which is
//! O(dt²)-accurate. After `correct`, `st.vel` holds the same estimate for the new time.

use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::{IntegrateError, Integrator, State, check_columns};

/// Position (Störmer) Verlet, (3.51) with the start-up (3.49) and velocities (3.52).
/// Global order 2 (Verlet 1967; Allen & Tildesley 1987 §3.2.1).
///
/// Its saved state ([`Integrator::save`]) is the integrator itself: `d` and, with rotation, the
/// rotation-vector increments, NaN for particles that have not stepped yet.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Stormer<const ROT: bool> {
    /// x(t) − x(t−dt), m; NaN until the particle's first step.
    disp: Vec<DVec3>,
    /// Rotation-vector increment θ(t) − θ(t−dt), rad (rotation only).
    dtheta: Vec<DVec3>,
}

impl<const ROT: bool> Stormer<ROT> {
    /// An empty integrator.
    pub fn new() -> Self {
        Self {
            disp: Vec::new(),
            dtheta: Vec::new(),
        }
    }

    /// Turns the trajectory around: the state `(x(t), x(t−dt))` becomes `(x(t−dt), x(t))`, so
    /// that further steps retrace the past. Used to show time-reversibility to round-off; the
    /// velocity columns are negated as an estimate.
    pub fn reverse(&mut self, st: &mut State<'_>) {
        for ((x, d), v) in st.pos.iter_mut().zip(&mut self.disp).zip(st.vel.iter_mut()) {
            if d.is_nan() {
                *v = -*v;
                continue;
            }
            *x -= *d;
            *d = -*d;
            *v = -*v;
        }
        if ROT {
            for (t, w) in self.dtheta.iter_mut().zip(st.omega.iter_mut()) {
                if !t.is_nan() {
                    *t = -*t;
                }
                *w = -*w;
            }
        }
    }

    /// (3.51) on one channel: `x` is `None` for rotation (no orientation is kept).
    #[inline(always)]
    fn advance(x: Option<&mut DVec3>, v: &mut DVec3, d: &mut DVec3, a: DVec3, dt: f64) {
        if d.is_nan() {
            // (3.49): x(0) − x(−dt) = v(0) dt − a(0) dt²/2.
            *d = *v * dt - 0.5 * a * dt * dt;
        }
        let d_new = *d + a * (dt * dt);
        if let Some(x) = x {
            *x += d_new;
        }
        *d = d_new;
        *v = d_new / dt + a * (0.5 * dt);
    }
}

impl<const ROT: bool> Integrator for Stormer<ROT> {
    const NAME: &'static str = "stormer";
    const ROTATION: bool = ROT;
    const ORDER: u32 = 2;
    const FORCE_OFFSET: f64 = 0.0;
    type Saved = Self;

    fn len(&self) -> usize {
        self.disp.len()
    }

    fn push(&mut self, _acc0: DVec3, _alpha0: DVec3) {
        self.disp.push(DVec3::NAN);
        if ROT {
            self.dtheta.push(DVec3::NAN);
        }
    }

    fn swap_remove(&mut self, i: usize) {
        self.disp.swap_remove(i);
        if ROT {
            self.dtheta.swap_remove(i);
        }
    }

    fn clear(&mut self) {
        self.disp.clear();
        self.dtheta.clear();
    }

    fn permute(&mut self, order: &[usize]) {
        crate::gather(&mut self.disp, order);
        crate::gather(&mut self.dtheta, order);
    }

    fn save(&self) -> Self {
        self.clone()
    }

    fn load(&mut self, saved: Self) -> Result<(), IntegrateError> {
        check_columns::<Self>("dtheta", saved.disp.len(), saved.dtheta.len())?;
        *self = saved;
        Ok(())
    }

    #[inline]
    fn predict(&mut self, _st: &mut State<'_>, _dt: f64) {
        // Forces of (3.51) are evaluated at x(t) itself.
    }

    #[inline]
    fn correct(&mut self, st: &mut State<'_>, acc: &[DVec3], alpha: &[DVec3], dt: f64) {
        let n = self.disp.len();
        let (pos, vel, disp) = (&mut st.pos[..n], &mut st.vel[..n], &mut self.disp[..n]);
        let acc = &acc[..n];
        for i in 0..n {
            Self::advance(Some(&mut pos[i]), &mut vel[i], &mut disp[i], acc[i], dt);
        }
        if ROT {
            let (om, dth, al) = (&mut st.omega[..n], &mut self.dtheta[..n], &alpha[..n]);
            for i in 0..n {
                Self::advance(None, &mut om[i], &mut dth[i], al[i], dt);
            }
        }
    }
}
