//! Scenes of the event engine's own checks, which are not percolation scenes (those come from
//! `tamis::scene::Scene`): seeded random closed boxes of fixed spheres and moving particles
//! placed without overlap, shared by the invariant tests (energy, overlaps, momentum) and the
//! `energy_drift` example; and the [`BouncingBall`] of the collision-rule and TC checks, shared
//! by the bouncing-ball tests and `cargo xtask validate`'s inelastic-collapse figure.

use std::ops::Range;

use glam::DVec3;
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use tamis_core::{
    Bed, Domain, Material, MaterialTable, ObserverConfig, PairProps, Particles, StopRule, System,
};

use crate::{EventConfig, EventEngine, EventError, Plane};

/// A random box: `grains` fixed spheres (material 1, glass) of radius `grain_radius` with
/// centres at heights in `grain_z`, then `particles` steel spheres (material 0) of radius
/// `radius` at heights in `particle_z` with velocity components uniform in
/// (−`speed`, `speed`). Lateral positions are uniform in the `side` × `side` periodic box;
/// every sphere keeps 1 % clearance from those placed before it. Lengths in m, speeds in m/s.
#[derive(Debug, Clone, PartialEq)]
pub struct RandomBox {
    /// Seed of the Xoshiro256++ generator: the same box gives the same system.
    pub seed: u64,
    /// Lateral period, m.
    pub side: f64,
    /// Height of the domain, m.
    pub height: f64,
    /// Number of fixed spheres.
    pub grains: usize,
    /// Radius of the fixed spheres, m.
    pub grain_radius: f64,
    /// Range of the fixed spheres' centre heights, m.
    pub grain_z: Range<f64>,
    /// Number of particles.
    pub particles: usize,
    /// Particle radius, m.
    pub radius: f64,
    /// Range of the particles' centre heights, m.
    pub particle_z: Range<f64>,
    /// Bound on each velocity component, m/s.
    pub speed: f64,
    /// Particle–particle restitution (smooth spheres).
    pub restitution_pp: f64,
    /// Particle–grain restitution (smooth spheres).
    pub restitution_pg: f64,
}

/// Random draws allowed per sphere before the box is declared too full.
const ATTEMPTS_PER_SPHERE: usize = 10_000;

impl RandomBox {
    /// Places the spheres and builds the system at time 0.
    ///
    /// # Errors
    /// [`EventError::OutOfRange`] for a non-positive size or speed, an empty or non-finite
    /// height range, or a box too full to place every sphere; [`EventError::Core`] for an
    /// invalid restitution or domain.
    pub fn system(&self) -> Result<System, EventError> {
        for (what, value) in [
            ("random box side (m)", self.side),
            ("random box height (m)", self.height),
            ("random box grain radius (m)", self.grain_radius),
            ("random box particle radius (m)", self.radius),
            ("random box speed (m/s)", self.speed),
        ] {
            if !(value > 0.0 && value.is_finite()) {
                return Err(out_of_range(what, value, f64::MIN_POSITIVE, f64::MAX));
            }
        }
        for (what, z) in [
            ("random box grain height range start (m)", &self.grain_z),
            (
                "random box particle height range start (m)",
                &self.particle_z,
            ),
        ] {
            if !(z.start < z.end && z.start.is_finite() && z.end.is_finite()) {
                return Err(out_of_range(what, z.start, f64::MIN, z.end));
            }
        }
        let mut materials = MaterialTable::new(
            vec![Material::steel(), Material::glass()],
            PairProps::smooth(self.restitution_pp),
        )?;
        materials.set_pair(0, 1, PairProps::smooth(self.restitution_pg))?;
        let domain = Domain::laterally_periodic(self.side, self.side, self.height)?;
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(self.seed);
        let mut placed: Vec<(DVec3, f64)> = Vec::new();
        let mut bed = Bed::new();
        self.place(
            &mut rng,
            &mut placed,
            ("grains", self.grains, self.grain_radius, &self.grain_z),
            |_, p| bed.push(p, self.grain_radius, 1),
        )?;
        let mass = Material::steel().sphere_mass(self.radius);
        let s = self.speed;
        let mut parts = Particles::new(false);
        self.place(
            &mut rng,
            &mut placed,
            ("particles", self.particles, self.radius, &self.particle_z),
            |rng, p| {
                let v = DVec3::new(
                    rng.random_range(-s..s),
                    rng.random_range(-s..s),
                    rng.random_range(-s..s),
                );
                let id = parts.len() as u32;
                parts.push(id, p, v, self.radius, mass, 0);
            },
        )?;
        Ok(System {
            domain,
            materials,
            bed,
            particles: parts,
            time: 0.0,
        })
    }
}

