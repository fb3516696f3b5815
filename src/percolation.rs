//! The percolation experiment driver: run a [`BuiltScene`] on the engine its scene names
//! ([`run`], or [`BuiltScene::run`]) and summarise the observations with `tamis-analysis`
//! (transit time, stationary velocity, dispersion).
//!
//! The soft engine runs the scene's [`RunChoice`](tamis_soft::RunChoice) and
//! [`SoftConfig`](tamis_soft::SoftConfig); the event engine ([`event_engine`], the one place
//! a built scene becomes an `EventEngine`) runs the same system with the scene's
//! [`EventConfig`](tamis_event::EventConfig), observers and stop rule.

use serde::{Deserialize, Serialize};
use tamis_analysis::window::WindowOptions;
use tamis_core::{Observations, Observer};
use tamis_event::{EventEngine, EventError, EventOutcome};
use tamis_soft::{RunStats, SoftError, SoftOutcome};
use thiserror::Error;

use crate::observers::progress::Progress;
use crate::scene::{BuiltScene, EngineKind};

/// Why a run failed, by engine.
#[derive(Debug, Error)]
pub enum RunError {
    /// The soft-sphere engine failed.
    #[error("soft engine: {0}")]
    Soft(#[from] SoftError),
    /// The event-driven engine failed.
    #[error("event engine: {0}")]
    Event(#[from] EventError),
}

/// What the engine returned.
#[derive(Debug, Clone)]
pub enum Outcome {
    /// The soft-sphere engine's outcome (boxed: it carries the final system and run statistics,
    /// several times the event outcome's size).
    Soft(Box<SoftOutcome>),
    /// The event-driven engine's outcome.
    Event(EventOutcome),
}

impl Outcome {
    /// The records of the run.
    pub fn observations(&self) -> &Observations {
        match self {
            Outcome::Soft(o) => &o.observations,
            Outcome::Event(o) => &o.observations,
        }
    }

    /// The records of the run, ending the outcome.
    pub fn into_observations(self) -> Observations {
        match self {
            Outcome::Soft(o) => o.observations,
            Outcome::Event(o) => o.observations,
        }
    }

    /// Particles neither exited nor trapped at the end.
    pub fn still_inside(&self) -> usize {
        match self {
            Outcome::Soft(o) => soft_inside(o),
            Outcome::Event(o) => o.still_inside,
        }
    }

    /// Time steps (soft engine) or processed events (event engine).
    pub fn work(&self) -> u64 {
        match self {
            Outcome::Soft(o) => o.stats.steps,
            Outcome::Event(o) => o.events,
        }
    }

    /// Wall time of the run (stepping only), s.
    pub fn wall_s(&self) -> f64 {
        match self {
            Outcome::Soft(o) => o.stats.wall(),
            Outcome::Event(o) => o.wall_s,
        }
    }

    /// Simulated time at the end, s.
    pub fn sim_time(&self) -> f64 {
        match self {
            Outcome::Soft(o) => o.system.time,
            Outcome::Event(o) => o.sim_time,
        }
    }
}

/// Particles of a soft run still moving in the box: the engine keeps trapped particles.
fn soft_inside(out: &SoftOutcome) -> usize {
    out.system.particles.len() - out.observations.trapped.len()
}

/// The experiment's summary: the main job prints it as its last line (JSON).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Engine used ("soft" or "event").
    pub engine: String,
    /// Particles released.
    pub released: usize,
    /// Particles that left through the exit plane.
    pub exited: usize,
    /// Particles declared trapped (at rest for the stop rule's rest time).
    pub trapped: usize,
    /// Particles still moving in the box at the end (time cap).
    pub inside: usize,
    /// Why the run stopped.
    pub stop: String,
    /// Mean numerical transit time ⟨t_exit − t_init⟩ (thesis §4.2.2: from the passage at
    /// H_init = 2 D below the bed top to the exit), s.
    pub mean_transit_time_s: Option<f64>,
    /// Mean exit time from release, s.
    pub mean_exit_time_s: Option<f64>,
    /// Mean first-passage time ⟨t_init⟩ at H_init, s.
    pub mean_t_init_s: Option<f64>,
    /// Stationary velocity V_stat from the mean altitude, m/s (positive downwards).
    pub stationary_velocity_m_s: Option<f64>,
    /// Transverse dispersion D_⊥ from ⟨ΔR²⟩ = 4 D_⊥ t (4.5), m²/s.
    pub d_perp_m2_s: Option<f64>,
    /// Longitudinal dispersion D_∥ from ⟨Δz²⟩ = 2 D_∥ t (4.6), m²/s.
    pub d_par_m2_s: Option<f64>,
    /// Exits that fell outside the receptacle grid (`observers.receptacle_cells`² cells of
    /// `observers.receptacle_cell`; the experiment's 20 × 20 of 10 mm by default).
    pub receptacle_outside: usize,
    /// Time steps taken (soft engine; `None` for the event engine, which has none).
    pub steps: Option<u64>,
    /// Time step, s (soft engine; `None` for the event engine).
    pub dt_s: Option<f64>,
    /// Events processed (event engine; `None` for the soft engine).
    pub events: Option<u64>,
    /// Simulated time, s.
    pub simulated_s: f64,
    /// Largest overlap as a fraction of d (soft engine).
    pub max_overlap_over_d: Option<f64>,
    /// Verlet-list rebuilds (soft engine).
    pub rebuilds: Option<u64>,
    /// Wall time of the run (stepping only), s.
    pub wall_s: f64,
    /// Wall nanoseconds per particle-step (soft engine).
    pub ns_per_particle_step: Option<f64>,
    /// Wall nanoseconds per processed event (event engine).
    pub ns_per_event: Option<f64>,
    /// Wall ns per particle-step by phase: predict, lists (search update + re-filing), forces,
    /// correct, observe (soft engine).
    pub phase_ns: Option<[f64; 5]>,
    /// Σ over steps of touching particle–grain contacts per particle-step (soft engine).
    pub pg_contacts_per_particle_step: Option<f64>,
    /// Σ over steps of touching particle–particle contacts (both sides) per particle-step
    /// (soft engine).
    pub pp_contacts_per_particle_step: Option<f64>,
    /// Listed candidates per particle-step (soft engine).
    pub candidates_per_particle_step: Option<f64>,
    /// Notes from the analysis (estimators that could not be computed, and why).
    pub notes: Vec<String>,
}

/// Summarises recorded observations. Each estimator that fails leaves its field `None` and
/// adds a note.
pub fn analyse(
    engine: &str,
    built: &BuiltScene,
    obs: &Observations,
    inside: usize,
    stop: String,
    work: Work<'_>,
    simulated: f64,
) -> Summary {
    use tamis_analysis::{dispersion, transit};
    let mut notes = Vec::new();
    let mut note = |what: &str, e: &dyn std::fmt::Display| notes.push(format!("{what}: {e}"));
    let opts = WindowOptions::default();
    let first_exit = obs.exits.iter().map(|e| e.time).reduce(f64::min);
    let mean_exit = (!obs.exits.is_empty())
        .then(|| obs.exits.iter().map(|e| e.time).sum::<f64>() / obs.exits.len() as f64);
    let mean_transit = match transit::net_transit_times(&obs.exits, &obs.first_passage) {
        Ok(n) if !n.times.is_empty() => Some(n.times.iter().sum::<f64>() / n.times.len() as f64),
        Ok(_) => None,
        Err(e) => {
            note("transit", &e);
            None
        }
    };
    let t_init = match transit::first_passage_summary(&obs.first_passage) {
        Ok(s) => Some(s.mean.value),
        Err(e) => {
            note("t_init", &e);
            None
        }
    };
    let v = match transit::stationary_velocity_from_samples(&obs.samples, first_exit, &opts) {
        Ok(v) => Some(v.velocity.value),
        Err(e) => {
            note("stationary velocity", &e);
            None
        }
    };
    let (dp, dz) = match dispersion::dispersion_from_samples(&obs.samples, first_exit, &opts) {
        Ok(d) => (Some(d.d_perp.value), Some(d.d_par.value)),
        Err(e) => {
            note("dispersion", &e);
            (None, None)
        }
    };
    let c = built.receptacle_centre;
    let (_, outside) =
        obs.receptacle_grid(c[0], c[1], built.receptacle_cell, built.receptacle_cells);
    let mut out = Summary {
        engine: engine.into(),
        released: obs.released,
        exited: obs.exits.len(),
        trapped: obs.trapped.len(),
        inside,
        stop,
        mean_transit_time_s: mean_transit,
        mean_exit_time_s: mean_exit,
        mean_t_init_s: t_init,
        stationary_velocity_m_s: v,
        d_perp_m2_s: dp,
        d_par_m2_s: dz,
        receptacle_outside: outside,
        simulated_s: simulated,
        wall_s: work.wall_s(),
        notes,
        steps: None,
        dt_s: None,
        events: None,
        max_overlap_over_d: None,
        rebuilds: None,
        ns_per_particle_step: None,
        ns_per_event: None,
        phase_ns: None,
        pg_contacts_per_particle_step: None,
        pp_contacts_per_particle_step: None,
        candidates_per_particle_step: None,
    };
    match work {
        Work::Steps { stats, dt } => {
            let per = 1.0 / (stats.particle_steps.max(1) as f64);
            out.steps = Some(stats.steps);
            out.dt_s = Some(dt);
            out.max_overlap_over_d = Some(stats.max_overlap_ratio);
            out.rebuilds = Some(stats.rebuilds);
            out.ns_per_particle_step = Some(stats.ns_per_particle_step());
            out.phase_ns = Some(
                [
                    stats.t_predict,
                    stats.t_lists,
                    stats.t_forces,
                    stats.t_correct,
                    stats.t_observe,
                ]
                .map(|t| t * 1e9 * per),
            );
            out.pg_contacts_per_particle_step = Some(stats.pg_contacts as f64 * per);
            out.pp_contacts_per_particle_step = Some(stats.pp_contacts as f64 * per);
            out.candidates_per_particle_step = Some(stats.candidates as f64 * per);
        }
        Work::Events { events, wall_s } => {
            out.events = Some(events);
            out.ns_per_event = Some(wall_s * 1e9 / events.max(1) as f64);
        }
    }
    out
}

/// What a run cost, by engine: the soft engine's counters and time step, or the event engine's
/// event count.
#[derive(Debug, Clone, Copy)]
pub enum Work<'a> {
    /// A soft-engine run.
    Steps {
        /// Its counters and timings.
        stats: &'a RunStats,
        /// Its time step, s.
        dt: f64,
    },
    /// An event-engine run.
    Events {
        /// Events processed.
        events: u64,
        /// Wall time, s.
        wall_s: f64,
    },
}

