//! The serde-described percolation scene (thesis §3.5.3 and chapter 4) and its resolution into
//! an engine run.
//!
//! A [`Scene`] says what to simulate — the bed (Powell packing, or a LAMMPS/LIGGGHTS data
//! file), one or two blobs, materials, pair laws per contact class, effects, integrator, time
//! step, observers, stop rule, outputs — and [`Scene::build`] validates it and produces the
//! initial [`System`], the engine choices and the run settings, plus warnings. Every error
//! names the value and the bound. [`Scene::thesis_default`] is the thesis's soft-sphere set-up
//! (choices for the values the thesis leaves unstated are documented in `docs/soft.md`).

use serde::{Deserialize, Serialize};
use tamis_core::{
    DVec3, Domain, Material, MaterialTable, ObserverConfig, PairProps, Particles, StopRule, System,
};
use tamis_integrate::Scheme;
use tamis_soft::{LawChoice, NormalChoice, PairParams, RunChoice, SoftConfig, TangentialChoice};
use thiserror::Error;

/// Geometric trapping threshold Φ_a = (2/√3 − 1)⁻¹ ≈ 6.46 (thesis (1.9)): below it a particle
/// can be too large for the narrowest neck of three touching bed spheres.
pub const PHI_A: f64 = 6.464101615137754;

/// Scene errors; each names the parameter, its value and the bound.
#[derive(Debug, Error)]
pub enum SceneError {
    /// A value is out of range.
    #[error("{what} = {value} is invalid: {bound}")]
    Invalid {
        /// The parameter.
        what: String,
        /// Its value.
        value: f64,
        /// The bound.
        bound: String,
    },
    /// The blob overlaps the bed.
    #[error(
        "blob {blob} overlaps the bed: particle at z = {z:.6} m is {overlap:.3e} m inside bed sphere {grain} (blob bottom must clear the bed top {bed_top:.6} m)"
    )]
    BlobOverlapsBed {
        /// Blob index.
        blob: usize,
        /// Height of the offending particle, m.
        z: f64,
        /// Overlap depth, m.
        overlap: f64,
        /// Bed sphere index.
        grain: usize,
        /// Bed top, m.
        bed_top: f64,
    },
    /// TOML could not be read or written.
    #[error("scene TOML: {0}")]
    Toml(String),
    /// The packing generator failed.
    #[error("packing: {0}")]
    Packing(String),
    /// A data file could not be used.
    #[error(transparent)]
    Lammps(#[from] crate::io::lammps::LammpsError),
    /// The shared model rejected the state.
    #[error(transparent)]
    Core(#[from] tamis_core::CoreError),
    /// The contact-law derivations rejected a parameter.
    #[error("contact: {0}")]
    Contact(String),
    /// The time step is too large.
    #[error("{0}")]
    TimeStep(String),
}

fn invalid(what: impl Into<String>, value: f64, bound: impl Into<String>) -> SceneError {
    SceneError::Invalid {
        what: what.into(),
        value,
        bound: bound.into(),
    }
}

/// The fixed bed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum BedSpec {
    /// A Powell sequential-deposition packing (thesis §3.3).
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
    /// (thesis §3.3).
    pub gap: Option<f64>,
    /// Initial velocity, m/s.
    pub velocity: [f64; 3],
    /// Blob packing seed.
    pub seed: u64,
}

/// Contact laws and their per-class parameters (thesis §3.5.3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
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
    /// Tangential stiffness as a fraction of k_n (`None`: (3.47) with e_t = e_n, i.e. 2/7).
    pub k_t_over_k_n: Option<f64>,
    /// Contact conventions on which DEM codes differ (lever arm, tangential spring rotation);
    /// default the thesis's, `Conventions::LIGGGHTS` to reproduce LIGGGHTS 3.8 exactly.
    #[serde(default)]
    pub conventions: tamis_contact::Conventions,
}

/// Effects switched on or off.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Effects {
    /// Tangential forces (friction).
    pub friction: bool,
    /// Integrate angular velocities (`None`: exactly when friction is on).
    pub rotation: Option<bool>,
    /// Particle–particle contacts (false = tracer mode).
    pub particle_contacts: bool,
}

