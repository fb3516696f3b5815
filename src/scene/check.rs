//! [`Scene::check`]: what a scene will cost before it runs — the resolved values, the contact
//! times, an expected simulated time and step count, a memory and a wall-time estimate — and
//! the warnings about choices the engine cannot honour or that cost more than they look.
//!
//! The estimates rest on measured constants, each documented where it is defined:
//! [`BYTES_PER_PARTICLE`], [`FIXED_BYTES`], [`BYTES_PER_BED_SPHERE`],
//! [`NS_PER_PARTICLE_STEP`] and [`TYPICAL_VELOCITY_OVER_SQRT_GD`].

use std::fmt;

use serde::Serialize;

use super::{BuiltScene, EngineKind, Scene, SceneError};

/// Memory per mobile particle, bytes: the incremental peak RSS of a soft run,
/// (RSS(N = 20000) − RSS(N = 5000)) / 15000, measured at 0.80–0.83 kB on the peers' blob and
/// percolation scenes with one thread (`docs/peers/seams-speed.md`, "Incremental memory per
/// small sphere"; 0.97 kB with two threads, `docs/peers.md`). It holds the particle columns
/// (~94 B of state: id, position, velocity, radius, mass, material, angular velocity), the
/// engine's force and integrator columns, the neighbour lists and the contact histories. The
/// largest measured value is used.
pub const BYTES_PER_PARTICLE: f64 = 830.0;

/// Memory of a run independent of its size, bytes: binary, tables, buffers and the peers'
/// 1,551-sphere bed — the peak RSS at N = 5000 (17.1 MB) less 5000 × [`BYTES_PER_PARTICLE`]
/// (`docs/peers/seams-speed.md`).
pub const FIXED_BYTES: f64 = 13.0e6;

/// Memory per bed sphere, bytes: its columns (position 24 B, radius 8 B, material 2 B) and its
/// entries in the fixed broad-phase structures, counted generously (the bed is not measured
/// separately: a 1,551-sphere bed is inside [`FIXED_BYTES`]).
pub const BYTES_PER_BED_SPHERE: f64 = 200.0;

/// Wall time per released particle per time step of a whole soft run, ns: the default scene
/// (1000 particles) runs 27,077,057 steps in about 465 s on the development machine (2 AMD EPYC
/// cores, one thread), 17.2 ns per particle-step. Particles leave the bed during the run, so
/// this is lower than the cost of a step with every particle in the bed, 34–48 ns
/// (`docs/peers/seams-speed.md`, 10,000-step runs of 5000–20000 particles); the estimate
/// scales with the machine and its load.
pub const NS_PER_PARTICLE_STEP: f64 = 17.2;

/// Typical stationary velocity of the batch through the bed over √(g D), calibrated on the
/// default run: 27,077,057 steps of dt = 1.285e-7 s are 3.48 s until the last of the 1000
/// particles has left or is trapped, of which ~0.06 s is the free fall over the one-D gap, so
/// H = 14 D = 0.224 m takes 3.42 s: V ≈ 0.065 m/s ≈ 0.165 √(g D) (D = 16 mm). The thesis's
/// V_stat (Lominé 2007 §4, figs. 4.16, 4.21) is the mean velocity; this one covers the slowest
/// particles, which set the run's length.
pub const TYPICAL_VELOCITY_OVER_SQRT_GD: f64 = 0.165;

/// A bed or a particle count from which the check warns of the cost.
const MANY: usize = 1_000_000;

/// One contact class's resolved parameters.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContactClassReport {
    /// `"particle-grain"` or `"particle-particle"`.
    pub class: String,
    /// Normal stiffness k_n, N/m.
    pub k_n: f64,
    /// Normal restitution e_n.
    pub e_n: f64,
    /// Reference effective mass m_ij, kg (Lominé 2007 §3.5.3).
    pub m_ij: f64,
    /// Contact duration t_c, s (eq. (3.43)).
    pub t_c: f64,
    /// Whether the class can touch (the particle-particle class only with particle contacts).
    pub active: bool,
}

