//! The serde-described percolation scene (Lominé 2007 §3.5.3 and chapter 4) and its resolution
//! into an engine run.
//!
//! A [`Scene`] says what to simulate — the bed (Powell packing, or a LAMMPS/LIGGGHTS data
//! file), one or two blobs, materials, pair laws per contact class, effects, integrator, time
//! step, gravity, observers, stop rule, outputs — and which engine runs it: the soft-sphere
//! engine (`tamis-soft`, the default) or the event-driven one (`tamis-event`, its settings in
//! [`EventSpec`]). [`Scene::build`] validates it — every runtime choice (search method,
//! integrator, law combination, effects) is resolved and checked there, so a scene that builds
//! also starts — and produces the initial [`System`] with the settings of both engines, plus
//! warnings. Every error names the value and the bound. [`BuiltScene::run`] runs it on the
//! scene's engine. [`Scene::thesis_default`] is the thesis's soft-sphere set-up (choices for
//! the values the thesis leaves unstated are documented in `docs/soft.md`).

mod build;
mod check;
mod error;
mod file;
mod keys;

use serde::{Deserialize, Serialize};
use tamis_core::{Material, StopRule, System};
use tamis_event::{EventConfig, RootMethod, TcPairRule};
use tamis_integrate::Scheme;
use tamis_soft::{NormalChoice, RunChoice, SoftConfig, TangentialChoice};

pub use check::{
    BYTES_PER_BED_SPHERE, BYTES_PER_PARTICLE, CheckReport, ContactClassReport, FIXED_BYTES,
    NS_PER_PARTICLE_STEP, TYPICAL_VELOCITY_OVER_SQRT_GD, estimates,
};
pub use error::SceneError;
pub use file::{Location, SceneFile, SceneFileError, SceneFileErrorKind};
pub use keys::{KeyDoc, key_docs};

/// Geometric trapping threshold Φ_a = (2/√3 − 1)⁻¹ ≈ 6.46 (Lominé 2007 eq. (1.9)): below it a
/// particle can be too large for the narrowest neck of three touching bed spheres.
pub const PHI_A: f64 = 6.464101615137754;

/// Events allowed on top of [`EventSpec::max_events_per_particle`] × N: a short run of a few
/// particles still processes many sample and cell-crossing events, which do not scale with N.
pub const EVENT_BUDGET_FLOOR: u64 = 2_000_000;

/// The fixed bed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum BedSpec {
    /// A Powell sequential-deposition packing (Lominé 2007 §3.3).
    Powell {
        /// Mean bed-sphere diameter D, m.
        diameter: f64,
        /// Bed height H in units of D (thesis: 14).
        height_over_d: f64,
        /// Lateral periodic box side in units of D (square base).
        lateral_over_d: f64,
        /// Relative size dispersion (thesis 0.20, JSTAT 0.05).
        dispersion: f64,
        /// Packing seed.
        seed: u64,
    },
    /// A LAMMPS/LIGGGHTS `atom_style granular` data file: atoms of `frozen_type` form the bed;
    /// when the scene has no blobs, the file's other atoms are the mobile particles.
    File {
        /// Path to the data file.
        path: String,
        /// Atom type of the frozen bed (2 in the peer scenes).
        frozen_type: u32,
    },
}

/// One blob of identical particles, released at rest (or with `velocity`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlobSpec {
    /// Number of particles N (≥ 1).
    pub count: i64,
    /// Particle diameter d, m.
    pub diameter: f64,
    /// Index into [`Scene::particle_materials`].
    pub material: u16,
    /// Lateral centre (x, y), m; `None` = the centre of the box.
    pub centre_xy: Option<[f64; 2]>,
    /// Gap between the bed top and the blob bottom, m; `None` = one mean bed diameter
    /// (Lominé 2007 §3.3).
    pub gap: Option<f64>,
    /// Initial velocity, m/s.
    pub velocity: [f64; 3],
    /// Blob packing seed.
    pub seed: u64,
}

