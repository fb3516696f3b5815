//! Run settings of the engine (what the facade's `Scene` resolves into).

use serde::{Deserialize, Serialize};
use tamis_core::{DVec3, ObserverConfig, StopRule};

use crate::SoftError;

/// The most worker threads a run may ask for ([`SoftConfig::validate`]).
pub const MAX_THREADS: usize = 1024;

/// How the mobile particles are advanced.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Stepping {
    /// Every particle is stepped by the integrator at every step (thesis §3.5.3).
    #[default]
    Plain,
    /// Particles in or near contact are stepped as in [`Stepping::Plain`]; a particle in free
    /// flight under gravity is held as its closed-form parabola (exact for the integrators
    /// that [`tamis_integrate::Integrator::in_free_flight`] admits) and stepped again one step
    /// before it can first touch anything (`engine/multirate.rs`).
    Multirate,
}

impl Stepping {
    /// The scene-file name ("plain", "multirate").
    pub fn name(self) -> &'static str {
        match self {
            Stepping::Plain => "plain",
            Stepping::Multirate => "multirate",
        }
    }
}

/// Settings of one run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SoftConfig {
    /// Time step, s (the thesis uses t_c/100 of the stiffest pair, §3.5.3).
    pub dt: f64,
    /// Verlet-list skin, m: pairs closer than R_i + R_j + skin are listed; the lists are rebuilt
    /// when a particle has moved more than skin/2 since the last build (thesis §3.6.2).
    pub skin: f64,
    /// What is recorded.
    pub observers: ObserverConfig,
    /// When the run ends.
    pub stop: StopRule,
    /// Worker threads for the force loop (1 = sequential). Results do not depend on it.
    pub threads: usize,
    /// Interval between rest checks for the trapping rule, s.
    pub rest_check_interval: f64,
    /// Confinement radius of the trapping rule, m: a particle that stays within this distance
    /// of one position for the stop rule's `rest_time` is trapped (mean speed below
    /// `rest_radius / rest_time`). A wedged grain never comes to rest in this model: without
    /// rolling resistance or tangential damping it can roll to and fro in its pocket forever,
    /// so the rule asks for confinement, not for zero speed. The scene sets D/2 (about one pore;
    /// such a grain in the thesis's bed sweeps up to about D/4).
    pub rest_radius: f64,
    /// Gravitational acceleration, m/s² (the thesis's runs: 9.81 m/s² along −z,
    /// [`tamis_core::GRAVITY`]).
    pub gravity: DVec3,
    /// Accumulate the energy the contacts dissipate ([`crate::Energy::dissipated_normal`],
    /// [`crate::Energy::dissipated_tangential`]) so that the energy balance can be closed.
    /// Off by default: the force loop then runs exactly as without the bookkeeping (it is a
    /// compile-time variant of the loop, chosen once per step). It never changes the
    /// trajectory.
    #[serde(default)]
    pub track_dissipation: bool,
    /// Plain or multi-rate stepping ([`Stepping`]); the results agree to round-off in free
    /// flight and contact for contact (crates/soft/tests/multirate.rs).
    #[serde(default)]
    pub stepping: Stepping,
}

impl SoftConfig {
    /// Settings with time step `dt` (s) and skin `skin` (m), default observers and stop rule,
    /// one thread, rest checks every 1 ms, confinement radius 8 mm (D/2 of the thesis's bed),
    /// standard gravity along −z, no dissipation bookkeeping, plain stepping.
    pub fn new(dt: f64, skin: f64) -> Self {
        Self {
            dt,
            skin,
            observers: ObserverConfig::default(),
            stop: StopRule::default(),
            threads: 1,
            rest_check_interval: 1e-3,
            rest_radius: 8e-3,
            gravity: tamis_core::GRAVITY,
            track_dissipation: false,
            stepping: Stepping::Plain,
        }
    }

    /// Checks the values.
    ///
    /// # Errors
    /// [`SoftError::Config`] naming a non-positive or non-finite value, or more than
    /// [`MAX_THREADS`] threads.
    pub fn validate(&self) -> Result<(), SoftError> {
        for (what, v) in [
            ("dt (s)", self.dt),
            ("skin (m)", self.skin),
            ("rest_check_interval (s)", self.rest_check_interval),
            ("rest_radius (m)", self.rest_radius),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(SoftError::Config {
                    what,
                    value: v,
                    bound: "must be finite and > 0",
                });
            }
        }
        if let Some(v) = self.gravity.to_array().into_iter().find(|v| !v.is_finite()) {
            return Err(SoftError::Config {
                what: "gravity (m/s^2)",
                value: v,
                bound: "every component must be finite",
            });
        }
        if self.threads == 0 {
            return Err(SoftError::Config {
                what: "threads",
                value: 0.0,
                bound: "must be >= 1",
            });
        }
        // A bound, so that a corrupted checkpoint cannot ask for millions of threads.
        if self.threads > MAX_THREADS {
            return Err(SoftError::Config {
                what: "threads",
                value: self.threads as f64,
                bound: "must be <= 1024",
            });
        }
        if self.observers.sample_interval.is_nan() || self.observers.sample_interval <= 0.0 {
            return Err(SoftError::Config {
                what: "observers.sample_interval (s)",
                value: self.observers.sample_interval,
                bound: "must be > 0 (infinity disables sampling)",
            });
        }
        self.stop.validate()?;
        Ok(())
    }
}