/// What a scene resolves to and what it will cost, without running it ([`Scene::check`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CheckReport {
    /// The engine (`"soft"` or `"event"`).
    pub engine: String,
    /// Mean bed-sphere diameter D, m.
    pub bed_diameter: f64,
    /// Particle diameter d (the smallest), m.
    pub particle_diameter: f64,
    /// D/d.
    pub diameter_ratio: f64,
    /// Mobile particles N.
    pub particles: usize,
    /// The crowding number N_p = N π d³/6 / V_p (Lominé 2007 §1.3.2), `None` if undefined.
    pub crowding_number: Option<f64>,
    /// Bed spheres.
    pub bed_spheres: usize,
    /// Bed top, m.
    pub bed_top: f64,
    /// Box lower corner, m.
    pub box_lo: [f64; 3],
    /// Box upper corner, m.
    pub box_hi: [f64; 3],
    /// The soft contact classes.
    pub contact_classes: Vec<ContactClassReport>,
    /// Shortest contact duration of the active classes, s.
    pub t_c: f64,
    /// Time step, s (soft engine; `None` on the event engine, which has none).
    pub dt: Option<f64>,
    /// dt / t_c (the thesis: 1/100, Lominé 2007 §3.5.3).
    pub dt_over_t_c: Option<f64>,
    /// The stop rule's cap on simulated time, s: an upper bound of the run.
    pub time_cap: f64,
    /// Expected simulated time, s: the free fall over the highest blob's gap plus the bed
    /// height at [`TYPICAL_VELOCITY_OVER_SQRT_GD`] √(g D), at most `time_cap`.
    pub expected_time: f64,
    /// Expected time steps, `expected_time / dt` (soft engine).
    pub expected_steps: Option<u64>,
    /// Time steps to the cap, `time_cap / dt` (soft engine): an upper bound.
    pub max_steps: Option<u64>,
    /// Memory estimate, bytes: [`FIXED_BYTES`] + [`BYTES_PER_PARTICLE`] × N +
    /// [`BYTES_PER_BED_SPHERE`] × bed spheres.
    pub memory_bytes: f64,
    /// Wall-time estimate, s: [`NS_PER_PARTICLE_STEP`] × N × expected steps (measured on one
    /// thread; soft engine only).
    pub wall_time: Option<f64>,
    /// How the estimates are made, for the reader of the report.
    pub basis: Vec<String>,
    /// Warnings (from the build and from the estimates).
    pub warnings: Vec<String>,
}

/// The estimates of [`CheckReport`] from its inputs (exposed so a caller can redo them for
/// another N): (expected simulated time s, memory bytes, wall time s or `None` without dt).
pub fn estimates(
    particles: usize,
    bed_spheres: usize,
    bed_height: f64,
    bed_diameter: f64,
    gap: f64,
    gravity: f64,
    time_cap: f64,
    dt: Option<f64>,
) -> (f64, f64, Option<f64>) {
    let fall = (2.0 * gap.max(0.0) / gravity).sqrt();
    let v = TYPICAL_VELOCITY_OVER_SQRT_GD * (gravity * bed_diameter).sqrt();
    let expected = (fall + bed_height.max(0.0) / v).min(time_cap);
    let memory = FIXED_BYTES
        + BYTES_PER_PARTICLE * particles as f64
        + BYTES_PER_BED_SPHERE * bed_spheres as f64;
    let wall = dt.map(|dt| NS_PER_PARTICLE_STEP * 1e-9 * particles as f64 * (expected / dt));
    (expected, memory, wall)
}

fn human_bytes(b: f64) -> String {
    if b >= 1e9 {
        format!("{:.1} GB", b / 1e9)
    } else {
        format!("{:.1} MB", b / 1e6)
    }
}

fn human_time(s: f64) -> String {
    if s >= 7200.0 {
        format!("{:.1} h", s / 3600.0)
    } else if s >= 120.0 {
        format!("{:.1} min", s / 60.0)
    } else {
        format!("{s:.1} s")
    }
}

