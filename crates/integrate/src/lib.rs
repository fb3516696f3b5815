//! tamis-integrate: time integrators over struct-of-arrays particle state (Lominé 2007 §3.5.3).
//!
//! # How an engine drives an integrator
//! One step of length `dt` is split around the force evaluation:
//!
//! ```text
//! integ.predict(&mut state, dt);          // moves pos/vel (and omega) to the force point
//! /* engine: acc[i] = F_i/m_i, alpha[i] = T_i/I_i from state.pos, state.vel, state.omega */
//! integ.correct(&mut state, &acc, &alpha, dt);  // state is now the state at t + dt
//! ```
//!
//! The engine owns positions, velocities and angular velocities (the columns of
//! `tamis_core::Particles`) and lends them through [`State`]; each scheme owns the extra columns
//! it needs (previous accelerations for Verlet, higher derivatives for Gear), and keeps them in
//! step with the engine's columns through [`Integrator::push`] and [`Integrator::swap_remove`].
//! For checkpoints, [`Integrator::save`] exports those columns (every scheme's saved state is the
//! scheme itself, serde-serialisable) and [`Integrator::load`] validates and puts them back, so a
//! restarted run continues bit for bit.
//!
//! **The velocity seen by the forces matters.** Between `predict` and `correct`, `state.vel`
//! holds the scheme's estimate of the velocity at the force-evaluation time, which is what a
//! velocity-dependent force (a dashpot, (3.26)) uses. Each scheme documents its estimate and its
//! error order; the accuracy sweep (`cargo xtask accuracy`, `docs/accuracy/contact.md`) measures
//! what it does to the restitution coefficient.
//!
//! # Schemes (a file each)
//! | type | thesis | force-time velocity | global order (measured in tests) |
//! |---|---|---|---|
//! | [`Stormer`] | (3.51) position Verlet, velocity (3.52), start-up from x(−dt) (3.49) | `(x_n − x_{n−1})/dt + a_{n−1} dt/2`, O(dt²) | 2 |
//! | [`VelocityVerlet`] with [`HalfStep`] | velocity form of (3.51) | `v_{n−1/2}`, O(dt) lag | 2 (1 in the dashpot) |
//! | [`VelocityVerlet`] with [`FullStep`] | velocity form of (3.51) | `v_{n−1} + a_{n−1} dt`, O(dt²) | 2 |
//! | [`Gear`]`<K>`, K = 3..6 | Gear predictor–corrector, coefficients of Lominé 2007 §3.5.3 | predicted `r'^p` | 2, 4, 5, 6 for K = 3, 4, 5, 6 with velocity-independent forces and exact start-up; 2 with a dashpot (see [`gear`]) |
//!
//! Rotation is a `const ROT: bool` parameter of every scheme: with `ROT = false` the angular
//! columns are empty and every rotational branch folds away at compile time. Spheres need no
//! orientation, so rotation integrates only ω (as the "velocity" of an implicit rotation
//! vector, the same scheme as translation, which is what the thesis means by "the same
//! principle applies to the angular velocity").
//!
//! # Engine default
//! [`EngineDefault`] = `Gear<4, ROT>` at dt = t_c/100 (the thesis step). From the sweep in
//! `docs/accuracy/contact.md` (`cargo xtask accuracy`: five normal laws, dt/t_c from 1/10 to
//! 1/400, 16 contact-onset phases each):
//! - at t_c/100 its worst bias over the five laws is 3.6e-4 in e_n and 1.7e-4 in t_c (relative);
//!   velocity Verlet with the half-step velocity is biased by 1.3e-3 in e_n and 7e-3 in t_c, and
//!   Störmer by 5.5e-4 in e_n;
//! - at t_c/10 its e_n bias on the LSD is 2.9e-3 against 2.1e-2 for Störmer, while K = 5, 6
//!   become erratic with strong damping (bias up to 0.2);
//! - it costs about 34 ns per contact-step in the two-body bench against 22 ns for Störmer
//!   (`cargo bench -p tamis-harness --bench integrators`, shared machine), negligible next to
//!   the engine's contact search.
//!
//! Every scheme has the same per-collision spread (≈ 5e-3 in e_n at e_n = 0.5, t_c/100): the
//! dashpot's force jump at the contact onset is an O(dt) impulse error whose sign depends on where
//! in a step the contact starts; it averages out over collisions. For long elastic runs prefer
//! [`Stormer`] (symplectic, no energy drift).
//!
//! # References
//! - L. Verlet (1967), Phys. Rev. 159:98 — the position (Störmer) form (3.51).
//! - W. C. Swope, H. C. Andersen, P. H. Berens, K. R. Wilson (1982), J. Chem. Phys. 76:637 —
//!   the velocity form.
//! - C. W. Gear (1971), *Numerical initial value problems in ordinary differential equations*,
//!   Prentice-Hall — the predictor–corrector.
//! - M. P. Allen, D. J. Tildesley (1987), *Computer simulation of liquids*, OUP, §3.2 and
//!   Appendix E — coefficient tables and the properties of both families.