impl RandomBox {
    /// Draws centres (uniform in the box, heights in `z`) until `count` spheres of `radius`
    /// fit among `placed`, handing each to `accept` (which may draw more from `rng`).
    fn place(
        &self,
        rng: &mut Xoshiro256PlusPlus,
        placed: &mut Vec<(DVec3, f64)>,
        (what, count, radius, z): (&str, usize, f64, &Range<f64>),
        mut accept: impl FnMut(&mut Xoshiro256PlusPlus, DVec3),
    ) -> Result<(), EventError> {
        let l = self.side;
        let fits = |p: DVec3, placed: &[(DVec3, f64)]| {
            placed.iter().all(|(q, rq)| {
                let mut d = p - *q;
                d.x -= l * (d.x / l).round();
                d.y -= l * (d.y / l).round();
                d.length() > (radius + rq) * 1.01
            })
        };
        let mut done = 0;
        let mut attempts = 0;
        while done < count {
            let p = DVec3::new(
                rng.random_range(0.0..l),
                rng.random_range(0.0..l),
                rng.random_range(z.clone()),
            );
            if fits(p, placed) {
                accept(rng, p);
                placed.push((p, radius));
                done += 1;
            }
            attempts += 1;
            if done < count && attempts > ATTEMPTS_PER_SPHERE * count {
                return Err(out_of_range(
                    &format!("{what} placed in the random box"),
                    count as f64,
                    0.0,
                    done as f64,
                ));
            }
        }
        Ok(())
    }
}

fn out_of_range(what: &str, value: f64, min: f64, max: f64) -> EventError {
    EventError::OutOfRange {
        what: what.to_string(),
        value,
        min,
        max,
    }
}

/// What a [`BouncingBall`] bounces on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Support {
    /// A reflecting plane at height `z`, m.
    Plane {
        /// Height of the plane, m.
        z: f64,
    },
    /// The apex of a fixed sphere of radius `radius` centred at height `centre_z`, m.
    SphereApex {
        /// Height of the sphere's centre, m.
        centre_z: f64,
        /// Its radius, m.
        radius: f64,
    },
}

impl Support {
    /// Height of the support's top, m.
    pub fn top(self) -> f64 {
        match self {
            Support::Plane { z } => z,
            Support::SphereApex { centre_z, radius } => centre_z + radius,
        }
    }
}

/// A steel ball (material 0) released at rest `drop_height` above a glass support (material 1)
/// in the middle of a 0.1 m × 0.1 m periodic base, 0.2 m tall: the checks of the collision rule
/// against the bouncing-ball closed forms and of the TC model (Lominé 2007 §3.4.4,
/// (3.14)–(3.17)). Nothing exits (the exit floor is 1 m below the support); the run ends at the
/// rest rule, a stall or `time_cap`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BouncingBall {
    /// Ball radius, m.
    pub radius: f64,
    /// Gap between the ball's bottom and the support's top at release, m.
    pub drop_height: f64,
    /// Ball–support restitution.
    pub restitution: f64,
    /// What it bounces on.
    pub support: Support,
    /// Engine settings (TC duration, rest rule…); a plane support sets `plane`.
    pub config: EventConfig,
    /// Simulated-time cap, s.
    pub time_cap: f64,
}