impl Work<'_> {
    /// Wall time of the run (stepping only), s.
    pub fn wall_s(&self) -> f64 {
        match self {
            Work::Steps { stats, .. } => stats.wall(),
            Work::Events { wall_s, .. } => *wall_s,
        }
    }
}

/// Runs a soft engine for at most `budget` steps reporting to `obs`, then ends the run (a run
/// whose budget ran out ends with `StepBudget`).
struct SoftWith<'o, O: ?Sized> {
    budget: u64,
    obs: &'o mut O,
}

impl<O: Observer + Send + ?Sized> tamis_soft::EngineVisitor for SoftWith<'_, O> {
    type Output = SoftOutcome;
    fn visit<
        N: tamis_contact::NormalLaw,
        T: tamis_contact::TangentialLaw,
        I: tamis_integrate::Integrator,
        const PP: bool,
    >(
        self,
        mut engine: tamis_soft::Engine<N, T, I, PP>,
    ) -> Result<SoftOutcome, SoftError> {
        let stop = engine.run_steps_with(self.budget, self.obs)?;
        engine.finish_with(stop, self.obs)
    }
}

/// Runs a built scene with the soft-sphere engine for at most `max_steps` steps (or to its
/// stop rule), reporting to `obs` as well as to the standard recorder, and summarises it.
///
/// # Errors
/// [`SoftError`] from the engine.
pub fn run_soft_with<O: Observer + Send + ?Sized>(
    built: &BuiltScene,
    max_steps: u64,
    obs: &mut O,
) -> Result<(SoftOutcome, Summary), SoftError> {
    let out = tamis_soft::with_engine(
        built.system.clone(),
        &built.choice,
        built.config,
        SoftWith {
            budget: max_steps,
            obs,
        },
    )?;
    Ok(summarise_soft(built, out))
}