/// Contact laws and their per-class parameters (Lominé 2007 §3.5.3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactSpec {
    /// Normal law.
    pub normal: NormalChoice,
    /// Tangential law (ignored, i.e. frictionless, when `effects.friction` is false).
    pub tangential: TangentialChoice,
    /// Particle–grain normal stiffness k_npg, N/m.
    pub k_npg: f64,
    /// Particle–particle normal stiffness k_npp, N/m.
    pub k_npp: f64,
    /// Particle–grain restitution e_pg.
    pub e_pg: f64,
    /// Particle–particle restitution e_pp.
    pub e_pp: f64,
    /// Coulomb friction coefficient μ (both classes).
    pub mu: f64,
    /// Tangential stiffness as a fraction of k_n (`None`: eq. (3.47) with e_t = e_n, i.e. 2/7).
    pub k_t_over_k_n: Option<f64>,
    /// Contact conventions on which DEM codes differ (lever arm, tangential spring rotation);
    /// default the thesis's, `Conventions::LIGGGHTS` to reproduce LIGGGHTS 3.8 exactly.
    #[serde(default)]
    pub conventions: tamis_contact::Conventions,
}

/// Effects switched on or off.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Effects {
    /// Tangential forces (friction).
    pub friction: bool,
    /// Integrate angular velocities (`None`: exactly when friction is on; `Some(true)` needs
    /// friction, since without it no torque ever acts).
    pub rotation: Option<bool>,
    /// Particle–particle contacts (false = tracer mode).
    pub particle_contacts: bool,
}

/// What is recorded.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObserverSpec {
    /// Interval between moment samples, s.
    pub sample_interval: f64,
    /// Depth of the first-passage plane H_init below the bed top, in units of D (Lominé 2007
    /// §4.2.2: 2).
    pub passage_depth_over_d: f64,
    /// Receptacle cell side, m (experiment: 10 mm).
    pub receptacle_cell: f64,
    /// Receptacle cells per side (experiment: 20).
    pub receptacle_cells: usize,
    /// Height of the exit floor, m: a particle exits when z − r reaches it (Lominé 2007
    /// §3.4.3); `None` = the floor of the box. The peers' "centre below z = d" is `Some(d/2)`.
    #[serde(default)]
    pub exit_floor_z: Option<f64>,
}

/// What `tamis run` writes into its output folder (the `[outputs]` section). Each output can be
/// switched off and has its own cadence; an interval of 0 switches a periodic output off. The
/// folder always holds `scene.toml` (the resolved scene), `run.json` (the resolved geometry and
/// provenance) and `summary.json`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Outputs {
    /// `exits.csv`, `passages.csv`, `trapped.csv`: one row per exit (id, t, x, y), first
    /// passage at H_init (id, t) and trapped particle (id, x, y, z, since).
    pub records: bool,
    /// `moments.csv`: the moment samples (t, particles inside, ⟨x⟩, ⟨y⟩, ⟨z⟩, ⟨Δz²⟩, ⟨ΔR²⟩),
    /// every `observers.sample_interval`.
    pub moments: bool,
    /// `energy.csv` cadence, simulated s (0 = off; soft engine only): kinetic, potential,
    /// elastic energy stored in the contacts, cumulative energy dissipated in normal and in
    /// tangential contacts.
    pub energy_interval: f64,
    /// ParaView snapshot cadence, simulated s (0 = off): `snapshots/particles_NNNNNN.vtu`
    /// with a `particles.pvd` time collection, and `bed.vtu` written once.
    pub vtk_interval: f64,
    /// Checkpoint cadence, simulated s (0 = off; soft engine only).
    pub checkpoint_interval: f64,
    /// Checkpoint cadence, wall-clock s (0 = off; soft engine only).
    pub checkpoint_wall_interval: f64,
    /// Checkpoints kept in `checkpoints/` (the newest ones; ≥ 1).
    pub checkpoints_kept: usize,
    /// `final.data`: the final state as a LAMMPS/LIGGGHTS data file.
    pub final_data: bool,
}