impl BouncingBall {
    /// The engine, ready to run.
    ///
    /// # Errors
    /// [`EventError`] for an invalid restitution, geometry or engine setting.
    pub fn engine(&self) -> Result<EventEngine, EventError> {
        let mut materials = MaterialTable::new(
            vec![Material::steel(), Material::glass()],
            PairProps::smooth(self.restitution),
        )?;
        materials.set_pair(0, 1, PairProps::smooth(self.restitution))?;
        let mut bed = Bed::new();
        let mut config = self.config;
        let (side, height) = (0.1, 0.2);
        match self.support {
            Support::Plane { z } => config.plane = Some(Plane { z, material: 1 }),
            Support::SphereApex { centre_z, radius } => {
                bed.push(DVec3::new(0.5 * side, 0.5 * side, centre_z), radius, 1);
            }
        }
        let mut particles = Particles::new(false);
        let r = self.radius;
        particles.push(
            0,
            DVec3::new(
                0.5 * side,
                0.5 * side,
                self.support.top() + r + self.drop_height,
            ),
            DVec3::ZERO,
            r,
            Material::steel().sphere_mass(r),
            0,
        );
        let system = System {
            domain: Domain::laterally_periodic(side, side, height)?,
            materials,
            bed,
            particles,
            time: 0.0,
        };
        let observe = ObserverConfig {
            exit_floor_z: self.support.top() - 1.0,
            ..ObserverConfig::none()
        };
        let stop = StopRule {
            time_cap: self.time_cap,
            ..StopRule::default()
        };
        EventEngine::new(system, config, observe, stop)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small() -> RandomBox {
        RandomBox {
            seed: 1,
            side: 0.02,
            height: 0.04,
            grains: 4,
            grain_radius: 0.003,
            grain_z: 0.004..0.012,
            particles: 12,
            radius: 5e-4,
            particle_z: 0.002..0.03,
            speed: 0.5,
            restitution_pp: 1.0,
            restitution_pg: 0.9,
        }
    }

    #[test]
    fn seeded_and_without_overlap() {
        let s = small().system().unwrap();
        assert_eq!(s.bed.len(), 4);
        assert_eq!(s.particles.len(), 12);
        assert_eq!(s, small().system().unwrap());
        assert_ne!(s, RandomBox { seed: 2, ..small() }.system().unwrap());
        let spheres: Vec<(DVec3, f64)> = s
            .bed
            .pos
            .iter()
            .copied()
            .zip(s.bed.radius.iter().copied())
            .chain(
                s.particles
                    .pos
                    .iter()
                    .copied()
                    .zip(s.particles.radius.iter().copied()),
            )
            .collect();
        for (a, &(p, r)) in spheres.iter().enumerate() {
            assert!(p.z > 0.002 - 1e-12 && p.z < 0.03, "{p}");
            for &(q, rq) in &spheres[a + 1..] {
                assert!(s.domain.min_image(p - q).length() > r + rq, "{p} {q}");
            }
        }
    }

    #[test]
    fn bad_boxes_are_rejected_with_the_parameter_named() {
        let error = |b: RandomBox| b.system().unwrap_err().to_string();
        let side = RandomBox {
            side: -1.0,
            ..small()
        };
        let e = error(side);
        assert!(e.contains("random box side (m) = -1"), "{e}");
        let e = error(RandomBox {
            particle_z: 0.03..0.002,
            ..small()
        });
        assert!(e.contains("particle height range"), "{e}");
        // 20 grains of radius 3 mm cannot fit in one 2 cm × 2 cm layer 1 mm thick.
        let e = error(RandomBox {
            grains: 20,
            grain_z: 0.004..0.005,
            ..small()
        });
        assert!(e.contains("grains placed in the random box"), "{e}");
    }
}