#![warn(missing_docs)]

use glam::DVec3;
use serde::Serialize;
use serde::de::DeserializeOwned;
use tamis_core::CoreError;
use thiserror::Error;

pub mod gear;
pub mod stormer;
pub mod velocity_verlet;

pub use gear::Gear;
pub use stormer::Stormer;
pub use velocity_verlet::{FullStep, HalfStep, VelocityEstimate, VelocityVerlet};

/// The engine default: 4-value Gear predictor–corrector (see the crate docs and
/// `docs/accuracy/contact.md`; the thesis does not say which integrator it used, see
/// docs/thesis.md, "MD integrator").
pub type EngineDefault<const ROT: bool> = Gear<4, ROT>;

/// Errors of this crate.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum IntegrateError {
    /// A saved state ([`Integrator::load`]) is inconsistent with the scheme.
    #[error("{scheme} integrator state cannot be loaded: {detail}")]
    BadState {
        /// The scheme's [`Integrator::NAME`].
        scheme: &'static str,
        /// What is wrong.
        detail: String,
    },
    /// A parameter check of the shared model failed: a time step too large for the contact
    /// ([`CoreError::TimeStepTooLarge`]) or not a positive number.
    #[error(transparent)]
    Core(#[from] CoreError),
}

/// Checks that a time step resolves the shortest contact: `0 < dt <= t_c / 10`.
///
/// The thesis uses dt = t_c/100 (Lominé 2007 §3.5.3); beyond t_c/10 a contact is resolved by fewer than ten
/// steps and no scheme here keeps e_n within a few per cent (see `docs/accuracy/contact.md`).
/// The check itself is [`tamis_core::check_time_step`]; this keeps the crate's own entry point.
///
/// # Errors
/// [`IntegrateError::Core`] holding [`CoreError::TimeStepTooLarge`] naming `dt`, `t_c/10` and
/// `t_c`, or [`CoreError::NotFinite`] / [`CoreError::NotPositive`] naming `"dt"` or `"t_c"`.
pub fn check_time_step(dt: f64, t_c: f64) -> Result<(), IntegrateError> {
    Ok(tamis_core::check_time_step(dt, t_c)?)
}

/// `v` reordered so that `v[k]` becomes the old `v[order[k]]`; an empty column (rotation off)
/// stays empty.
pub(crate) fn gather<T: Copy>(v: &mut Vec<T>, order: &[usize]) {
    if !v.is_empty() {
        *v = order.iter().map(|&i| v[i]).collect();
    }
}

/// Checks that a rotation column has the length `ROTATION` implies (`n`, or 0 without rotation).
pub(crate) fn check_columns<I: Integrator>(
    column: &'static str,
    n: usize,
    rot_len: usize,
) -> Result<(), IntegrateError> {
    let want = if I::ROTATION { n } else { 0 };
    if rot_len == want {
        Ok(())
    } else {
        Err(IntegrateError::BadState {
            scheme: I::NAME,
            detail: format!(
                "rotation column {column} has {rot_len} entries, expected {want} for {n} particles with rotation {}",
                I::ROTATION
            ),
        })
    }
}

/// The engine's kinematic columns lent to an integrator for one call.
///
/// All slices have the integrator's [`Integrator::len`]. `omega` is read only when the scheme's
/// `ROT` is `true`; pass `&mut []` otherwise.
#[derive(Debug)]
pub struct State<'a> {
    /// Centres, m.
    pub pos: &'a mut [DVec3],
    /// Velocities, m/s. Between `predict` and `correct`: the scheme's force-time estimate.
    pub vel: &'a mut [DVec3],
    /// Angular velocities, rad/s (rotation only; between `predict` and `correct`: the estimate).
    pub omega: &'a mut [DVec3],
}

impl<'a> State<'a> {
    /// Translation-only view.
    pub fn translation(pos: &'a mut [DVec3], vel: &'a mut [DVec3]) -> Self {
        Self {
            pos,
            vel,
            omega: &mut [],
        }
    }
}