impl Default for Outputs {
    fn default() -> Self {
        Self {
            records: true,
            moments: true,
            energy_interval: 0.01,
            vtk_interval: 0.0,
            checkpoint_interval: 0.0,
            checkpoint_wall_interval: 600.0,
            checkpoints_kept: 2,
            final_data: false,
        }
    }
}

/// Which engine runs a scene.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EngineKind {
    /// `tamis-soft`: soft spheres, time-driven (Lominé 2007 §3.5); the default.
    #[default]
    Soft,
    /// `tamis-event`: inelastic hard spheres, event-driven, TC model (Lominé 2007 §3.4).
    Event,
}

impl EngineKind {
    /// Every engine, default first.
    pub const ALL: [EngineKind; 2] = [EngineKind::Soft, EngineKind::Event];

    /// The scene-file name (`"soft"`, `"event"`).
    pub fn key(self) -> &'static str {
        match self {
            EngineKind::Soft => "soft",
            EngineKind::Event => "event",
        }
    }

    /// Parses a [`EngineKind::key`].
    ///
    /// # Errors
    /// [`SceneError::UnknownName`] listing the valid keys.
    pub fn from_key(key: &str) -> Result<Self, SceneError> {
        Self::ALL
            .into_iter()
            .find(|e| e.key() == key)
            .ok_or_else(|| SceneError::UnknownName {
                what: "engine".into(),
                value: key.into(),
                valid: Self::ALL.map(EngineKind::key).join(", "),
            })
    }
}

/// Settings of the event-driven engine (the `[event]` section). The defaults are the thesis's
/// production ED (Lominé 2007 §3.4): TC model with t_c = 1e-6 s, the rest rule after 64
/// low-speed collisions, quartic roots by isolation, the "either" TC pair rule, no
/// particle–particle collisions through the periodic boundary, no event budget. Hard spheres
/// without friction or rotation: [`crate::percolation::event_engine`] drops both.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EventSpec {
    /// TC model duration t_c, s (eq. (3.17)); 0 disables it.
    pub t_c: f64,
    /// Consecutive low-speed collisions before a particle is put to rest (`None`: no rest
    /// rule; the speed threshold is `stop.rest_speed`).
    pub rest_collisions: Option<u32>,
    /// Quartic root method for moving–fixed contacts.
    pub root_method: RootMethod,
    /// Whose clock makes a particle–particle collision elastic under the TC model.
    pub tc_pair_rule: TcPairRule,
    /// Particle–particle collisions through the lateral periodic boundary (the thesis: no,
    /// Lominé 2007 §3.4.3).
    pub periodic_pairs: bool,
    /// Event budget per released particle (`None`: unlimited): the run ends with
    /// `EventStop::EventBudget` after this × N + [`EVENT_BUDGET_FLOOR`] events, instead of
    /// grinding on through ever shorter intervals; the particles still flying then count as
    /// still inside.
    pub max_events_per_particle: Option<u64>,
}

impl Default for EventSpec {
    fn default() -> Self {
        let d = EventConfig::default();
        Self {
            t_c: d.t_c,
            rest_collisions: d.rest.map(|r| r.collisions),
            root_method: d.root_method,
            tc_pair_rule: d.tc_pair_rule,
            periodic_pairs: d.periodic_pairs,
            max_events_per_particle: None,
        }
    }
}

fn default_rest_radius_over_d() -> f64 {
    0.5
}

fn default_gravity() -> f64 {
    tamis_core::G
}