/// Simulated time between two progress lines, s.
pub const PROGRESS_INTERVAL: f64 = 0.1;

/// Runs a built scene with the soft-sphere engine to its stop rule and summarises it; with
/// `progress`, prints a progress line to stderr every [`PROGRESS_INTERVAL`] of simulated time.
///
/// # Errors
/// [`SoftError`] from the engine.
pub fn run_soft_progress(
    built: &BuiltScene,
    progress: bool,
) -> Result<(SoftOutcome, Summary), SoftError> {
    if progress {
        let mut p = Progress::new(built.system.time, PROGRESS_INTERVAL, std::io::stderr());
        run_soft_with(built, u64::MAX, &mut p)
    } else {
        run_soft_with(built, u64::MAX, &mut ())
    }
}

/// The soft engine's outcome with its summary (the particles still inside and not trapped
/// count as `inside`).
fn summarise_soft(built: &BuiltScene, out: SoftOutcome) -> (SoftOutcome, Summary) {
    let inside = soft_inside(&out);
    let s = analyse(
        "soft",
        built,
        &out.observations,
        inside,
        format!("{:?}", out.stop),
        Work::Steps {
            stats: &out.stats,
            dt: built.config.dt,
        },
        out.system.time,
    );
    (out, s)
}

/// Runs a built scene with the soft-sphere engine to its stop rule and summarises it.
///
/// # Errors
/// [`SoftError`] from the engine.
pub fn run_soft(built: &BuiltScene) -> Result<(SoftOutcome, Summary), SoftError> {
    run_soft_progress(built, false)
}

