//! What the engine reports: the event mix and the outcome of a run, and the index-based record
//! of one processed event that [`EventEngine::step`](super::EventEngine::step) returns.

use serde::{Deserialize, Serialize};
use tamis_core::{EventClass, EventNote, Observations};

/// Counts of processed events by kind.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct EventMix {
    /// Particle–grain (bed) collisions.
    pub particle_grain: u64,
    /// Particle–particle collisions (including with resting particles).
    pub particle_particle: u64,
    /// Collisions with the plane.
    pub plane: u64,
    /// Cell crossings.
    pub cell_crossings: u64,
    /// Exits through the floor.
    pub exits: u64,
    /// Everything else (moment samples).
    pub other: u64,
}

impl EventMix {
    /// Total.
    pub fn total(&self) -> u64 {
        self.particle_grain
            + self.particle_particle
            + self.plane
            + self.cell_crossings
            + self.exits
            + self.other
    }

    /// Collisions of any kind.
    pub fn collisions(&self) -> u64 {
        self.particle_grain + self.particle_particle + self.plane
    }
}

/// The result of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EventOutcome {
    /// Exits, first passages, trapped particles, moments.
    pub observations: Observations,
    /// Processed events (stale calendar entries excluded).
    pub events: u64,
    /// Events by kind.
    pub event_mix: EventMix,
    /// Wall-clock time of the run, s.
    pub wall_s: f64,
    /// Simulated time at the end, s.
    pub sim_time: f64,
    /// Particles still moving in the box at the end.
    pub still_inside: usize,
    /// Why the run ended.
    #[serde(default)]
    pub stop: EventStop,
}

/// Why a run ended.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum EventStop {
    /// Every particle has exited or been put to rest (the default: the run's own end).
    #[default]
    Settled,
    /// The next event lay beyond the stop rule's time cap; the particles still flying were
    /// advanced to it.
    TimeCap,
    /// An observer's `stop_requested` turned true after an event; the particles still flying
    /// were advanced to its time. A run that settles at that same event says `Settled`.
    Observer,
    /// The event budget ([`EventConfig::max_events`](crate::EventConfig::max_events)) ran
    /// out; the particles still flying were advanced to the last event's time and count as
    /// still inside, so the run ends as an account rather than an error.
    EventBudget,
}

impl EventOutcome {
    /// Events per wall-clock second.
    pub fn events_per_s(&self) -> f64 {
        self.events as f64 / self.wall_s.max(1e-12)
    }
}

/// What one processed event was (particle indices are engine-internal; see
/// [`EventEngine::particle_id`](super::EventEngine::particle_id)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EventKindRecord {
    /// Collision of particles `i` and `j`.
    ParticleParticle {
        /// First particle.
        i: usize,
        /// Second particle.
        j: usize,
    },
    /// Collision of particle `i` with bed sphere `k`.
    ParticleGrain {
        /// Particle.
        i: usize,
        /// Bed sphere.
        k: usize,
    },
    /// Collision of particle `i` with the plane.
    Plane {
        /// Particle.
        i: usize,
    },
    /// Particle `i` crossed a cell face.
    CellCrossing {
        /// Particle.
        i: usize,
    },
    /// Particle `i` exited.
    Exit {
        /// Particle.
        i: usize,
    },
    /// A moment sample was taken.
    Sample,
}

/// One processed event.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EventRecord {
    /// Time, s.
    pub time: f64,
    /// What happened.
    pub kind: EventKindRecord,
    /// For collisions: normal approach speed before the impulse (≥ 0), m/s; else 0.
    pub approach_speed: f64,
    /// For collisions: the normal restitution actually applied (1 under the TC model).
    pub restitution: f64,
    /// Whether a particle was put to rest by this event.
    pub rested: bool,
}

impl EventRecord {
    /// The engine-neutral note of this event, particles named by id (`id[i]` for index `i`).
    pub(super) fn note(&self, id: &[u32]) -> EventNote {
        let class = match self.kind {
            EventKindRecord::ParticleParticle { i, j } => {
                EventClass::ParticleParticle { a: id[i], b: id[j] }
            }
            EventKindRecord::ParticleGrain { i, k } => EventClass::ParticleGrain {
                particle: id[i],
                // Bed indices come from a u32 calendar field.
                grain: k as u32,
            },
            EventKindRecord::Plane { i } => EventClass::Plane { particle: id[i] },
            EventKindRecord::CellCrossing { i } => EventClass::CellCrossing { particle: id[i] },
            EventKindRecord::Exit { i } => EventClass::Exit { particle: id[i] },
            EventKindRecord::Sample => EventClass::Sample,
        };
        EventNote {
            time: self.time,
            class,
            approach_speed: self.approach_speed,
            restitution: self.restitution,
            rested: self.rested,
        }
    }
}