/// A time integrator over struct-of-arrays state. See the crate docs for the call sequence.
///
/// Kernels are infallible and allocation-free; `dt` is validated once by the caller with
/// [`check_time_step`]. `Clone` so a prepared state can be replayed (benchmarks, restarts).
///
/// # Checkpoints
/// [`Integrator::save`] exports everything the scheme keeps besides the engine's columns
/// (previous displacements, accelerations, higher derivatives, the dt they are scaled with) as
/// a serialisable [`Integrator::Saved`]; [`Integrator::load`] puts it back. Saving after a
/// `correct`, storing the engine's columns alongside, and loading both into a fresh integrator
/// and engine continues the run bit for bit (with a bit-exact format such as bincode). Neither
/// touches the hot loop.
pub trait Integrator: Clone + Send {
    /// Short name used in reports ("stormer", "vv-half", "gear4"…).
    const NAME: &'static str;
    /// Whether the angular velocity is integrated.
    const ROTATION: bool;
    /// Theoretical global order of accuracy of positions for a smooth force, as stated in the
    /// scheme's docs (measured in the tests).
    const ORDER: u32;
    /// Where in the step the forces are evaluated, as a fraction of `dt` after the start of the
    /// step: 1 for schemes that predict to t + dt (velocity Verlet, Gear), 0 for Störmer (3.51),
    /// which evaluates a(t) at x(t). Used to time-stamp force samples.
    const FORCE_OFFSET: f64 = 1.0;

    /// The scheme's complete internal state; every scheme here saves itself.
    type Saved: Clone + std::fmt::Debug + Serialize + DeserializeOwned;

    /// Number of particles the integrator carries state for.
    fn len(&self) -> usize;

    /// Whether it carries none.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Appends a particle (the engine appends to its own columns at the same time). `acc0` and
    /// `alpha0` are the best-known initial accelerations (m/s², rad/s²), e.g. gravity for a
    /// particle released in free flight; the schemes use them for their start-up (x(−dt) for
    /// Störmer (3.49), r'' for Gear). `alpha0` is ignored without rotation.
    fn push(&mut self, acc0: DVec3, alpha0: DVec3);

    /// Removes particle `i`, moving the last one into its place, like `Vec::swap_remove` on the
    /// engine's columns.
    fn swap_remove(&mut self, i: usize);

    /// Drops all particles.
    fn clear(&mut self);

    /// Reorders the particles like the engine's columns: new index `k` holds old particle
    /// `order[k]` (`order` is a permutation of `0..len`; the engine sorts particles along a
    /// space-filling curve for memory locality). Between steps only.
    ///
    /// # Panics
    /// If `order` holds an index `>= len` (an engine-internal call: the engine builds `order`
    /// by sorting its own indices, never from user input).
    fn permute(&mut self, order: &[usize]);

    /// Exports the complete state (see the trait docs), between steps.
    fn save(&self) -> Self::Saved;

    /// Replaces the whole state by `saved` (as written by [`Integrator::save`] of the same
    /// scheme, possibly decoded from bytes). The caller checks that [`Integrator::len`] then
    /// matches its own columns.
    ///
    /// # Errors
    /// [`IntegrateError::BadState`] when `saved` is inconsistent with the scheme (rotation
    /// columns, Gear's order or scale); `self` is then unchanged.
    fn load(&mut self, saved: Self::Saved) -> Result<(), IntegrateError>;

    /// First half of a step: brings `st.pos`, `st.vel` (and `st.omega`) to the point at which
    /// the forces of this step are evaluated.
    fn predict(&mut self, st: &mut State<'_>, dt: f64);

    /// Second half: `acc[i]` (m/s²) and `alpha[i]` (rad/s², rotation only; pass `&[]`
    /// otherwise) are the accelerations evaluated at the predicted state; afterwards `st` holds
    /// the state at `t + dt`.
    fn correct(&mut self, st: &mut State<'_>, acc: &[DVec3], alpha: &[DVec3], dt: f64);

    /// Whether particle `i`, from now on under the constant acceleration `gravity` alone (no
    /// torque), steps along the closed-form parabola of its current position and velocity,
    /// with constant angular velocity `omega`, to round-off. An engine may then hold the
    /// particle as that parabola and later hand it back with `push(gravity, 0)`; the trajectory
    /// is the one the scheme would have stepped (multi-rate stepping, `tamis-soft`).
    ///
    /// Velocity Verlet is exact on a parabola once its stored acceleration is `gravity`; Gear
    /// once its higher derivatives have decayed below 1e-12 of the parabola's; Störmer keeps
    /// a lagging velocity estimate and answers no (the default: the particle stays stepped).
    fn in_free_flight(&self, i: usize, gravity: DVec3, omega: DVec3) -> bool {
        let _ = (i, gravity, omega);
        false
    }
}

/// Runtime choice of scheme, for scene descriptions and reports; matched once at the top of a
/// run, which then calls a monomorphic loop (see [`with_scheme`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Scheme {
    /// [`Stormer`].
    Stormer,
    /// [`VelocityVerlet`]`<HalfStep>`.
    VelocityVerletHalf,
    /// [`VelocityVerlet`]`<FullStep>`.
    VelocityVerletFull,
    /// [`Gear`]`<3>`.
    Gear3,
    /// [`Gear`]`<4>`.
    Gear4,
    /// [`Gear`]`<5>`.
    Gear5,
    /// [`Gear`]`<6>`.
    Gear6,
}

impl Scheme {
    /// Every scheme, in report order.
    pub const ALL: [Scheme; 7] = [
        Scheme::Stormer,
        Scheme::VelocityVerletHalf,
        Scheme::VelocityVerletFull,
        Scheme::Gear3,
        Scheme::Gear4,
        Scheme::Gear5,
        Scheme::Gear6,
    ];