impl Scene {
    /// The warnings about a built scene's choices: what the engine cannot honour, threads
    /// beyond the cores, a very large scene, a needlessly small time step. Values, not printed.
    pub(crate) fn engine_warnings(
        &self,
        dt: f64,
        t_c: f64,
        bed_spheres: usize,
        particles: usize,
    ) -> Vec<String> {
        let mut w = Vec::new();
        if self.engine == EngineKind::Event {
            if self.effects.friction || self.effects.rotation == Some(true) {
                w.push(format!(
                    "the event engine runs smooth hard spheres: friction (mu = {}) and rotation \
                     are dropped, and contact.tangential = {:?} is not used (Lominé 2007 §3.4); \
                     set effects.friction = false to say so",
                    self.contact.mu, self.contact.tangential
                ));
            }
            let o = &self.outputs;
            for (key, v, what) in [
                ("outputs.energy_interval", o.energy_interval, "energy.csv"),
                (
                    "outputs.checkpoint_interval",
                    o.checkpoint_interval,
                    "checkpoints",
                ),
                (
                    "outputs.checkpoint_wall_interval",
                    o.checkpoint_wall_interval,
                    "checkpoints",
                ),
            ] {
                if v > 0.0 {
                    w.push(format!(
                        "{key} = {v}: {what} are written by the soft engine only; the event \
                         engine skips them (set {key} = 0 to say so)"
                    ));
                }
            }
        }
        if let Ok(cores) = std::thread::available_parallelism()
            && self.threads > cores.get()
        {
            w.push(format!(
                "threads = {} exceeds the {} cores: the extra threads only take turns on the same \
                 cores and synchronise more, so the run is slower than with threads = {} \
                 (results do not depend on it)",
                self.threads,
                cores.get(),
                cores.get()
            ));
        }
        let bed_h = self.bed_height_estimate();
        let bed_d = match self.bed {
            super::BedSpec::Powell { diameter, .. } => diameter,
            super::BedSpec::File { .. } => 0.016,
        };
        let gap = self.blobs.first().and_then(|b| b.gap).unwrap_or(bed_d);
        let soft_dt = (self.engine == EngineKind::Soft).then_some(dt);
        let (expected, memory, wall) = estimates(
            particles,
            bed_spheres,
            bed_h,
            bed_d,
            gap,
            self.gravity,
            self.stop.time_cap,
            soft_dt,
        );
        if particles >= MANY || bed_spheres >= MANY {
            w.push(format!(
                "a large scene: {particles} particles and {bed_spheres} bed spheres need about {} \
                 of memory{}",
                human_bytes(memory),
                wall.map(|t| format!(
                    " and about {} of wall time ({:.3e} steps of {NS_PER_PARTICLE_STEP} ns per \
                     particle-step)",
                    human_time(t),
                    expected / dt
                ))
                .unwrap_or_default()
            ));
        }
        if self.engine == EngineKind::Soft && dt * 1000.0 <= t_c * (1.0 + 1e-9) {
            w.push(format!(
                "dt = {dt:e} s is t_c/{:.0}, at least 10 times below the thesis's t_c/100 \
                 (t_c = {t_c:e} s, Lominé 2007 §3.5.3): {:.3e} steps to the expected {:.2} s{}",
                t_c / dt,
                expected / dt,
                expected,
                wall.map(|t| format!(", about {}", human_time(t)))
                    .unwrap_or_default()
            ));
        }
        w
    }

    /// The bed height, m (a data-file bed: unknown before it is read, taken as 14 D).
    fn bed_height_estimate(&self) -> f64 {
        match self.bed {
            super::BedSpec::Powell {
                diameter,
                height_over_d,
                ..
            } => diameter * height_over_d,
            super::BedSpec::File { .. } => 14.0 * 0.016,
        }
    }

    /// Resolves the scene without running it: builds it (the bed and the particles included)
    /// and reports the resolved values, the contact times, the expected simulated time and
    /// step count, a memory and a wall-time estimate, and the warnings.
    ///
    /// # Errors
    /// As [`Scene::build`].
    pub fn check(&self) -> Result<CheckReport, SceneError> {
        let b = self.build()?;
        Ok(self.report(&b))
    }

