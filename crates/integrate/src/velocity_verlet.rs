//! Velocity Verlet (Swope et al. 1982): the velocity form of (3.51).
//!
//! ```text
//! predict:  v(t+dt/2) = v(t) + a(t) dt/2;   x(t+dt) = x(t) + v(t+dt/2) dt
//! correct:  v(t+dt)   = v(t+dt/2) + a(t+dt) dt/2
//! ```
//!
//! Positions are those of (3.51) and the corrected velocities those of (3.52) (the two forms
//! are algebraically equivalent for velocity-independent forces; a test checks this against
//! [`crate::Stormer`]). Global order 2.
//!
//! # Force-time velocity
//! a(t+dt) is evaluated at x(t+dt), but v(t+dt) needs a(t+dt). Two estimates, chosen by a
//! zero-sized type parameter:
//! - [`HalfStep`]: the half-step velocity v(t+dt/2), what LAMMPS/LIGGGHTS-style codes hand to
//!   the pair styles. It lags by dt/2, an O(dt) error: with a linear dashpot at e_n = 0.5 and
//!   dt = t_c/100 the restitution misses (3.32) by about 1e-3.
//! - [`FullStep`]: `v(t) + a(t) dt`, first-order Taylor, O(dt²).

use std::marker::PhantomData;

use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::{IntegrateError, Integrator, State, check_columns};

/// Which velocity velocity Verlet exposes at force time.
pub trait VelocityEstimate: Copy + Default + std::fmt::Debug + Send {
    /// Report name of the scheme.
    const NAME: &'static str;
    /// `true`: `v(t) + a(t) dt`; `false`: `v(t + dt/2)`.
    const FULL: bool;
}

/// Expose the half-step velocity v(t+dt/2) at force time (O(dt) lag).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct HalfStep;

/// Expose `v(t) + a(t) dt` at force time (O(dt²)).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FullStep;

impl VelocityEstimate for HalfStep {
    const NAME: &'static str = "vv-half";
    const FULL: bool = false;
}

impl VelocityEstimate for FullStep {
    const NAME: &'static str = "vv-full";
    const FULL: bool = true;
}

/// Velocity Verlet (Swope et al. 1982; Allen & Tildesley 1987 §3.2.1), global order 2, with the
/// force-time velocity estimate `E`.
///
/// Its saved state ([`Integrator::save`]) is the integrator itself: the last accelerations.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct VelocityVerlet<E: VelocityEstimate, const ROT: bool> {
    /// a(t), m/s².
    acc: Vec<DVec3>,
    /// Angular acceleration at t, rad/s² (rotation only).
    alpha: Vec<DVec3>,
    #[serde(skip)]
    _e: PhantomData<E>,
}

impl<E: VelocityEstimate, const ROT: bool> VelocityVerlet<E, ROT> {
    /// An empty integrator.
    pub fn new() -> Self {
        Self {
            acc: Vec::new(),
            alpha: Vec::new(),
            _e: PhantomData,
        }
    }
}

#[inline(always)]
fn kick_drift(x: Option<&mut DVec3>, v: &mut DVec3, a: DVec3, dt: f64, full: bool) {
    let half = *v + a * (0.5 * dt);
    if let Some(x) = x {
        *x += half * dt;
    }
    *v = if full { half + a * (0.5 * dt) } else { half };
}

#[inline(always)]
fn kick(v: &mut DVec3, a_old: &mut DVec3, a: DVec3, dt: f64, full: bool) {
    let half = if full { *v - *a_old * (0.5 * dt) } else { *v };
    *v = half + a * (0.5 * dt);
    *a_old = a;
}

impl<E: VelocityEstimate, const ROT: bool> Integrator for VelocityVerlet<E, ROT> {
    const NAME: &'static str = E::NAME;
    const ROTATION: bool = ROT;
    const ORDER: u32 = 2;
    type Saved = Self;

    fn len(&self) -> usize {
        self.acc.len()
    }

    fn in_free_flight(&self, i: usize, gravity: DVec3, _omega: DVec3) -> bool {
        // a(t) = g makes the next half-kick and drift those of the parabola; with α = 0 the
        // spin stays constant.
        self.acc[i] == gravity && (!ROT || self.alpha[i] == DVec3::ZERO)
    }

    fn push(&mut self, acc0: DVec3, alpha0: DVec3) {
        self.acc.push(acc0);
        if ROT {
            self.alpha.push(alpha0);
        }
    }

    fn swap_remove(&mut self, i: usize) {
        self.acc.swap_remove(i);
        if ROT {
            self.alpha.swap_remove(i);
        }
    }

    fn clear(&mut self) {
        self.acc.clear();
        self.alpha.clear();
    }

    fn permute(&mut self, order: &[usize]) {
        crate::gather(&mut self.acc, order);
        crate::gather(&mut self.alpha, order);
    }

    fn save(&self) -> Self {
        self.clone()
    }

    fn load(&mut self, saved: Self) -> Result<(), IntegrateError> {
        check_columns::<Self>("alpha", saved.acc.len(), saved.alpha.len())?;
        *self = saved;
        Ok(())
    }

    #[inline]
    fn predict(&mut self, st: &mut State<'_>, dt: f64) {
        let n = self.acc.len();
        let (pos, vel, acc) = (&mut st.pos[..n], &mut st.vel[..n], &self.acc[..n]);
        for i in 0..n {
            kick_drift(Some(&mut pos[i]), &mut vel[i], acc[i], dt, E::FULL);
        }
        if ROT {
            let (om, al) = (&mut st.omega[..n], &self.alpha[..n]);
            for i in 0..n {
                kick_drift(None, &mut om[i], al[i], dt, E::FULL);
            }
        }
    }

    #[inline]
    fn correct(&mut self, st: &mut State<'_>, acc: &[DVec3], alpha: &[DVec3], dt: f64) {
        let n = self.acc.len();
        let (vel, old, acc) = (&mut st.vel[..n], &mut self.acc[..n], &acc[..n]);
        for i in 0..n {
            kick(&mut vel[i], &mut old[i], acc[i], dt, E::FULL);
        }
        if ROT {
            let (om, old, al) = (&mut st.omega[..n], &mut self.alpha[..n], &alpha[..n]);
            for i in 0..n {
                kick(&mut om[i], &mut old[i], al[i], dt, E::FULL);
            }
        }
    }
}