    /// The engine default (see [`EngineDefault`]).
    pub const DEFAULT: Scheme = Scheme::Gear4;

    /// Report name, equal to the scheme's [`Integrator::NAME`].
    pub fn name(self) -> &'static str {
        match self {
            Scheme::Stormer => <Stormer<false> as Integrator>::NAME,
            Scheme::VelocityVerletHalf => <VelocityVerlet<HalfStep, false> as Integrator>::NAME,
            Scheme::VelocityVerletFull => <VelocityVerlet<FullStep, false> as Integrator>::NAME,
            Scheme::Gear3 => <Gear<3, false> as Integrator>::NAME,
            Scheme::Gear4 => <Gear<4, false> as Integrator>::NAME,
            Scheme::Gear5 => <Gear<5, false> as Integrator>::NAME,
            Scheme::Gear6 => <Gear<6, false> as Integrator>::NAME,
        }
    }

    /// Parses a report name.
    pub fn from_name(name: &str) -> Option<Scheme> {
        Scheme::ALL.into_iter().find(|s| s.name() == name)
    }
}

/// A generic action to run with a concrete integrator type, for [`with_scheme`].
pub trait SchemeVisitor {
    /// The result.
    type Output;
    /// Runs with a fresh integrator `I`.
    fn visit<I: Integrator>(self, integ: I) -> Self::Output;
}

/// Matches a runtime [`Scheme`] once and runs `v` with the corresponding concrete integrator
/// (rotation switched by `ROT`), so the hot loop inside `v` is monomorphic.
pub fn with_scheme<const ROT: bool, V: SchemeVisitor>(scheme: Scheme, v: V) -> V::Output {
    match scheme {
        Scheme::Stormer => v.visit(Stormer::<ROT>::new()),
        Scheme::VelocityVerletHalf => v.visit(VelocityVerlet::<HalfStep, ROT>::new()),
        Scheme::VelocityVerletFull => v.visit(VelocityVerlet::<FullStep, ROT>::new()),
        Scheme::Gear3 => v.visit(Gear::<3, ROT>::new()),
        Scheme::Gear4 => v.visit(Gear::<4, ROT>::new()),
        Scheme::Gear5 => v.visit(Gear::<5, ROT>::new()),
        Scheme::Gear6 => v.visit(Gear::<6, ROT>::new()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_step_check_names_both_values() {
        assert!(check_time_step(1e-7, 1e-5).is_ok());
        assert!(check_time_step(1e-6, 1e-5).is_ok());
        let e = check_time_step(4e-6, 2.9e-5).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("dt = 4e-6 s"), "{msg}");
        assert!(msg.contains("t_c/10 = 2.9e-6 s"), "{msg}");
        assert!(msg.contains("t_c = 2.9e-5 s"), "{msg}");
        assert!(matches!(
            e,
            IntegrateError::Core(CoreError::TimeStepTooLarge { dt: 4e-6, .. })
        ));
        assert!(matches!(
            check_time_step(f64::NAN, 1.0),
            Err(IntegrateError::Core(CoreError::NotFinite {
                what: "dt",
                ..
            }))
        ));
        assert!(matches!(
            check_time_step(1e-3, 0.0),
            Err(IntegrateError::Core(CoreError::NotPositive {
                what: "t_c",
                ..
            }))
        ));
    }

    #[test]
    fn a_bad_time_step_is_the_core_error_by_name_value_and_bound() {
        let e = check_time_step(-1e-6, 1e-5).unwrap_err();
        assert_eq!(e.to_string(), "dt = -0.000001 must be > 0");
        // Transparent: the wrapper shows the core error and forwards its (empty) source.
        let core = CoreError::NotPositive {
            what: "dt",
            value: -1e-6,
        };
        assert_eq!(e, IntegrateError::from(core.clone()));
        assert_eq!(e.to_string(), core.to_string());
        assert!(std::error::Error::source(&e).is_none());
    }

    #[test]
    fn scheme_names_round_trip() {
        for s in Scheme::ALL {
            assert_eq!(Scheme::from_name(s.name()), Some(s));
        }
        assert_eq!(Scheme::from_name("nope"), None);
    }
}

#[cfg(test)]
mod tests_osc;
#[cfg(test)]
mod tests_restart;
