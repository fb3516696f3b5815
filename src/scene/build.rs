//! [`Scene::build`] in named steps: validate the values, resolve the runtime choices, the
//! material table, the bed, the particles (blobs or the data file's), the box, the contact
//! classes, the time step, then the soft engine's run configuration and the event engine's.
//! Every check the soft engine would make at start-up is made here, so a scene that builds
//! runs.

use tamis_analysis::transit;
use tamis_broadphase::Method;
use tamis_contact::{CundallStrack, LinearSpringDashpot, derive};
use tamis_core::{Bed, DVec3, Domain, MaterialTable, ObserverConfig, PairProps, Particles, System};
use tamis_event::{EventConfig, RestRule};
use tamis_soft::{LawChoice, NormalChoice, PairParams, RunChoice, SoftConfig, TangentialChoice};

use super::error::{conflict, invalid};
use super::{BedSpec, BuiltScene, EVENT_BUDGET_FLOOR, EngineKind, PHI_A, Scene, SceneError};

/// The runtime choices, resolved.
struct Choices {
    /// Integrate angular velocities.
    rotation: bool,
    /// The tangential slot actually used (frictionless when friction is off).
    tangential: TangentialChoice,
}

/// The bed, its box, and the mobile particles of a data file.
struct BedPart {
    domain: Domain,
    bed: Bed,
    file_particles: Option<Particles>,
    /// Why the bed is not what the scene asked for, if it is not.
    warning: Option<String>,
}

/// The mobile particles and what their placement decides.
struct Placed {
    particles: Particles,
    /// Receptacle centre (x, y), m.
    receptacle_centre: [f64; 2],
    /// Highest point the box must hold, m.
    top_needed: f64,
    /// Particle ids of each blob.
    blob_ids: Vec<std::ops::Range<u32>>,
}

fn check_restitution(what: &str, e: f64) -> Result<(), SceneError> {
    if !(e > 0.0 && e <= 1.0) {
        return Err(invalid(what, e, "must lie in (0, 1]"));
    }
    Ok(())
}

/// `v` finite and > 0; `unit` is said in the bound (`"N/m"`, or what the value is).
fn check_positive(what: &str, v: f64, unit: &str) -> Result<(), SceneError> {
    if !(v.is_finite() && v > 0.0) {
        return Err(invalid(what, v, format!("must be finite and > 0, {unit}")));
    }
    Ok(())
}