    /// The report of a built scene.
    pub fn report(&self, b: &BuiltScene) -> CheckReport {
        let sys = &b.system;
        let n = sys.particles.len();
        let bed_spheres = sys.bed.len();
        let soft = self.engine == EngineKind::Soft;
        let classes: Vec<ContactClassReport> = [
            ("particle-grain", &b.choice.pg, true),
            (
                "particle-particle",
                &b.choice.pp,
                self.effects.particle_contacts,
            ),
        ]
        .into_iter()
        .map(|(class, p, active)| ContactClassReport {
            class: class.to_string(),
            k_n: p.k_n,
            e_n: p.e_n,
            m_ij: p.m_ij,
            t_c: tamis_contact::derive::lsd_contact_time(p.e_n, p.k_n, p.m_ij).unwrap_or(f64::NAN),
            active,
        })
        .collect();
        let bed_height = b.bed_top - sys.domain.lo().z;
        let lowest = sys
            .particles
            .pos
            .iter()
            .zip(&sys.particles.radius)
            .map(|(p, r)| p.z - r)
            .fold(f64::INFINITY, f64::min);
        let gap = if lowest.is_finite() {
            (lowest - b.bed_top).max(0.0)
        } else {
            0.0
        };
        let dt = soft.then_some(b.config.dt);
        let (expected, memory, wall) = estimates(
            n,
            bed_spheres,
            bed_height,
            b.bed_diameter,
            gap,
            self.gravity,
            self.stop.time_cap,
            dt,
        );
        let lo = sys.domain.lo();
        let hi = sys.domain.hi();
        let mut basis = vec![
            format!(
                "expected time: free fall over the gap ({gap:.4} m) + bed height ({bed_height:.4} m) at {TYPICAL_VELOCITY_OVER_SQRT_GD} sqrt(g D) (calibrated on the default run), at most stop.time_cap"
            ),
            format!(
                "memory: {:.0} MB fixed + {BYTES_PER_PARTICLE} B per particle + {BYTES_PER_BED_SPHERE} B per bed sphere (measured RSS, docs/peers/seams-speed.md)",
                FIXED_BYTES / 1e6
            ),
        ];
        if soft {
            basis.push(format!(
                "wall time: {NS_PER_PARTICLE_STEP} ns per particle-step (the default run, one thread) x N x expected steps"
            ));
        } else {
            basis.push("wall time: no model for the event engine (its cost is per event)".into());
        }
        CheckReport {
            engine: self.engine.key().to_string(),
            bed_diameter: b.bed_diameter,
            particle_diameter: b.particle_diameter,
            diameter_ratio: b.bed_diameter / b.particle_diameter,
            particles: n,
            crowding_number: tamis_analysis::geometry::crowding_number(
                n as f64,
                b.particle_diameter,
                b.bed_diameter,
            )
            .ok(),
            bed_spheres,
            bed_top: b.bed_top,
            box_lo: [lo.x, lo.y, lo.z],
            box_hi: [hi.x, hi.y, hi.z],
            contact_classes: classes,
            t_c: b.t_c,
            dt,
            dt_over_t_c: dt.map(|dt| dt / b.t_c),
            time_cap: self.stop.time_cap,
            expected_time: expected,
            expected_steps: dt.map(|dt| (expected / dt).ceil() as u64),
            max_steps: dt.map(|dt| (self.stop.time_cap / dt).ceil() as u64),
            memory_bytes: memory,
            wall_time: wall,
            basis,
            warnings: b.warnings.clone(),
        }
    }
}

impl fmt::Display for CheckReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "engine              {}", self.engine)?;
        writeln!(
            f,
            "D, d, D/d           {:e} m, {:e} m, {:.3}",
            self.bed_diameter, self.particle_diameter, self.diameter_ratio
        )?;
        writeln!(
            f,
            "particles N         {}{}",
            self.particles,
            self.crowding_number
                .map(|n| format!(" (N_p = {n:.2})"))
                .unwrap_or_default()
        )?;
        writeln!(f, "bed spheres         {}", self.bed_spheres)?;
        writeln!(f, "bed top             {:.4} m", self.bed_top)?;
        writeln!(
            f,
            "box                 [{:.4}, {:.4}, {:.4}] - [{:.4}, {:.4}, {:.4}] m",
            self.box_lo[0],
            self.box_lo[1],
            self.box_lo[2],
            self.box_hi[0],
            self.box_hi[1],
            self.box_hi[2]
        )?;
        for c in &self.contact_classes {
            writeln!(
                f,
                "t_c {:<17} {:e} s (k_n = {} N/m, e_n = {}, m_ij = {:e} kg{})",
                c.class,
                c.t_c,
                c.k_n,
                c.e_n,
                c.m_ij,
                if c.active { "" } else { ", inactive" }
            )?;
        }
        match (self.dt, self.dt_over_t_c) {
            (Some(dt), Some(r)) => {
                writeln!(f, "dt                  {dt:e} s = t_c/{:.1}", 1.0 / r)?
            }
            _ => writeln!(f, "dt                  none (event-driven)")?,
        }
        writeln!(f, "time cap            {} s", self.time_cap)?;
        writeln!(f, "expected time       {:.3} s", self.expected_time)?;
        if let (Some(e), Some(m)) = (self.expected_steps, self.max_steps) {
            writeln!(f, "steps               {e} expected, {m} at the cap")?;
        }
        writeln!(f, "memory              {}", human_bytes(self.memory_bytes))?;
        if let Some(w) = self.wall_time {
            writeln!(f, "wall time           {}", human_time(w))?;
        }
        for b in &self.basis {
            writeln!(f, "  ({b})")?;
        }
        for w in &self.warnings {
            writeln!(f, "warning: {w}")?;
        }
        Ok(())
    }
}