/// A complete percolation scene. In a scene file every key is optional (see [`SceneFile`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Engine that runs the scene (default soft).
    #[serde(default)]
    pub engine: EngineKind,
    /// The fixed bed.
    pub bed: BedSpec,
    /// Bed material (density in kg/m³).
    pub bed_material: Material,
    /// Particle materials, referenced by [`BlobSpec::material`].
    pub particle_materials: Vec<Material>,
    /// One or two blobs; empty = take the mobile particles from the bed's data file.
    pub blobs: Vec<BlobSpec>,
    /// Face-to-face gap l_sep between two blobs along x, m (chapter 5).
    pub blob_separation: Option<f64>,
    /// Contact laws.
    pub contact: ContactSpec,
    /// Effects.
    pub effects: Effects,
    /// Integrator (soft engine; one of `tamis_soft::registry::SCHEMES`).
    pub integrator: Scheme,
    /// Soft engine's stepping: every particle at every step, or free flights as parabolas
    /// ([`tamis_soft::Stepping`]).
    #[serde(default)]
    pub stepping: tamis_soft::Stepping,
    /// Neighbour-search method (a `tamis_broadphase::Method` key).
    pub search: String,
    /// Time step, s (`None`: t_c/`dt_divisor` of the stiffest pair, Lominé 2007 §3.5.3).
    pub dt: Option<f64>,
    /// Divisor of the shortest contact time for the default time step (thesis: 100).
    pub dt_divisor: f64,
    /// Verlet skin, m (`None`: d/4).
    pub skin: Option<f64>,
    /// Gravitational acceleration along −z, m/s² (> 0; default `tamis_core::G`).
    #[serde(default = "default_gravity")]
    pub gravity: f64,
    /// Observers.
    pub observers: ObserverSpec,
    /// Stop rule (`rest_speed` is the event engine's rest threshold per collision).
    pub stop: StopRule,
    /// Soft engine's trapping rule: a particle confined within this many bed diameters of
    /// one position for `stop.rest_time` is trapped (default 0.5: one grain radius, about a
    /// pore; a wedged grain rolling to and fro in its pocket sweeps up to about D/4).
    #[serde(default = "default_rest_radius_over_d")]
    pub rest_radius_over_d: f64,
    /// Force-loop threads (results do not depend on it).
    pub threads: usize,
    /// What `tamis run` writes (every output's switch and cadence).
    #[serde(default)]
    pub outputs: Outputs,
    /// Event-driven engine settings (used when `engine = "event"`).
    #[serde(default)]
    pub event: EventSpec,
    /// Bounds checked before anything is allocated.
    #[serde(default)]
    pub limits: Limits,
}

/// Bounds a scene is checked against before any bed or blob is generated (the `[limits]`
/// section), so that a typo such as `count = 1000000000000` is refused at once instead of
/// exhausting the memory. Raise them in the scene file for a genuinely bigger run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Limits {
    /// Largest number of mobile particles (all blobs, or a data file's), default
    /// [`Limits::DEFAULT_MAX`] (about 80 GB at the measured ~0.8 kB per particle).
    pub max_particles: u64,
    /// Largest bed, in spheres, estimated before generation from the bed's volume at the
    /// Powell packing fraction 0.6 (Lominé 2007 §3.3), default [`Limits::DEFAULT_MAX`].
    pub max_bed_spheres: u64,
}

impl Limits {
    /// The default of both limits: 10⁸ (the packing generator's own `MAX_COUNT`).
    pub const DEFAULT_MAX: u64 = 100_000_000;
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            max_particles: Self::DEFAULT_MAX,
            max_bed_spheres: Self::DEFAULT_MAX,
        }
    }
}