impl Scene {
    /// Validates the scene and builds the initial state and the settings of both engines.
    ///
    /// The cheap checks come first — every value's range, the limits, the runtime choices
    /// (search method, integrator, law combination, effects, as the soft engine's registry
    /// checks them), the event engine's settings, the contact laws and the time step of the
    /// blobs' particles — so a mistake is reported before any bed or blob is generated.
    ///
    /// # Errors
    /// [`SceneError`] naming the first bad value by its key path (`contact.e_pg`), unknown
    /// name (with the valid ones) or conflicting pair of settings.
    pub fn build(&self) -> Result<BuiltScene, SceneError> {
        let choices = self.validate_cheap()?;
        let materials = self.materials()?;
        let BedPart {
            domain,
            bed,
            file_particles,
            warning,
        } = self.build_bed(choices.rotation)?;
        if bed.is_empty() {
            return Err(invalid("bed", 0.0, "the bed has no spheres"));
        }
        let bed_top = bed.top().unwrap_or(0.0);
        let bed_d = 2.0 * bed.radius.iter().sum::<f64>() / bed.len() as f64;
        let placed = match file_particles {
            Some(fp) if self.blobs.is_empty() => {
                self.file_particles(fp, bed_top, choices.rotation)?
            }
            _ => self.place_blobs(&domain, &bed, bed_top, bed_d, choices.rotation)?,
        };
        let particles = placed.particles;
        let d = particles
            .radius
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min)
            * 2.0;
        let mut warnings: Vec<String> = warning
            .into_iter()
            .chain(Self::trapping_warning(bed_d, particles.max_radius() * 2.0))
            .collect();
        let domain = Self::room_above(&domain, placed.top_needed, bed_d)?;
        let (pg, pp) = self.contact_classes(&particles)?;
        let t_c = self.contact_time(&pg, &pp)?;
        let dt = self.time_step(t_c)?;
        let config = self.soft_config(dt, d, bed_top, bed_d, &domain)?;
        let choice = self.run_choice(&choices, pg, pp);
        let event = self.event_config(particles.len());
        warnings.extend(self.engine_warnings(dt, t_c, bed.len(), particles.len()));
        let system = System::new(domain, materials, bed, particles).map_err(|e| {
            let e = SceneError::from(e);
            match self.bed {
                BedSpec::File { .. } => e.at("bed.path"),
                BedSpec::Powell { .. } => e,
            }
        })?;
        Ok(BuiltScene {
            system,
            engine: self.engine,
            choice,
            config,
            event,
            warnings,
            bed_diameter: bed_d,
            particle_diameter: d,
            bed_top,
            receptacle_centre: placed.receptacle_centre,
            receptacle_cell: self.observers.receptacle_cell,
            receptacle_cells: self.observers.receptacle_cells,
            blob_ids: placed.blob_ids,
            t_c,
        })
    }

    /// Every check that needs no bed: the values, the limits, the runtime choices, the event
    /// settings, and the contact laws and time step of the blobs' particles.
    fn validate_cheap(&self) -> Result<Choices, SceneError> {
        self.validate()?;
        self.check_limits()?;
        let choices = self.resolve_choices()?;
        let released = self.blobs.iter().map(|b| b.count.max(0) as usize).sum();
        self.event_config(released)
            .validate()
            .map_err(|e| SceneError::from(e).at("event"))?;
        self.check_materials()?;
        self.check_blob_laws()?;
        Ok(choices)
    }

    /// The values that need nothing built: ranges, counts, indices.
    fn validate(&self) -> Result<(), SceneError> {
        let c = &self.contact;
        check_restitution("contact.e_pg", c.e_pg)?;
        check_restitution("contact.e_pp", c.e_pp)?;
        check_positive("contact.k_npg", c.k_npg, "N/m")?;
        check_positive("contact.k_npp", c.k_npp, "N/m")?;
        if !(c.mu.is_finite() && c.mu >= 0.0) {
            return Err(invalid("contact.mu", c.mu, "must be finite and >= 0"));
        }
        if let Some(f) = c.k_t_over_k_n {
            check_positive("contact.k_t_over_k_n", f, "a ratio")?;
        }
        check_positive("dt_divisor", self.dt_divisor, "a ratio")?;
        if let Some(dt) = self.dt {
            check_positive("dt", dt, "s")?;
        } else if self.dt_divisor < 10.0 {
            return Err(invalid(
                "dt_divisor",
                self.dt_divisor,
                "must be >= 10: dt = t_c/dt_divisor must resolve a contact in at least 10 steps \
                 (Lominé 2007 §3.5.3 uses 100)",
            ));
        }
        if let Some(skin) = self.skin {
            check_positive("skin", skin, "m")?;
        }
        check_positive("gravity", self.gravity, "m/s^2")?;
        if self.threads == 0 {
            return Err(invalid("threads", 0.0, "must be >= 1"));
        }
        if self.threads > tamis_soft::config::MAX_THREADS {
            return Err(invalid(
                "threads",
                self.threads as f64,
                format!(
                    "must be <= {} (the soft engine's bound; more threads than cores only slow \
                     the run)",
                    tamis_soft::config::MAX_THREADS
                ),
            ));
        }
        check_positive("stop.time_cap", self.stop.time_cap, "s")?;
        check_positive("stop.rest_speed", self.stop.rest_speed, "m/s")?;
        check_positive("stop.rest_time", self.stop.rest_time, "s")?;
        let o = &self.observers;
        if let Some(z) = o.exit_floor_z.filter(|z| !z.is_finite()) {
            return Err(invalid(
                "observers.exit_floor_z",
                z,
                "must be finite, m (or left out: the floor of the box)",
            ));
        }
        check_positive("observers.sample_interval", o.sample_interval, "s")?;
        if !o.passage_depth_over_d.is_finite() {
            return Err(invalid(
                "observers.passage_depth_over_d",
                o.passage_depth_over_d,
                "must be finite",
            ));
        }
        check_positive("observers.receptacle_cell", o.receptacle_cell, "m")?;
        if o.receptacle_cells == 0 {
            return Err(invalid("observers.receptacle_cells", 0.0, "must be >= 1"));
        }
        check_positive("rest_radius_over_d", self.rest_radius_over_d, "a ratio")?;
        self.validate_outputs()?;
        self.validate_event()?;
        self.validate_bed()?;
        if self.particle_materials.is_empty() {
            return Err(invalid(
                "particle_materials",
                0.0,
                "at least one particle material is needed",
            ));
        }
        if self.blobs.len() > 2 {
            return Err(invalid(
                "blobs",
                self.blobs.len() as f64,
                "one or two blobs",
            ));
        }
        if let Some(l) = self.blob_separation.filter(|l| !l.is_finite()) {
            return Err(invalid("blob_separation", l, "must be finite, m"));
        }
        for (k, b) in self.blobs.iter().enumerate() {
            if b.count < 1 {
                return Err(invalid(
                    format!("blobs[{k}].count"),
                    b.count as f64,
                    "must be >= 1",
                ));
            }
            check_positive(&format!("blobs[{k}].diameter"), b.diameter, "m")?;
            if b.material as usize >= self.particle_materials.len() {
                return Err(invalid(
                    format!("blobs[{k}].material"),
                    b.material as f64,
                    format!(
                        "must be < {} (the number of particle_materials)",
                        self.particle_materials.len()
                    ),
                ));
            }
            if let Some(gap) = b.gap.filter(|g| !g.is_finite()) {
                return Err(invalid(format!("blobs[{k}].gap"), gap, "must be finite, m"));
            }
            if let Some(c) = b
                .centre_xy
                .and_then(|c| c.into_iter().find(|v| !v.is_finite()))
            {
                return Err(invalid(
                    format!("blobs[{k}].centre_xy"),
                    c,
                    "every component must be finite, m",
                ));
            }
            if let Some(v) = b.velocity.into_iter().find(|v| !v.is_finite()) {
                return Err(invalid(
                    format!("blobs[{k}].velocity"),
                    v,
                    "every component must be finite, m/s",
                ));
            }
        }
        if self.blobs.len() == 2 && self.blob_separation.is_none() {
            return Err(conflict(
                &["blob_separation", "blobs[1]"],
                "two blobs without blob_separation",
                "give blob_separation = l_sep, the face-to-face gap between the blobs along x, m \
                 (Lominé 2007 ch. 5)",
            ));
        }
        if self.engine == EngineKind::Event && !self.effects.particle_contacts {
            return Err(conflict(
                &["effects.particle_contacts", "engine"],
                "effects.particle_contacts = false with engine = \"event\"",
                "the event-driven engine always collides particles with each other (it has no \
                 tracer mode): run tracers with engine = \"soft\", or set \
                 effects.particle_contacts = true",
            ));
        }
        if self.blobs.is_empty() && matches!(self.bed, BedSpec::Powell { .. }) {
            return Err(conflict(
                &["blobs", "bed.kind"],
                "blobs = [] with a Powell bed",
                "a generated bed has no particles of its own: give a [[blobs]] section (only a \
                 data-file bed can supply the particles)",
            ));
        }
        Ok(())
    }

    /// The `[outputs]` cadences and counts.
    fn validate_outputs(&self) -> Result<(), SceneError> {
        let o = &self.outputs;
        for (key, v) in [
            ("outputs.energy_interval", o.energy_interval),
            ("outputs.vtk_interval", o.vtk_interval),
            ("outputs.checkpoint_interval", o.checkpoint_interval),
            (
                "outputs.checkpoint_wall_interval",
                o.checkpoint_wall_interval,
            ),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(invalid(key, v, "must be finite and >= 0, s (0 = off)"));
            }
        }
        if o.checkpoints_kept == 0 {
            return Err(invalid("outputs.checkpoints_kept", 0.0, "must be >= 1"));
        }
        Ok(())
    }

    /// The `[bed]` values that need nothing built.
    fn validate_bed(&self) -> Result<(), SceneError> {
        match &self.bed {
            BedSpec::Powell {
                diameter,
                height_over_d,
                lateral_over_d,
                dispersion,
                ..
            } => {
                check_positive("bed.diameter", *diameter, "m")?;
                check_positive("bed.height_over_d", *height_over_d, "H/D")?;
                check_positive("bed.lateral_over_d", *lateral_over_d, "L/D")?;
                if !(dispersion.is_finite() && (0.0..1.0).contains(dispersion)) {
                    return Err(invalid(
                        "bed.dispersion",
                        *dispersion,
                        "must lie in [0, 1) (relative size dispersion; the thesis uses 0.20, JSTAT 0.05)",
                    ));
                }
            }
            BedSpec::File { path, frozen_type } => {
                if path.trim().is_empty() {
                    return Err(SceneError::UnknownName {
                        what: "bed.path".into(),
                        value: path.clone(),
                        valid: "the path of a LAMMPS/LIGGGHTS data file".into(),
                    });
                }
                if *frozen_type == 0 {
                    return Err(invalid(
                        "bed.frozen_type",
                        0.0,
                        "must be >= 1 (an atom type)",
                    ));
                }
            }
        }
        Ok(())
    }

    /// The particle count and the estimated bed size against `[limits]`.
    fn check_limits(&self) -> Result<(), SceneError> {
        let l = &self.limits;
        let n: u64 = self.blobs.iter().map(|b| b.count.max(0) as u64).sum();
        if n > l.max_particles {
            let key = if self.blobs.len() == 1 {
                "blobs[0].count".to_string()
            } else {
                "blobs".to_string()
            };
            return Err(invalid(
                key,
                n as f64,
                format!(
                    "more particles than limits.max_particles = {} (about {:.1} GB); raise \
                     limits.max_particles if you mean it",
                    l.max_particles,
                    n as f64 * super::check::BYTES_PER_PARTICLE / 1e9
                ),
            ));
        }
        if let Some(est) = self.estimated_bed_spheres()
            && est > l.max_bed_spheres as f64
            && let BedSpec::Powell {
                height_over_d,
                lateral_over_d,
                ..
            } = &self.bed
        {
            return Err(invalid(
                "bed.height_over_d",
                *height_over_d,
                format!(
                    "with bed.lateral_over_d = {lateral_over_d} the bed would hold about \
                     {est:.3e} spheres (0.6 H L² / (π D³/6)), more than limits.max_bed_spheres \
                     = {}; shrink bed.height_over_d or bed.lateral_over_d, or raise \
                     limits.max_bed_spheres",
                    l.max_bed_spheres
                ),
            ));
        }
        Ok(())
    }

    /// The Powell bed's sphere count, estimated from its volume at the random-packing fraction
    /// 0.6 (Lominé 2007 §3.3); `None` for a data-file bed.
    pub fn estimated_bed_spheres(&self) -> Option<f64> {
        match &self.bed {
            BedSpec::Powell {
                height_over_d,
                lateral_over_d,
                ..
            } => Some(
                0.6 * height_over_d * lateral_over_d * lateral_over_d
                    / (std::f64::consts::PI / 6.0),
            ),
            BedSpec::File { .. } => None,
        }
    }

    /// Each material, as the material table will check it.
    fn check_materials(&self) -> Result<(), SceneError> {
        let m = &self.bed_material;
        m.validate()
            .map_err(|e| SceneError::from(e).at("bed_material"))?;
        for (k, m) in self.particle_materials.iter().enumerate() {
            m.validate()
                .map_err(|e| SceneError::from(e).at(format!("particle_materials[{k}]")))?;
        }
        Ok(())
    }

    /// The contact laws and the time step for the blobs' particles, before anything is
    /// generated (the build derives them again from the placed particles).
    fn check_blob_laws(&self) -> Result<(), SceneError> {
        let n: f64 = self.blobs.iter().map(|b| b.count as f64).sum();
        if self.blobs.is_empty() || n <= 0.0 {
            return Ok(());
        }
        let m_mean = self
            .blobs
            .iter()
            .map(|b| {
                b.count as f64
                    * self.particle_materials[b.material as usize].sphere_mass(0.5 * b.diameter)
            })
            .sum::<f64>()
            / n;
        let (pg, pp) = self.pair_params(m_mean);
        for p in [&pg, &pp] {
            self.check_laws(p)?;
        }
        let t_c = self.contact_time(&pg, &pp)?;
        // Slack on top of the engine's: the estimate's mean mass may differ from the placed
        // particles' in the last bits; the build's own check is exact.
        if let Some(dt) = self.dt
            && dt > t_c / 10.0 * (1.0 + 1e-6)
        {
            return self.time_step(t_c).map(|_| ());
        }
        Ok(())
    }

    /// The `[event]` values, checked as `EventEngine::new` would.
    fn validate_event(&self) -> Result<(), SceneError> {
        let e = &self.event;
        if !(e.t_c.is_finite() && e.t_c >= 0.0) {
            return Err(invalid(
                "event.t_c",
                e.t_c,
                "must be finite and >= 0, s (0 disables the TC model)",
            ));
        }
        if e.rest_collisions == Some(0) {
            return Err(invalid(
                "event.rest_collisions",
                0.0,
                "must be >= 1 (or left out: no rest rule)",
            ));
        }
        if e.max_events_per_particle == Some(0) {
            return Err(invalid(
                "event.max_events_per_particle",
                0.0,
                "must be >= 1 (or left out: no budget)",
            ));
        }
        Ok(())
    }

    /// The runtime choices the soft engine's registry (`tamis_soft::with_engine`) would
    /// otherwise reject only after the bed is built: the search method key, the integrator,
    /// the law slots and the effects that need each other; then the registry's own check.
    fn resolve_choices(&self) -> Result<Choices, SceneError> {
        if Method::from_key(&self.search).is_none() {
            return Err(SceneError::UnknownName {
                what: "search".into(),
                value: self.search.clone(),
                valid: Method::ALL
                    .iter()
                    .map(|m| m.key())
                    .collect::<Vec<_>>()
                    .join(", "),
            });
        }
        let schemes = tamis_soft::registry::SCHEMES;
        if !schemes.contains(&self.integrator) {
            return Err(SceneError::UnknownName {
                what: "integrator".into(),
                value: format!("{:?}", self.integrator),
                valid: format!(
                    "{} (the soft engine's registry)",
                    schemes.map(|s| format!("{s:?}")).join(", ")
                ),
            });
        }
        let fx = &self.effects;
        if fx.friction && self.contact.tangential == TangentialChoice::Frictionless {
            return Err(conflict(
                &["contact.tangential", "effects.friction"],
                "effects.friction = true with contact.tangential = Frictionless",
                "friction needs a tangential law with a Coulomb cap (CundallStrack), \
                 or set effects.friction = false",
            ));
        }
        let tangential = if fx.friction {
            self.contact.tangential
        } else {
            TangentialChoice::Frictionless
        };
        if fx.rotation == Some(true) && tangential == TangentialChoice::Frictionless {
            return Err(conflict(
                &["effects.rotation", "effects.friction"],
                "effects.rotation = true without friction",
                "no torque would ever act: leave effects.rotation unset or false, or \
                 switch effects.friction on",
            ));
        }
        let choices = Choices {
            rotation: fx.rotation.unwrap_or(fx.friction),
            tangential,
        };
        // The registry's own check, on the choice the engine will get (the classes' values do
        // not enter it), in case it refuses more than the checks above.
        let (pg, pp) = self.pair_params(1.0);
        tamis_soft::registry::check_choice(&self.run_choice(&choices, pg, pp)).map_err(|e| {
            let key = match &e {
                tamis_soft::SoftError::UnknownSearch { .. } => "search",
                tamis_soft::SoftError::SchemeNotInRegistry { .. } => "integrator",
                _ => "effects.rotation",
            };
            SceneError::from(e).at(key)
        })?;
        Ok(choices)
    }

    /// The material table: 0 = bed, 1.. = the particle materials, with the scene's
    /// restitutions and friction per contact class.
    fn materials(&self) -> Result<MaterialTable, SceneError> {
        let c = &self.contact;
        let mut mats = vec![self.bed_material.clone()];
        mats.extend(self.particle_materials.iter().cloned());
        let mut materials = MaterialTable::new(mats, PairProps::smooth(c.e_pp))?;
        let class = |restitution| PairProps {
            restitution,
            tangential_restitution: -1.0,
            friction: c.mu,
        };
        let nm = materials.len() as u16;
        for a in 1..nm {
            materials.set_pair(a, 0, class(c.e_pg))?;
            for b in 1..nm {
                materials.set_pair(a, b, class(c.e_pp))?;
            }
        }
        Ok(materials)
    }

    /// The fixed bed and its box (and a data file's mobile particles).
    fn build_bed(&self, rotation: bool) -> Result<BedPart, SceneError> {
        match &self.bed {
            BedSpec::Powell {
                diameter,
                height_over_d,
                lateral_over_d,
                dispersion,
                seed,
            } => {
                let l = lateral_over_d * diameter;
                let h = height_over_d * diameter;
                // `filling` asks for more spheres than fit and lets the ceiling stop the
                // deposition; the bed depends on the seed and the ceiling only, not on the count.
                let params = tamis_packing::PowellParams::filling(h, *diameter, (l, l))
                    .with_dispersion(*dispersion, tamis_packing::Distribution::Uniform)
                    .with_seed(*seed);
                let packing =
                    tamis_packing::generate(&params).map_err(|e| SceneError::from(e).at("bed"))?;
                let r = &packing.report;
                let warning = (r.stop != tamis_packing::StopReason::MaxHeight).then(|| {
                    format!(
                        "the Powell bed stopped below H = {h} m ({:?} after {} spheres, top {} m)",
                        r.stop, r.placed, r.top
                    )
                });
                Ok(BedPart {
                    domain: packing.domain,
                    bed: packing.into_bed(0),
                    file_particles: None,
                    warning,
                })
            }
            BedSpec::File { path, frozen_type } => {
                let at_path =
                    |e: crate::io::lammps::LammpsError| SceneError::from(e).at("bed.path");
                let data = crate::io::lammps::LammpsData::read(path).map_err(at_path)?;
                let sys = data
                    .to_system(*frozen_type, PairProps::smooth(self.contact.e_pg), rotation)
                    .map_err(at_path)?;
                let mobile = sys.particles.len() as u64;
                if self.blobs.is_empty() && mobile > self.limits.max_particles {
                    return Err(invalid(
                        "bed.path",
                        mobile as f64,
                        format!(
                            "the data file holds more mobile particles than \
                             limits.max_particles = {}; raise limits.max_particles",
                            self.limits.max_particles
                        ),
                    ));
                }
                let mut bed = sys.bed;
                bed.material.iter_mut().for_each(|m| *m = 0);
                Ok(BedPart {
                    domain: sys.domain,
                    bed,
                    file_particles: Some(sys.particles),
                    warning: None,
                })
            }
        }
    }

    /// A data file's mobile particles (the scene has no blobs), all of the first particle
    /// material; the receptacle is centred under their mean position.
    fn file_particles(
        &self,
        fp: Particles,
        bed_top: f64,
        rotation: bool,
    ) -> Result<Placed, SceneError> {
        if fp.is_empty() {
            return Err(invalid(
                "blobs",
                0.0,
                "the data file has no mobile particles: give [[blobs]] or a file with atoms \
                 of a type other than bed.frozen_type",
            ));
        }
        let mut particles = Particles::new(rotation);
        for i in 0..fp.len() {
            particles.push(fp.id[i], fp.pos[i], fp.vel[i], fp.radius[i], fp.mass[i], 1);
            if let (Some(w), Some(src)) = (&mut particles.omega, &fp.omega) {
                *w.last_mut().expect("pushed") = src[i];
            }
        }
        let mean = particles.pos.iter().copied().sum::<DVec3>() / particles.len() as f64;
        let top_needed = particles.pos.iter().map(|p| p.z).fold(bed_top, f64::max);
        Ok(Placed {
            particles,
            receptacle_centre: [mean.x, mean.y],
            top_needed,
            blob_ids: Vec::new(),
        })
    }

    /// The blobs (one, or two `blob_separation` apart along x), each clear of the bed; ids
    /// run from 0 through the blobs in order, materials are 1 + the blob's particle material.
    fn place_blobs(
        &self,
        domain: &Domain,
        bed: &Bed,
        bed_top: f64,
        bed_d: f64,
        rotation: bool,
    ) -> Result<Placed, SceneError> {
        let Some(first) = self.blobs.first() else {
            return Err(invalid(
                "blobs",
                0.0,
                "a Powell bed needs at least one blob: give a [[blobs]] section",
            ));
        };
        let box_centre = [
            domain.lo().x + 0.5 * domain.lengths().x,
            domain.lo().y + 0.5 * domain.lengths().y,
        ];
        let params: Vec<tamis_packing::BlobParams> = self
            .blobs
            .iter()
            .map(|b| {
                let cxy = b.centre_xy.unwrap_or(box_centre);
                let mut p = tamis_packing::BlobParams::new(
                    b.count as usize,
                    b.diameter,
                    (cxy[0], cxy[1]),
                    bed_top + b.gap.unwrap_or(bed_d),
                );
                p.seed = b.seed;
                p
            })
            .collect();
        let blobs = if let [a, b] = &params[..] {
            let l_sep = self.blob_separation.ok_or_else(|| {
                invalid("blob_separation", f64::NAN, "required with two blobs, m")
            })?;
            let (a, b) = tamis_packing::blob_pair(a, b, l_sep)
                .map_err(|e| SceneError::from(e).at("blob_separation"))?;
            vec![a, b]
        } else {
            vec![tamis_packing::blob(&params[0]).map_err(|e| SceneError::from(e).at("blobs[0]"))?]
        };
        let mut particles = Particles::new(rotation);
        let mut top_needed = bed_top;
        let mut next_id = 0u32;
        let mut blob_ids = Vec::with_capacity(blobs.len());
        for (k, (blob, spec)) in blobs.iter().zip(&self.blobs).enumerate() {
            let start = next_id;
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
            blob_ids.push(start..next_id);
            clear_of_bed(k, &blob.centers, r, domain, bed, bed_top)?;
            top_needed = blob
                .centers
                .iter()
                .map(|p| p.z + r)
                .fold(top_needed, f64::max);
        }
        Ok(Placed {
            particles,
            receptacle_centre: first.centre_xy.unwrap_or(box_centre),
            top_needed,
            blob_ids,
        })
    }

    /// The warning when the largest particle can be trapped geometrically (D/d < Φ_a).
    fn trapping_warning(bed_d: f64, d_max: f64) -> Option<String> {
        (bed_d / d_max < PHI_A).then(|| {
            format!(
                "D/d = {:.3} is below the trapping threshold Phi_a = {PHI_A:.3} (Lominé 2007 eq. (1.9)): particles of d = {d_max:e} m can be trapped by the bed's narrowest necks",
                bed_d / d_max
            )
        })
    }

    /// The box, with room above the highest particle for bounces: free flight from the
    /// release height with e <= 1 cannot rise above it, so 2 D of margin is plenty.
    fn room_above(domain: &Domain, top_needed: f64, bed_d: f64) -> Result<Domain, SceneError> {
        Ok(domain.with_hi_z((top_needed + 2.0 * bed_d).max(domain.hi().z))?)
    }

    /// The two contact classes, with reference effective masses from the mean particle mass
    /// (Lominé 2007 §3.5.3: m_i for particle–grain, m_i/2 for equal particles), and their
    /// laws derived as the soft engine's registry derives them, so a bad combination fails
    /// here.
    fn contact_classes(
        &self,
        particles: &Particles,
    ) -> Result<(PairParams, PairParams), SceneError> {
        let m_mean = particles.mass.iter().sum::<f64>() / particles.len() as f64;
        let (pg, pp) = self.pair_params(m_mean);
        for p in [&pg, &pp] {
            self.check_laws(p)?;
        }
        Ok((pg, pp))
    }

    /// The two classes' parameters for a mean particle mass `m_mean`, kg.
    pub(crate) fn pair_params(&self, m_mean: f64) -> (PairParams, PairParams) {
        let c = &self.contact;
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
        (pg, pp)
    }

    /// Derives the class's laws (the registry's derivations: exact restitution targeting, k_t
    /// from eq. (3.47) unless given) only to surface their errors at build time.
    fn check_laws(&self, p: &PairParams) -> Result<(), SceneError> {
        let t = derive::Targeting::Exact;
        let normal = |e: tamis_contact::ContactError| SceneError::from(e).at("contact.normal");
        match self.contact.normal {
            NormalChoice::Lsd => {
                LinearSpringDashpot::<false>::from_restitution(p.e_n, p.k_n, p.m_ij, t)
                    .map_err(normal)?;
            }
            NormalChoice::LsdNoAttraction => {
                LinearSpringDashpot::<true>::from_restitution(p.e_n, p.k_n, p.m_ij, t)
                    .map_err(normal)?;
            }
        }
        if self.effects.friction && self.contact.tangential == TangentialChoice::CundallStrack {
            let tangential =
                |e: tamis_contact::ContactError| SceneError::from(e).at("contact.tangential");
            let k_t = match p.k_t {
                Some(k) => k,
                None => derive::tangential_stiffness(p.k_n, p.e_n, p.e_n).map_err(tangential)?,
            };
            CundallStrack::new(k_t, p.mu).map_err(tangential)?;
        }
        Ok(())
    }

    /// The shortest contact duration t_c of the classes that can touch (the particle–particle
    /// class only with particle contacts on), s.
    fn contact_time(&self, pg: &PairParams, pp: &PairParams) -> Result<f64, SceneError> {
        Ok([(pg, pg.m_ij), (pp, pp.m_ij)]
            .iter()
            .filter(|(p, _)| self.effects.particle_contacts || p.k_n == pg.k_n && p.e_n == pg.e_n)
            .map(|(p, m)| derive::lsd_contact_time(p.e_n, p.k_n, *m))
            .collect::<Result<Vec<f64>, _>>()
            .map_err(|e| SceneError::from(e).at("contact"))?
            .into_iter()
            .fold(f64::INFINITY, f64::min))
    }

    /// The time step: the scene's, or t_c/`dt_divisor` (Lominé 2007 §3.5.3: t_c/100); at most
    /// t_c/10 either way.
    fn time_step(&self, t_c: f64) -> Result<f64, SceneError> {
        let dt = self.dt.unwrap_or(t_c / self.dt_divisor);
        let key = if self.dt.is_some() {
            "dt"
        } else {
            "dt_divisor"
        };
        tamis_integrate::check_time_step(dt, t_c).map_err(|e| SceneError::from(e).at(key))?;
        Ok(dt)
    }

    /// The soft engine's run settings; the observers and stop rule serve both engines.
    fn soft_config(
        &self,
        dt: f64,
        d: f64,
        bed_top: f64,
        bed_d: f64,
        domain: &Domain,
    ) -> Result<SoftConfig, SceneError> {
        let skin = self.skin.unwrap_or(0.25 * d);
        check_positive("skin", skin, "m")?;
        let o = &self.observers;
        // H_init is 2 D below the bed top (Lominé 2007 §4.2.2); another depth is h_init with
        // D scaled by depth/2 (exact: a power-of-two scaling).
        let passage_z = transit::h_init(bed_top, 0.5 * o.passage_depth_over_d * bed_d);
        let config = SoftConfig {
            dt,
            skin,
            observers: ObserverConfig {
                sample_interval: o.sample_interval,
                passage_z: Some(passage_z),
                exit_floor_z: o.exit_floor_z.unwrap_or(domain.lo().z),
            },
            stop: self.stop,
            threads: self.threads,
            rest_check_interval: 1e-3,
            rest_radius: self.rest_radius_over_d * bed_d,
            gravity: DVec3::new(0.0, 0.0, -self.gravity),
            // The energy ledger costs ~7 % of a step: on only when an output asks for it
            // (`tamis run` with `outputs.energy_interval`).
            track_dissipation: false,
            stepping: self.stepping,
        };
        // The engine's own check, in case it asks more than the scene's checks above.
        config
            .validate()
            .map_err(|e| SceneError::from(e).at("dt"))?;
        Ok(config)
    }

    /// The soft engine's choices.
    fn run_choice(&self, choices: &Choices, pg: PairParams, pp: PairParams) -> RunChoice {
        RunChoice {
            laws: LawChoice {
                normal: self.contact.normal,
                tangential: choices.tangential,
            },
            scheme: self.integrator,
            rotation: self.effects.rotation,
            particle_contacts: self.effects.particle_contacts,
            search: self.search.clone(),
            pg,
            pp,
            conventions: self.contact.conventions,
        }
    }

    /// The event engine's settings from `[event]`, the scene's gravity and the budget for
    /// `released` particles. Rotation is off: the thesis's production ED runs smooth hard
    /// spheres (Lominé 2007 §3.4).
    fn event_config(&self, released: usize) -> EventConfig {
        let e = &self.event;
        EventConfig {
            root_method: e.root_method,
            rotation: false,
            t_c: e.t_c,
            tc_pair_rule: e.tc_pair_rule,
            periodic_pairs: e.periodic_pairs,
            gravity: self.gravity,
            rest: e.rest_collisions.map(|collisions| RestRule { collisions }),
            max_events: e.max_events_per_particle.map(|k| {
                k.saturating_mul(released as u64)
                    .saturating_add(EVENT_BUDGET_FLOOR)
            }),
            ..EventConfig::default()
        }
    }
}

/// Brute-force blob–bed overlap check (it runs once per build).
fn clear_of_bed(
    blob: usize,
    centers: &[DVec3],
    r: f64,
    domain: &Domain,
    bed: &Bed,
    bed_top: f64,
) -> Result<(), SceneError> {
    for c in centers {
        for g in 0..bed.len() {
            let dist = domain.delta(*c, bed.pos[g]).length();
            let overlap = r + bed.radius[g] - dist;
            if overlap > 0.0 {
                return Err(SceneError::BlobOverlapsBed {
                    blob,
                    z: c.z,
                    overlap,
                    grain: g,
                    bed_top,
                });
            }
        }
    }
    Ok(())
}
