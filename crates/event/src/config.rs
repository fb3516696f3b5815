//! Configuration of the event engine.

use serde::{Deserialize, Serialize};
use tamis_core::MaterialId;

use crate::error::{EventError, check_range};
use crate::roots::RootMethod;

/// Whose clock decides whether a particle–particle collision is elastic under the TC model
/// (3.17). Lominé 2007 §3.4.4 leaves it open (see docs/thesis.md, "TC pair rule"); Luding &
/// McNamara (1998) use "either".
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum TcPairRule {
    /// Elastic if either particle collided less than t_c ago (default, Luding's rule).
    #[default]
    Either,
    /// Elastic only if both did.
    Both,
}

/// A horizontal reflecting plane (used for the bouncing-ball checks; percolation scenes have
/// none — particles exit through the floor instead).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Plane {
    /// Height of the plane, m.
    pub z: f64,
    /// Material of the plane (restitution from the pair table with the particle's material).
    pub material: MaterialId,
}

/// The rest rule: a particle whose post-collision speed stays below the stop rule's
/// `rest_speed` (bounce height `rest_speed²/(2g)`) for `collisions` consecutive collisions is
/// put to rest where it is — it becomes an immobile obstacle — and reported as trapped. The
/// thesis has no such rule (see docs/thesis.md, "Termination and trapped particles").
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RestRule {
    /// Consecutive low-speed collisions before a particle is put to rest.
    pub collisions: u32,
}

impl Default for RestRule {
    fn default() -> Self {
        Self { collisions: 64 }
    }
}

/// Stall detection: every `window` events, the clock must have advanced by at least
/// `window × min_mean_interval`; otherwise the run stops with
/// [`EventError::Stall`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StallRule {
    /// Events per check.
    pub window: u64,
    /// Smallest admissible mean time between events, s.
    pub min_mean_interval: f64,
}

impl Default for StallRule {
    fn default() -> Self {
        Self {
            window: 20_000,
            min_mean_interval: 1e-13,
        }
    }
}

/// Engine options. Defaults follow the thesis: no rotation, TC with t_c = 1e-6 s, the
/// non-periodic particle–particle rule, root isolation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EventConfig {
    /// Quartic root method for moving–fixed contacts.
    pub root_method: RootMethod,
    /// Integrate angular velocities and use e_t (off in the thesis; see docs/thesis.md, "ED
    /// rotation and e_t").
    pub rotation: bool,
    /// TC model duration t_c, s (3.17); 0 disables it.
    ///
    /// With TC on, a collision with a fixed sphere or plane also leaves the particle with an
    /// outward normal speed of at least g_n t_c / 2 (g_n: the part of gravity pressing it onto
    /// the surface), so a particle sliding over a grain makes hops of at least t_c instead of
    /// an endless series of zero-time contacts. This is an explicit energy source of at most
    /// m (g t_c)² / 8 per contact (≈ 1.2e-11 J/kg at t_c = 1e-6 s).
    pub t_c: f64,
    /// Pair rule of the TC model.
    pub tc_pair_rule: TcPairRule,
    /// Particle–particle collisions through the lateral periodic boundary (the thesis says no:
    /// only spheres in the same periodic copy collide, Lominé 2007 §3.4.3; see docs/thesis.md,
    /// "ED periodicity").
    pub periodic_pairs: bool,
    /// Gravitational acceleration along −z, m/s² (> 0).
    pub gravity: f64,
    /// Optional reflecting plane.
    pub plane: Option<Plane>,
    /// Optional rest rule (uses the stop rule's `rest_speed`).
    pub rest: Option<RestRule>,
    /// Stall detection.
    pub stall: StallRule,
    /// Admissible initial overlap, relative to the contact distance.
    pub overlap_tolerance: f64,
    /// Cell width, m (default and minimum: the largest particle diameter).
    pub cell_size: Option<f64>,
    /// Optional cap on processed events: the run ends with
    /// [`EventStop::EventBudget`](crate::EventStop::EventBudget) after this many.
    pub max_events: Option<u64>,
}

impl Default for EventConfig {
    fn default() -> Self {
        Self {
            root_method: RootMethod::Isolate,
            rotation: false,
            t_c: 1e-6,
            tc_pair_rule: TcPairRule::Either,
            periodic_pairs: false,
            gravity: tamis_core::G,
            plane: None,
            rest: Some(RestRule::default()),
            stall: StallRule::default(),
            overlap_tolerance: 1e-9,
            cell_size: None,
            max_events: None,
        }
    }
}

impl EventConfig {
    /// Checks the values that need no system: t_c ≥ 0, gravity > 0, the overlap tolerance in
    /// [0, 1], the stall rule's minimum interval ≥ 0, a finite plane height (all finite) and at
    /// least one collision for the rest rule.
    /// The engine checks the rest against the system at construction (restitution table, plane
    /// material, cell size against the largest particle).
    ///
    /// # Errors
    /// [`EventError::OutOfRange`] naming the first value outside its range.
    pub fn validate(&self) -> Result<(), EventError> {
        check_range("TC duration t_c (s)", self.t_c, 0.0, f64::MAX)?;
        check_range("gravity (m/s^2)", self.gravity, f64::MIN_POSITIVE, f64::MAX)?;
        check_range("overlap tolerance", self.overlap_tolerance, 0.0, 1.0)?;
        check_range(
            "stall min_mean_interval (s)",
            self.stall.min_mean_interval,
            0.0,
            f64::MAX,
        )?;
        if let Some(pl) = self.plane {
            check_range("plane z (m)", pl.z, f64::MIN, f64::MAX)?;
        }
        // Zero collisions would put every particle to rest at its first collision.
        if let Some(r) = self.rest {
            check_range(
                "rest rule collisions",
                f64::from(r.collisions),
                1.0,
                f64::from(u32::MAX),
            )?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validate_accepts_the_defaults_and_names_a_bad_value() {
        EventConfig::default().validate().unwrap();
        for (cfg, name) in [
            (
                EventConfig {
                    gravity: f64::NAN,
                    ..EventConfig::default()
                },
                "gravity",
            ),
            (
                EventConfig {
                    overlap_tolerance: 2.0,
                    ..EventConfig::default()
                },
                "overlap tolerance",
            ),
            (
                EventConfig {
                    plane: Some(Plane {
                        z: f64::INFINITY,
                        material: 0,
                    }),
                    ..EventConfig::default()
                },
                "plane z",
            ),
        ] {
            let msg = cfg.validate().unwrap_err().to_string();
            assert!(msg.contains(name), "{msg}");
        }
    }
}