/// The event-driven engine for a built scene: its system with rotation off, its
/// [`BuiltScene::event`] settings, observers and stop rule. Rotation and friction are dropped
/// because the event engine runs the smooth inelastic hard spheres of the thesis's production
/// ED (Lominé 2007 §3.4): restitutions come from the material table, nothing tangential.
///
/// # Errors
/// [`EventError`] from `EventEngine::new` (e.g. an initial overlap).
pub fn event_engine(built: &BuiltScene) -> Result<EventEngine, EventError> {
    let mut system = built.system.clone();
    system.particles.set_rotation(false);
    EventEngine::new(
        system,
        built.event,
        built.config.observers,
        built.config.stop,
    )
}

/// Runs a built scene with the event-driven engine ([`event_engine`]) to its stop rule and
/// summarises it; its cost is in `events` and `ns_per_event` (it has no time steps).
///
/// # Errors
/// [`EventError`] from the engine (a stall, an initial overlap…); a spent event budget ends
/// the run with `EventStop::EventBudget` instead.
pub fn run_event(built: &BuiltScene) -> Result<(EventOutcome, Summary), EventError> {
    run_event_with(built, &mut ())
}

/// [`run_event`], reporting to `obs` as well as to the standard recorder.
///
/// # Errors
/// As [`run_event`].
pub fn run_event_with<O: Observer + ?Sized>(
    built: &BuiltScene,
    obs: &mut O,
) -> Result<(EventOutcome, Summary), EventError> {
    let out = event_engine(built)?.run_with(obs)?;
    let summary = analyse(
        "event",
        built,
        &out.observations,
        out.still_inside,
        format!("{:?}", out.stop),
        Work::Events {
            events: out.events,
            wall_s: out.wall_s,
        },
        out.sim_time,
    );
    Ok((out, summary))
}

/// Runs a built scene on its engine ([`BuiltScene::engine`]) to its stop rule, reporting to
/// `obs` as well as to the standard recorder, and summarises it.
///
/// # Errors
/// [`RunError`] from the engine.
pub fn run_with<O: Observer + Send + ?Sized>(
    built: &BuiltScene,
    obs: &mut O,
) -> Result<(Outcome, Summary), RunError> {
    Ok(match built.engine {
        EngineKind::Soft => {
            let (out, s) = run_soft_with(built, u64::MAX, obs)?;
            (Outcome::Soft(Box::new(out)), s)
        }
        EngineKind::Event => {
            let (out, s) = run_event_with(built, obs)?;
            (Outcome::Event(out), s)
        }
    })
}

/// Runs a built scene on its engine ([`BuiltScene::engine`]) to its stop rule and summarises
/// it; with `progress`, prints a progress line to stderr every [`PROGRESS_INTERVAL`] of
/// simulated time (either engine).
///
/// # Errors
/// [`RunError`] from the engine.
pub fn run_progress(built: &BuiltScene, progress: bool) -> Result<(Outcome, Summary), RunError> {
    if progress {
        let mut p = Progress::new(built.system.time, PROGRESS_INTERVAL, std::io::stderr());
        run_with(built, &mut p)
    } else {
        run_with(built, &mut ())
    }
}

/// Runs a built scene on its engine to its stop rule and summarises it.
///
/// # Errors
/// [`RunError`] from the engine.
pub fn run(built: &BuiltScene) -> Result<(Outcome, Summary), RunError> {
    run_progress(built, false)
}

/// Runs a built scene for at most `steps` time steps (or to its stop rule) and summarises it:
/// the timing mode of the side-by-side comparison with the peers.
///
/// # Errors
/// [`SoftError`] from the engine.
pub fn run_soft_steps(built: &BuiltScene, steps: u64) -> Result<(SoftOutcome, Summary), SoftError> {
    run_soft_with(built, steps, &mut ())
}

/// The peers' scene (`shared/peers/scenes/params.lmp`) on a data file: LSD as printed with
/// k_n = 2e5 N/m for both classes, e_pp = 0.99, e_pg = 0.84, Cundall–Strack k_t = 2/7 k_n,
/// μ = 0.3, no tangential damping, dt = 2.03164903e-7 s, skin 0.4 mm, velocity Verlet (the
/// peers' `nve/sphere`), type 2 frozen.
pub fn peer_scene(data_path: &str) -> crate::scene::Scene {
    let mut s = crate::scene::Scene::thesis_default();
    s.bed = crate::scene::BedSpec::File {
        path: data_path.into(),
        frozen_type: 2,
    };
    s.blobs.clear();
    s.contact.normal = tamis_soft::NormalChoice::Lsd;
    s.contact.k_npg = 2e5;
    s.contact.k_npp = 2e5;
    s.contact.k_t_over_k_n = Some(2.0 / 7.0);
    s.dt = Some(2.03164903e-07);
    s.skin = Some(4e-4);
    s.integrator = tamis_integrate::Scheme::VelocityVerletHalf;
    s
}