/// What is recorded.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ObserverSpec {
    /// Interval between moment samples, s.
    pub sample_interval: f64,
    /// Depth of the first-passage plane H_init below the bed top, in units of D (thesis §4.2.2: 2).
    pub passage_depth_over_d: f64,
    /// Receptacle cell side, m (experiment: 10 mm).
    pub receptacle_cell: f64,
    /// Receptacle cells per side (experiment: 20).
    pub receptacle_cells: usize,
    /// Height of the exit floor, m: a particle exits when z − r reaches it (thesis §3.4.3);
    /// `None` = the floor of the box. The peers' "centre below z = d" is `Some(d/2)`.
    #[serde(default)]
    pub exit_floor_z: Option<f64>,
}

/// Files written by the drivers.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Outputs {
    /// Write the summary JSON here.
    pub summary_json: Option<String>,
    /// Write the observations (bincode) here.
    pub observations: Option<String>,
    /// Write the final state as a LAMMPS data file here.
    pub final_data: Option<String>,
}

fn default_rest_radius_over_d() -> f64 {
    0.5
}

/// A complete percolation scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scene {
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
    /// Integrator.
    pub integrator: Scheme,
    /// Neighbour-search method (a `tamis_broadphase::Method` key).
    pub search: String,
    /// Time step, s (`None`: t_c/`dt_divisor` of the stiffest pair, §3.5.3).
    pub dt: Option<f64>,
    /// Divisor of the shortest contact time for the default time step (thesis: 100).
    pub dt_divisor: f64,
    /// Verlet skin, m (`None`: d/4).
    pub skin: Option<f64>,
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
    /// Output files.
    pub outputs: Outputs,
}

/// A validated scene, ready to run.
#[derive(Debug, Clone)]
pub struct BuiltScene {
    /// Initial state.
    pub system: System,
    /// Engine choices.
    pub choice: RunChoice,
    /// Run settings.
    pub config: SoftConfig,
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
    /// Shortest contact duration t_c, s.
    pub t_c: f64,
}

impl Scene {
    /// The thesis's soft-sphere set-up (§3.5.3, chapter 4), with the unstated values fixed as
    /// documented in `docs/soft.md`: D = 16 mm glass bed (2500 kg/m³), d = 1.6 mm steel
    /// particles (7800 kg/m³), D/d = 10, H/D = 14, a 10 D × 10 D periodic base, 5 % uniform
    /// size dispersion of the bed, N = 1000 particles one D above the bed top,
    /// k_npg = 2e5 N/m, k_npp = 5e5 N/m, e_pg = 0.84, e_pp = 0.99, LSD normal (with the
    /// max(0, ·) fix (3.33)) + Cundall–Strack tangential with μ = 0.3 and k_t = 2/7 k_n,
    /// rotation on, velocity Verlet, dt = t_c/100 of the stiffest pair.
    pub fn thesis_default() -> Self {
        let d_bed = 0.016;
        let d = 0.0016;
        Self {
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
            search: tamis_broadphase::Method::DEFAULT.key().to_string(),
            dt: None,
            dt_divisor: 100.0,
            skin: None,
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
        }
    }

    /// Parses a scene from TOML.
    ///
    /// # Errors
    /// [`SceneError::Toml`] with the parser's message (it names the key).
    pub fn from_toml(text: &str) -> Result<Self, SceneError> {
        toml::from_str(text).map_err(|e| SceneError::Toml(e.to_string()))
    }

    /// Renders the scene as TOML.
    ///
    /// # Errors
    /// [`SceneError::Toml`] if serialisation fails.
    pub fn to_toml(&self) -> Result<String, SceneError> {
        toml::to_string(self).map_err(|e| SceneError::Toml(e.to_string()))
    }

    fn check_restitution(what: &str, e: f64) -> Result<(), SceneError> {
        if !(e > 0.0 && e <= 1.0) {
            return Err(invalid(what, e, "must lie in (0, 1]"));
        }
        Ok(())
    }

    fn check_positive(what: &str, v: f64) -> Result<(), SceneError> {
        if !(v.is_finite() && v > 0.0) {
            return Err(invalid(what, v, "must be finite and > 0"));
        }
        Ok(())
    }