/// A validated scene, ready to run on either engine.
#[derive(Debug, Clone)]
pub struct BuiltScene {
    /// Initial state.
    pub system: System,
    /// The engine the scene asks for.
    pub engine: EngineKind,
    /// Soft engine choices.
    pub choice: RunChoice,
    /// Soft engine run settings.
    pub config: SoftConfig,
    /// Event engine settings (its observers and stop rule are `config.observers` and
    /// `config.stop`).
    pub event: EventConfig,
    /// Warnings (e.g. D/d below Φ_a).
    pub warnings: Vec<String>,
    /// Mean bed diameter D, m.
    pub bed_diameter: f64,
    /// Particle diameter d (first blob or first particle), m.
    pub particle_diameter: f64,
    /// Bed top max(z + R), m.
    pub bed_top: f64,
    /// Receptacle centre (x, y), m (the first blob's lateral centre).
    pub receptacle_centre: [f64; 2],
    /// Receptacle cell side, m (`observers.receptacle_cell`).
    pub receptacle_cell: f64,
    /// Receptacle cells per side (`observers.receptacle_cells`).
    pub receptacle_cells: usize,
    /// Particle ids of each blob, in the order of [`Scene::blobs`] (empty when the particles
    /// come from a data file).
    pub blob_ids: Vec<std::ops::Range<u32>>,
    /// Shortest contact duration t_c of the soft contact classes, s.
    pub t_c: f64,
}

impl BuiltScene {
    /// Height of the first-passage plane H_init, m (Lominé 2007 §4.2.2; `None` if the
    /// observers have none).
    pub fn h_init(&self) -> Option<f64> {
        self.config.observers.passage_z
    }

    /// Runs the scene on its engine ([`BuiltScene::engine`]) to its stop rule and summarises
    /// it: the one entry drivers use, so that they never pick an engine path themselves.
    ///
    /// # Errors
    /// [`crate::percolation::RunError`] from the engine.
    pub fn run(
        &self,
    ) -> Result<
        (crate::percolation::Outcome, crate::percolation::Summary),
        crate::percolation::RunError,
    > {
        crate::percolation::run(self)
    }
}

impl Scene {
    /// The thesis's soft-sphere set-up (Lominé 2007 §3.5.3, chapter 4), with the unstated
    /// values fixed as documented in `docs/soft.md`: D = 16 mm glass bed (2500 kg/m³),
    /// d = 1.6 mm steel particles (7800 kg/m³), D/d = 10, H/D = 14, a 10 D × 10 D periodic
    /// base, 5 % uniform size dispersion of the bed, N = 1000 particles one D above the bed top,
    /// k_npg = 2e5 N/m, k_npp = 5e5 N/m, e_pg = 0.84, e_pp = 0.99, LSD normal (with the
    /// max(0, ·) fix (3.33)) + Cundall–Strack tangential with μ = 0.3 and k_t = 2/7 k_n,
    /// rotation on, velocity Verlet, dt = t_c/100 of the stiffest pair, g = 9.81 m/s², on the
    /// soft engine ([`EventSpec::default`] for the event engine).
    pub fn thesis_default() -> Self {
        let d_bed = 0.016;
        let d = 0.0016;
        Self {
            engine: EngineKind::Soft,
            bed: BedSpec::Powell {
                diameter: d_bed,
                height_over_d: 14.0,
                lateral_over_d: 10.0,
                dispersion: 0.05,
                seed: 1,
            },
            bed_material: Material::glass(),
            particle_materials: vec![Material::steel()],
            blobs: vec![BlobSpec {
                count: 1000,
                diameter: d,
                material: 0,
                centre_xy: None,
                gap: None,
                velocity: [0.0; 3],
                seed: 2,
            }],
            blob_separation: None,
            contact: ContactSpec {
                normal: NormalChoice::LsdNoAttraction,
                tangential: TangentialChoice::CundallStrack,
                k_npg: 2e5,
                k_npp: 5e5,
                e_pg: 0.84,
                e_pp: 0.99,
                mu: 0.3,
                k_t_over_k_n: None,
                conventions: tamis_contact::Conventions::THESIS,
            },
            effects: Effects {
                friction: true,
                rotation: None,
                particle_contacts: true,
            },
            integrator: Scheme::VelocityVerletHalf,
            stepping: tamis_soft::Stepping::Plain,
            search: tamis_broadphase::Method::DEFAULT.key().to_string(),
            dt: None,
            dt_divisor: 100.0,
            skin: None,
            gravity: tamis_core::G,
            observers: ObserverSpec {
                sample_interval: 1e-2,
                passage_depth_over_d: 2.0,
                receptacle_cell: 0.01,
                receptacle_cells: 20,
                exit_floor_z: None,
            },
            stop: StopRule {
                time_cap: 30.0,
                rest_speed: 1e-3,
                rest_time: 0.5,
            },
            rest_radius_over_d: default_rest_radius_over_d(),
            threads: 1,
            outputs: Outputs::default(),
            event: EventSpec::default(),
            limits: Limits::default(),
        }
    }