    /// Validates the scene and builds the initial state and run settings.
    ///
    /// # Errors
    /// [`SceneError`] naming the first bad value.
    pub fn build(&self) -> Result<BuiltScene, SceneError> {
        let mut warnings = Vec::new();
        let c = &self.contact;
        Self::check_restitution("contact.e_pg", c.e_pg)?;
        Self::check_restitution("contact.e_pp", c.e_pp)?;
        Self::check_positive("contact.k_npg (N/m)", c.k_npg)?;
        Self::check_positive("contact.k_npp (N/m)", c.k_npp)?;
        if !(c.mu.is_finite() && c.mu >= 0.0) {
            return Err(invalid("contact.mu", c.mu, "must be finite and >= 0"));
        }
        Self::check_positive("dt_divisor", self.dt_divisor)?;
        if self.threads == 0 {
            return Err(invalid("threads", 0.0, "must be >= 1"));
        }
        self.stop.validate()?;
        if self.particle_materials.is_empty() {
            return Err(invalid(
                "particle_materials (count)",
                0.0,
                "at least one particle material is needed",
            ));
        }
        if self.blobs.len() > 2 {
            return Err(invalid(
                "blobs (count)",
                self.blobs.len() as f64,
                "one or two blobs",
            ));
        }
        for (k, b) in self.blobs.iter().enumerate() {
            if b.count < 1 {
                return Err(invalid(
                    format!("blobs[{k}].count (N)"),
                    b.count as f64,
                    "must be >= 1",
                ));
            }
            Self::check_positive(&format!("blobs[{k}].diameter (m)"), b.diameter)?;
            if b.material as usize >= self.particle_materials.len() {
                return Err(invalid(
                    format!("blobs[{k}].material"),
                    b.material as f64,
                    format!(
                        "must be < {} (particle_materials)",
                        self.particle_materials.len()
                    ),
                ));
            }
        }
        // Materials: 0 = bed, 1.. = particle materials.
        let mut mats = vec![self.bed_material.clone()];
        mats.extend(self.particle_materials.iter().cloned());
        let mut materials = MaterialTable::new(mats, PairProps::smooth(c.e_pp))?;
        let nm = materials.len() as u16;
        for a in 1..nm {
            materials.set_pair(
                a,
                0,
                PairProps {
                    restitution: c.e_pg,
                    tangential_restitution: -1.0,
                    friction: c.mu,
                },
            )?;
            for b in 1..nm {
                materials.set_pair(
                    a,
                    b,
                    PairProps {
                        restitution: c.e_pp,
                        tangential_restitution: -1.0,
                        friction: c.mu,
                    },
                )?;
            }
        }
        let rotation = self.effects.rotation.unwrap_or(self.effects.friction);
        // Bed (and possibly particles) first.
        let (domain, bed, file_particles) = match &self.bed {
            BedSpec::Powell {
                diameter,
                height_over_d,
                lateral_over_d,
                dispersion,
                seed,
            } => {
                Self::check_positive("bed.diameter (m)", *diameter)?;
                Self::check_positive("bed.height_over_d (H/D)", *height_over_d)?;
                Self::check_positive("bed.lateral_over_d", *lateral_over_d)?;
                let l = lateral_over_d * diameter;
                let h = height_over_d * diameter;
                let est = (tamis_packing::powell::ESTIMATED_PACKING_FRACTION * l * l * h
                    / (std::f64::consts::PI / 6.0 * diameter.powi(3))
                    * 1.5)
                    .ceil() as usize
                    + 16;
                let params = tamis_packing::PowellParams::new(est, *diameter, (l, l))
                    .with_dispersion(*dispersion, tamis_packing::Distribution::Uniform)
                    .with_seed(*seed)
                    .with_max_height(h);
                let packing = tamis_packing::generate(&params)
                    .map_err(|e| SceneError::Packing(e.to_string()))?;
                let domain = packing.domain;
                (domain, packing.into_bed(0), None)
            }
            BedSpec::File { path, frozen_type } => {
                let data = crate::io::lammps::LammpsData::read(path)?;
                let sys = data.to_system(*frozen_type, PairProps::smooth(c.e_pg), rotation)?;
                let mut bed = sys.bed;
                bed.material.iter_mut().for_each(|m| *m = 0);
                (sys.domain, bed, Some(sys.particles))
            }
        };
        if bed.is_empty() {
            return Err(invalid("bed (sphere count)", 0.0, "the bed has no spheres"));
        }
        let bed_top = bed.top().unwrap_or(0.0);
        let bed_d = 2.0 * bed.radius.iter().sum::<f64>() / bed.len() as f64;
        let mut particles = Particles::new(rotation);
        let mut receptacle_centre = [
            domain.lo().x + 0.5 * domain.lengths().x,
            domain.lo().y + 0.5 * domain.lengths().y,
        ];
        let mut top_needed = bed_top;
        if self.blobs.is_empty() {
            let fp = file_particles.ok_or_else(|| {
                invalid("blobs (count)", 0.0, "a Powell bed needs at least one blob")
            })?;
            if fp.is_empty() {
                return Err(invalid(
                    "blobs (count)",
                    0.0,
                    "the data file has no mobile particles",
                ));
            }
            let m = &self.particle_materials[0];
            for i in 0..fp.len() {
                let r = fp.radius[i];
                particles.push(fp.id[i], fp.pos[i], fp.vel[i], r, fp.mass[i], 1);
                if let (Some(w), Some(src)) = (&mut particles.omega, &fp.omega) {
                    *w.last_mut().expect("pushed") = src[i];
                }
                let _ = m;
            }
            let n = particles.len() as f64;
            let mean = particles.pos.iter().copied().sum::<DVec3>() / n;
            receptacle_centre = [mean.x, mean.y];
            top_needed = particles.pos.iter().map(|p| p.z).fold(top_needed, f64::max);
        } else {
            let mut params = Vec::new();
            for b in &self.blobs {
                let gap = b.gap.unwrap_or(bed_d);
                if !(gap.is_finite()) {
                    return Err(invalid("blob gap (m)", gap, "must be finite"));
                }
                let cxy = b.centre_xy.unwrap_or(receptacle_centre);
                let mut p = tamis_packing::BlobParams::new(
                    b.count as usize,
                    b.diameter,
                    (cxy[0], cxy[1]),
                    bed_top + gap,
                );
                p.seed = b.seed;
                params.push(p);
            }
            let blobs = if params.len() == 2 {
                let l_sep = self.blob_separation.ok_or_else(|| {
                    invalid(
                        "blob_separation (l_sep, m)",
                        f64::NAN,
                        "required with two blobs",
                    )
                })?;
                let (a, b) = tamis_packing::blob_pair(&params[0], &params[1], l_sep)
                    .map_err(|e| SceneError::Packing(e.to_string()))?;
                vec![a, b]
            } else {
                vec![
                    tamis_packing::blob(&params[0])
                        .map_err(|e| SceneError::Packing(e.to_string()))?,
                ]
            };
            if let Some(c) = self.blobs[0].centre_xy {
                receptacle_centre = c;
            }
            let mut next_id = 0u32;
            for (k, (blob, spec)) in blobs.iter().zip(&self.blobs).enumerate() {
                let mat = &self.particle_materials[spec.material as usize];
                let r = 0.5 * spec.diameter;
                let m = mat.sphere_mass(r);
                for c in &blob.centers {
                    particles.push(
                        next_id,
                        *c,
                        DVec3::from_array(spec.velocity),
                        r,
                        m,
                        spec.material + 1,
                    );
                    next_id += 1;
                }
                // Blob–bed overlap check (brute force: runs once).
                for c in &blob.centers {
                    for g in 0..bed.len() {
                        let dist = domain.delta(*c, bed.pos[g]).length();
                        let ov = r + bed.radius[g] - dist;
                        if ov > 0.0 {
                            return Err(SceneError::BlobOverlapsBed {
                                blob: k,
                                z: c.z,
                                overlap: ov,
                                grain: g,
                                bed_top,
                            });
                        }
                    }
                }
                top_needed = blob
                    .centers
                    .iter()
                    .map(|p| p.z + r)
                    .fold(top_needed, f64::max);
            }
        }
        let d = particles
            .radius
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min)
            * 2.0;
        let d_max = particles.max_radius() * 2.0;
        if bed_d / d_max < PHI_A {
            warnings.push(format!(
                "D/d = {:.3} is below the trapping threshold Phi_a = {PHI_A:.3} (thesis (1.9)): particles of d = {d_max:e} m can be trapped by the bed's narrowest necks",
                bed_d / d_max
            ));
        }
        // The box: room above the highest particle for bounces (free flight from the release
        // height with e <= 1 cannot rise above it; 2 D of margin).
        let domain = Domain::new(
            domain.lo(),
            DVec3::new(
                domain.hi().x,
                domain.hi().y,
                (top_needed + 2.0 * bed_d).max(domain.hi().z),
            ),
            [true, true, false],
        )?;
        // Contact classes: reference effective masses (mean particle mass).
        let m_mean = particles.mass.iter().sum::<f64>() / particles.len() as f64;
        let kt = |k_n: f64| c.k_t_over_k_n.map(|f| f * k_n);
        let pg = PairParams {
            k_n: c.k_npg,
            e_n: c.e_pg,
            k_t: kt(c.k_npg),
            mu: c.mu,
            m_ij: m_mean,
        };
        let pp = PairParams {
            k_n: c.k_npp,
            e_n: c.e_pp,
            k_t: kt(c.k_npp),
            mu: c.mu,
            m_ij: 0.5 * m_mean,
        };
        let t_c = [(&pg, pg.m_ij), (&pp, pp.m_ij)]
            .iter()
            .filter(|(p, _)| self.effects.particle_contacts || p.k_n == pg.k_n && p.e_n == pg.e_n)
            .map(|(p, m)| tamis_contact::derive::lsd_contact_time(p.e_n, p.k_n, *m))
            .collect::<Result<Vec<f64>, _>>()
            .map_err(|e| SceneError::Contact(e.to_string()))?
            .into_iter()
            .fold(f64::INFINITY, f64::min);
        let dt = match self.dt {
            Some(dt) => dt,
            None => t_c / self.dt_divisor,
        };
        tamis_integrate::check_time_step(dt, t_c)
            .map_err(|e| SceneError::TimeStep(e.to_string()))?;
        let skin = self.skin.unwrap_or(0.25 * d);
        Self::check_positive("skin (m)", skin)?;
        let o = &self.observers;
        if let Some(z) = o.exit_floor_z.filter(|z| !z.is_finite()) {
            return Err(invalid(
                "observers.exit_floor_z (m)",
                z,
                "must be finite (or left out: the floor of the box)",
            ));
        }
        Self::check_positive("observers.sample_interval (s)", o.sample_interval)?;
        Self::check_positive("rest_radius_over_d", self.rest_radius_over_d)?;
        let config = SoftConfig {
            dt,
            skin,
            observers: ObserverConfig {
                sample_interval: o.sample_interval,
                passage_z: Some(bed_top - o.passage_depth_over_d * bed_d),
                exit_floor_z: o.exit_floor_z.unwrap_or(domain.lo().z),
            },
            stop: self.stop,
            threads: self.threads,
            rest_check_interval: 1e-3,
            rest_radius: self.rest_radius_over_d * bed_d,
            gravity: tamis_core::GRAVITY,
        };
        let choice = RunChoice {
            laws: LawChoice {
                normal: c.normal,
                tangential: if self.effects.friction {
                    c.tangential
                } else {
                    TangentialChoice::Frictionless
                },
            },
            scheme: self.integrator,
            rotation: self.effects.rotation,
            particle_contacts: self.effects.particle_contacts,
            search: self.search.clone(),
            pg,
            pp,
            conventions: c.conventions,
        };
        let system = System {
            domain,
            materials,
            bed,
            particles,
            time: 0.0,
        };
        system.validate()?;
        Ok(BuiltScene {
            system,
            choice,
            config,
            warnings,
            bed_diameter: bed_d,
            particle_diameter: d,
            bed_top,
            receptacle_centre,
            t_c,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small() -> Scene {
        let mut s = Scene::thesis_default();
        s.bed = BedSpec::Powell {
            diameter: 0.016,
            height_over_d: 3.0,
            lateral_over_d: 5.0,
            dispersion: 0.05,
            seed: 1,
        };
        s.blobs[0].count = 50;
        s
    }

    #[test]
    fn default_scene_builds_with_thesis_values() {
        let b = small().build().unwrap();
        assert!(b.warnings.is_empty(), "{:?}", b.warnings);
        assert_eq!(b.system.particles.len(), 50);
        assert!((b.bed_diameter / b.particle_diameter - 10.0).abs() < 0.2);
        // dt = t_c/100 of the stiffest (particle–particle, k = 5e5) pair.
        assert!((b.config.dt - b.t_c / 100.0).abs() < 1e-20);
        assert!(b.t_c > 1.2e-5 && b.t_c < 1.35e-5, "{}", b.t_c);
        let lowest = b
            .system
            .particles
            .pos
            .iter()
            .map(|p| p.z)
            .fold(f64::INFINITY, f64::min);
        assert!(lowest - 0.0008 >= b.bed_top + 0.9 * b.bed_diameter);
    }

    #[test]
    fn toml_round_trip() {
        let s = Scene::thesis_default();
        let t = s.to_toml().unwrap();
        assert_eq!(Scene::from_toml(&t).unwrap(), s);
    }

    #[test]
    fn the_peer_conventions_are_a_scene_key_that_reaches_the_engine() {
        let t = small().to_toml().unwrap();
        // A scene written before the key existed still loads, with the thesis's conventions.
        let old: String = t
            .lines()
            .filter(|l| !l.contains("lever_arm") && !l.contains("spring ="))
            .filter(|l| !l.contains("[contact.conventions]"))
            .map(|l| format!("{l}\n"))
            .collect();
        let s = Scene::from_toml(&old).unwrap();
        assert_eq!(s.contact.conventions, tamis_contact::Conventions::THESIS);
        let t = t.replace("lever_arm = \"radius\"", "lever_arm = \"contact_point\"");
        let t = t.replace("spring = \"rotate\"", "spring = \"project\"");
        let s = Scene::from_toml(&t).unwrap();
        assert_eq!(s.contact.conventions, tamis_contact::Conventions::LIGGGHTS);
        assert_eq!(
            s.build().unwrap().choice.conventions,
            tamis_contact::Conventions::LIGGGHTS
        );
        let mut nan_floor = small();
        nan_floor.observers.exit_floor_z = Some(f64::NAN);
        let e = nan_floor.build().unwrap_err().to_string();
        assert!(e.contains("exit_floor_z") && e.contains("finite"), "{e}");
        let bad = t.replace("lever_arm = \"contact_point\"", "lever_arm = \"centre\"");
        let e = Scene::from_toml(&bad).unwrap_err().to_string();
        assert!(e.contains("radius") && e.contains("contact_point"), "{e}");
    }

    #[test]
    fn bad_values_name_value_and_bound() {
        let mut s = small();
        s.blobs[0].count = -5;
        let e = s.build().unwrap_err().to_string();
        assert!(
            e.contains("count") && e.contains("-5") && e.contains(">= 1"),
            "{e}"
        );
        let mut s = small();
        s.contact.e_pg = 1.2;
        let e = s.build().unwrap_err().to_string();
        assert!(
            e.contains("e_pg") && e.contains("1.2") && e.contains("(0, 1]"),
            "{e}"
        );
        let mut s = small();
        s.contact.e_pp = 0.0;
        assert!(s.build().unwrap_err().to_string().contains("e_pp"));
        let mut s = small();
        s.dt = Some(5e-6);
        let e = s.build().unwrap_err().to_string();
        assert!(e.contains("dt = 5e-6") && e.contains("t_c/10"), "{e}");
        let mut s = small();
        s.blobs[0].gap = Some(-0.01);
        let e = s.build().unwrap_err().to_string();
        assert!(e.contains("overlaps the bed"), "{e}");
    }

    #[test]
    fn large_particles_warn_about_trapping() {
        let mut s = small();
        s.blobs[0].diameter = 0.016 / 5.0;
        s.blobs[0].count = 20;
        let b = s.build().unwrap();
        assert!(
            b.warnings
                .iter()
                .any(|w| w.contains("Phi_a = 6.464") && w.contains("D/d = 4.9")),
            "{:?}",
            b.warnings
        );
    }
}