    /// [`Scene::thesis_default`] on a smaller Powell bed — `height_over_d` × `lateral_over_d`²
    /// bed diameters, the same D, dispersion and seed — with `particles` particles: the scene
    /// of tests, benches and quick checks.
    pub fn small(height_over_d: f64, lateral_over_d: f64, particles: i64) -> Self {
        let mut s = Self::thesis_default();
        if let BedSpec::Powell {
            height_over_d: h,
            lateral_over_d: l,
            ..
        } = &mut s.bed
        {
            *h = height_over_d;
            *l = lateral_over_d;
        }
        s.blobs[0].count = particles;
        s
    }

    /// Sets every random seed of the scene from one: the Powell bed's seed is `seed`, blob k's
    /// is `seed · 1_000_003 + k + 1` (so one "seed 1" means the same bed and blobs in every
    /// driver, and blobs never share a seed with each other or with a nearby bed seed). A
    /// data-file bed has no seed.
    pub fn reseed(&mut self, seed: u64) {
        if let BedSpec::Powell { seed: s, .. } = &mut self.bed {
            *s = seed;
        }
        for (k, b) in self.blobs.iter_mut().enumerate() {
            b.seed = seed.wrapping_mul(1_000_003).wrapping_add(k as u64 + 1);
        }
    }

    /// Parses a scene from TOML: [`Scene::load`] with origin `"scene"` and no overrides. Every
    /// key left out takes its default; an unknown key is an error.
    ///
    /// # Errors
    /// [`SceneError::File`] with the located [`SceneFileError`].
    pub fn from_toml(text: &str) -> Result<Self, SceneError> {
        Ok(Self::load(text, "scene", &[])?)
    }

    /// Parses a scene file's `text` (named `origin` in messages) and applies the `--set`
    /// `overrides` (`"contact.e_pg=0.6"`); see [`SceneFile::parse`]. To locate the errors of a
    /// later [`Scene::build`], keep the [`SceneFile`] (its `build`), or use
    /// [`SceneFileError::from_build`].
    ///
    /// # Errors
    /// [`SceneFileError`], located at the line and column of the key (or at the override).
    pub fn load(text: &str, origin: &str, overrides: &[String]) -> Result<Self, SceneFileError> {
        SceneFile::parse(text, origin, overrides).map(|f| f.scene)
    }

    /// The default scene ([`Scene::thesis_default`]) as a scene file with every key, optional
    /// ones included as commented-out lines, each commented with its meaning, unit, allowed
    /// values and the thesis section it comes from. It parses back to exactly
    /// [`Scene::thesis_default`].
    pub fn default_toml() -> String {
        Self::thesis_default()
            .to_toml_resolved()
            .expect("the default scene serialises")
    }

    /// This scene as a commented scene file with every key (the layout of
    /// [`Scene::default_toml`]): what `tamis scene show` prints and the run folder's
    /// `scene.toml` holds. It parses back to `self`.
    ///
    /// # Errors
    /// [`SceneError::TomlWrite`] if serialisation fails.
    pub fn to_toml_resolved(&self) -> Result<String, SceneError> {
        keys::render(self)
    }

    /// Renders the scene as TOML.
    ///
    /// # Errors
    /// [`SceneError::TomlWrite`] if serialisation fails.
    pub fn to_toml(&self) -> Result<String, SceneError> {
        Ok(toml::to_string(self)?)
    }
}

#[cfg(test)]
mod tests;
