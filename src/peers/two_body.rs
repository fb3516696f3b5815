//! Two-body cases run identically in tamis's soft engine and in LIGGGHTS 3.8.
//!
//! Each [`Case`] is two spheres — two free small spheres (particle–particle class) or a small
//! sphere and a frozen bed grain (particle–grain class) — with the peers' contact parameters
//! (`shared/peers/scenes/params.lmp`: LSD k_n = 2e5 N/m, damping from e_pp = 0.99 / e_pg = 0.84
//! with the pair's effective mass, Cundall–Strack k_t = 2/7 k_n with Coulomb cap μ = 0.3, no
//! tangential damping, dt = 2.03164903e-7 s), velocity Verlet with half-step velocities at the
//! force point (LIGGGHTS `nve/sphere`) and gravity 9.81 m/s² along −z, stepped a fixed number of
//! steps. [`Case::liggghts_deck`] writes the LIGGGHTS input deck and data file of the case,
//! [`run_tamis`] runs the same state through the soft engine, and both give an [`Outcome`]:
//! final linear and angular velocities, steps in contact and the largest overlap.

use std::fmt::Write as _;

use serde::{Deserialize, Serialize};
use tamis_contact::Conventions;
use tamis_core::{Bed, DVec3, Domain, Material, MaterialTable, PairProps, Particles, System};
use tamis_integrate::{Integrator, Scheme};
use tamis_soft::{
    EngineVisitor, LawChoice, NormalChoice, PairParams, RunChoice, SoftConfig, SoftError,
    TangentialChoice,
};

use super::PeerError;

/// Time step of every case, s: t_c,pp/100 of the peers' scene.
pub const DT: f64 = 2.03164903e-07;
/// Normal stiffness of both classes, N/m.
pub const K_N: f64 = 2e5;
/// Tangential stiffness, N/m: 2/7 k_n.
pub const K_T: f64 = 2e5 * 2.0 / 7.0;
/// Coulomb friction coefficient of the frictional cases.
pub const MU: f64 = 0.3;
/// Normal restitution, particle–particle.
pub const E_PP: f64 = 0.99;
/// Normal restitution, particle–grain.
pub const E_PG: f64 = 0.84;
/// Small-sphere diameter, m.
pub const D_SMALL: f64 = 1.6e-3;
/// Bed-grain diameter, m.
pub const D_GRAIN: f64 = 16e-3;
/// Density of the small spheres (steel), kg/m³.
pub const RHO_SMALL: f64 = 7800.0;
/// Density of the bed grains (glass), kg/m³; unused by the physics (the grain is frozen).
pub const RHO_GRAIN: f64 = 2500.0;
/// Half-width of the (non-periodic) box of every case, m.
pub const HALF_BOX: f64 = 0.05;

/// One sphere of a case.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Body {
    /// Diameter, m.
    pub diameter: f64,
    /// Density, kg/m³.
    pub density: f64,
    /// Initial centre, m.
    pub pos: DVec3,
    /// Initial velocity, m/s.
    pub vel: DVec3,
    /// Initial angular velocity, rad/s.
    pub omega: DVec3,
    /// A frozen bed grain (infinite mass, never moves) rather than a free small sphere.
    pub fixed: bool,
}

impl Body {
    /// A free small sphere (d = 1.6 mm steel).
    pub fn small(pos: DVec3, vel: DVec3, omega: DVec3) -> Self {
        Self {
            diameter: D_SMALL,
            density: RHO_SMALL,
            pos,
            vel,
            omega,
            fixed: false,
        }
    }

    /// A frozen bed grain (D = 16 mm glass) at `pos`.
    pub fn grain(pos: DVec3) -> Self {
        Self {
            diameter: D_GRAIN,
            density: RHO_GRAIN,
            pos,
            vel: DVec3::ZERO,
            omega: DVec3::ZERO,
            fixed: true,
        }
    }

    /// Mass, kg.
    pub fn mass(&self) -> f64 {
        self.density * std::f64::consts::PI / 6.0 * self.diameter.powi(3)
    }
}

/// A deterministic two-body case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Case {
    /// Short name, also the file stem of its deck.
    pub name: String,
    /// What it exercises.
    pub what: String,
    /// Body 1 (always free) and body 2 (free or frozen).
    pub bodies: [Body; 2],
    /// Coulomb friction coefficient (0: frictionless, no rotation in tamis).
    pub mu: f64,
    /// Steps to run.
    pub steps: u64,
}

/// Small-sphere radius, m.
const R: f64 = D_SMALL / 2.0;
/// Distance between centres at first touch, particle–grain, m.
const TOUCH_PG: f64 = (D_SMALL + D_GRAIN) / 2.0;

/// A sphere dropped from just above first touch onto the top of a grain at the origin with
/// velocity `vel` (its normal part pointing down) and spin `omega`.
fn onto_grain(name: &str, what: &str, vel: DVec3, omega: DVec3, steps: u64) -> Case {
    // Three steps of free flight before contact, whatever the speed.
    let gap = 3.0 * DT * vel.z.abs();
    Case {
        name: name.into(),
        what: what.into(),
        bodies: [
            Body::small(DVec3::new(0.0, 0.0, TOUCH_PG + gap), vel, omega),
            Body::grain(DVec3::ZERO),
        ],
        mu: MU,
        steps,
    }
}

/// Sphere 1 moving along +x towards sphere 2 at rest, offset sideways so that the line of
/// centres at first touch makes `angle_deg` with the velocity.
fn pair(name: &str, what: &str, speed: f64, angle_deg: f64, omega: DVec3, steps: u64) -> Case {
    let a = angle_deg.to_radians();
    let (b, along) = (2.0 * R * a.sin(), 2.0 * R * a.cos());
    let gap = 3.0 * DT * speed;
    Case {
        name: name.into(),
        what: what.into(),
        bodies: [
            Body::small(DVec3::new(-along - gap, 0.0, 0.0), DVec3::X * speed, omega),
            Body::small(DVec3::new(0.0, b, 0.0), DVec3::ZERO, DVec3::ZERO),
        ],
        mu: MU,
        steps,
    }
}

/// The cases of the cross-code table: head-on, oblique (sticking and sliding), spinning,
/// resting and rolling contacts, in both contact classes.
pub fn cases() -> Vec<Case> {
    let mut v = Vec::new();
    for speed in [0.1, 1.0, 3.0] {
        v.push(pair(
            &format!("pp_head_on_{speed}"),
            &format!("particle-particle head-on at {speed} m/s"),
            speed,
            0.0,
            DVec3::ZERO,
            400,
        ));
        v.push(onto_grain(
            &format!("pg_head_on_{speed}"),
            &format!("particle onto a grain, head-on at {speed} m/s"),
            DVec3::new(0.0, 0.0, -speed),
            DVec3::ZERO,
            400,
        ));
    }
    v.push(pair(
        "pp_oblique_stick",
        "particle-particle at 1 m/s, 10 deg oblique (sticking)",
        1.0,
        10.0,
        DVec3::ZERO,
        400,
    ));
    v.push(pair(
        "pp_oblique_slide",
        "particle-particle at 1 m/s, 60 deg oblique (sliding)",
        1.0,
        60.0,
        DVec3::ZERO,
        400,
    ));
    v.push(onto_grain(
        "pg_oblique_stick",
        "particle onto a grain, 1 m/s down and 0.05 m/s sideways (sticking)",
        DVec3::new(0.05, 0.0, -1.0),
        DVec3::ZERO,
        400,
    ));
    v.push(onto_grain(
        "pg_oblique_slide",
        "particle onto a grain, 0.5 m/s down and 1 m/s sideways (sliding)",
        DVec3::new(1.0, 0.0, -0.5),
        DVec3::ZERO,
        400,
    ));
    v.push(onto_grain(
        "pg_spin",
        "particle onto a grain at 1 m/s, spinning 200 rad/s about y",
        DVec3::new(0.0, 0.0, -1.0),
        DVec3::new(0.0, 200.0, 0.0),
        400,
    ));
    v.push(pair(
        "pp_spin",
        "particle-particle head-on at 1 m/s, the mover spinning 300 rad/s about z",
        1.0,
        0.0,
        DVec3::new(0.0, 0.0, 300.0),
        400,
    ));
    // At rest on a grain, 20 degrees off its apex: static friction holds the contact point
    // ((2/7) tan 20° = 0.10 < μ) while the sphere settles and starts to roll.
    let a = 20f64.to_radians();
    v.push(Case {
        name: "pg_resting".into(),
        what: "particle at rest touching a grain 20 deg off its apex, 4 ms under gravity".into(),
        bodies: [
            Body::small(
                DVec3::new(TOUCH_PG * a.sin(), 0.0, TOUCH_PG * a.cos()),
                DVec3::ZERO,
                DVec3::ZERO,
            ),
            Body::grain(DVec3::ZERO),
        ],
        mu: MU,
        steps: 20_000,
    });
    // Rolling without slipping over the grain from its apex until it flies off.
    let v0 = 0.1;
    v.push(Case {
        name: "pg_rolling".into(),
        what: "particle rolling over a grain from its apex at 0.1 m/s, 40 ms".into(),
        bodies: [
            Body::small(
                DVec3::new(0.0, 0.0, TOUCH_PG),
                DVec3::new(v0, 0.0, 0.0),
                DVec3::new(0.0, v0 / R, 0.0),
            ),
            Body::grain(DVec3::ZERO),
        ],
        mu: MU,
        steps: 200_000,
    });
    // States that start in contact (a data file of grains inside the bed): the first
    // half-kick must carry the contact force.
    let preload = 1e-6;
    v.push(Case {
        name: "pg_preloaded".into(),
        what: "particle at rest pressed 1 um into the top of a grain".into(),
        bodies: [
            Body::small(
                DVec3::new(0.0, 0.0, TOUCH_PG - preload),
                DVec3::ZERO,
                DVec3::ZERO,
            ),
            Body::grain(DVec3::ZERO),
        ],
        mu: MU,
        steps: 400,
    });
    v.push(Case {
        name: "pp_preloaded".into(),
        what: "two particles at rest pressed 1 um into each other, side by side".into(),
        bodies: [
            Body::small(
                DVec3::new(-R + 0.5 * preload, 0.0, 0.0),
                DVec3::ZERO,
                DVec3::ZERO,
            ),
            Body::small(
                DVec3::new(R - 0.5 * preload, 0.0, 0.0),
                DVec3::ZERO,
                DVec3::ZERO,
            ),
        ],
        mu: MU,
        steps: 400,
    });
    let mut smooth = onto_grain(
        "pg_oblique_frictionless",
        "particle onto a grain, 0.5 m/s down and 1 m/s sideways, mu = 0",
        DVec3::new(1.0, 0.0, -0.5),
        DVec3::ZERO,
        400,
    );
    smooth.mu = 0.0;
    v.push(smooth);
    v
}

/// What a code reports for a case after its steps.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// Final velocity of each free body, m/s (body 2's is zero when it is a grain).
    pub vel: [DVec3; 2],
    /// Final angular velocity of each free body, rad/s.
    pub omega: [DVec3; 2],
    /// Final position of body 1, m.
    pub pos: DVec3,
    /// Steps whose end-of-step positions overlap.
    pub contact_steps: u64,
    /// Largest overlap over those steps, m.
    pub max_overlap: f64,
}

impl Case {
    /// Whether body 2 is a frozen grain (particle–grain class).
    pub fn is_pg(&self) -> bool {
        self.bodies[1].fixed
    }

    fn restitution(&self) -> f64 {
        if self.is_pg() { E_PG } else { E_PP }
    }

    /// Effective mass of the pair, kg (the grain is infinitely heavy).
    pub fn effective_mass(&self) -> f64 {
        let m1 = self.bodies[0].mass();
        if self.is_pg() {
            m1
        } else {
            let m2 = self.bodies[1].mass();
            m1 * m2 / (m1 + m2)
        }
    }

    /// LIGGGHTS's `gamman` for the case's class, 1/s: the LSD damping ν_n of (3.44) for the
    /// class's restitution, divided by the effective mass (LIGGGHTS multiplies it back).
    ///
    /// # Errors
    /// [`PeerError`] if the contact parameters are invalid.
    pub fn gamma_n(&self) -> Result<f64, PeerError> {
        let m = self.effective_mass();
        let nu = tamis_contact::derive::lsd_damping(self.restitution(), K_N, m)?;
        Ok(nu / m)
    }

    /// The LIGGGHTS 3.8 input deck and data file of the case, as (deck, data) texts. The deck
    /// reads `<name>.data`, traces the overlap every step to `<name>.trace` and dumps the final
    /// state to `<name>.dump`.
    ///
    /// # Errors
    /// [`PeerError`] if the contact parameters are invalid.
    pub fn liggghts_deck(&self) -> Result<(String, String), PeerError> {
        let n = &self.name;
        let gn = self.gamma_n()?;
        // Only the pair's own class is ever evaluated; both slots get its damping.
        let (gn_pp, gn_pg) = if self.is_pg() { (0.0, gn) } else { (gn, 0.0) };
        let [b1, b2] = self.bodies;
        let mut deck = String::new();
        let w = &mut deck;
        let _ = writeln!(w, "# tamis two-body case `{n}`: {}", self.what);
        let _ = writeln!(
            w,
            "# Written by `cargo xtask peers --physics`; run: liggghts -in {n}.in"
        );
        for line in [
            "units           si",
            "atom_style      granular",
            "atom_modify     map array",
            "boundary        f f f",
            "newton          off",
            "communicate     single vel yes",
            "processors      1 1 1",
        ] {
            let _ = writeln!(w, "{line}");
        }
        let _ = writeln!(w, "read_data       {n}.data");
        let _ = writeln!(w, "neighbor        0.0004 bin");
        let _ = writeln!(w, "neigh_modify    delay 0 every 1 check yes");
        let _ = writeln!(w, "group           small type 1");
        let _ = writeln!(w, "group           bed type 2");
        let _ = writeln!(w, "fix             frz bed freeze");
        let _ = writeln!(
            w,
            "fix             m1 all property/global kn peratomtypepair 2 {K_N:e} {K_N:e} {K_N:e} {K_N:e}"
        );
        let _ = writeln!(
            w,
            "fix             m2 all property/global kt peratomtypepair 2 {K_T:e} {K_T:e} {K_T:e} {K_T:e}"
        );
        let _ = writeln!(
            w,
            "fix             m3 all property/global gamman peratomtypepair 2 {gn_pp:e} {gn_pg:e} {gn_pg:e} {gn_pg:e}"
        );
        let _ = writeln!(
            w,
            "fix             m4 all property/global gammat peratomtypepair 2 0 0 0 0"
        );
        let mu = self.mu;
        let _ = writeln!(
            w,
            "fix             m5 all property/global coefficientFriction peratomtypepair 2 {mu:e} {mu:e} {mu:e} {mu:e}"
        );
        let _ = writeln!(
            w,
            "pair_style      gran model hooke/stiffness tangential history tangential_damping off"
        );
        let _ = writeln!(w, "pair_coeff      * *");
        let _ = writeln!(w, "timestep        {DT:e}");
        let _ = writeln!(
            w,
            "fix             grav small gravity {} vector 0.0 0.0 -1.0",
            tamis_core::G
        );
        let _ = writeln!(w, "fix             integr small nve/sphere");
        let rs = 0.5 * (b1.diameter + b2.diameter);
        let _ = writeln!(
            w,
            "variable        ov equal {rs:e}-sqrt((x[1]-x[2])^2+(y[1]-y[2])^2+(z[1]-z[2])^2)"
        );
        let _ = writeln!(w, "variable        st equal step");
        let _ = writeln!(
            w,
            "fix             trace all print 1 \"${{st}} ${{ov}}\" file {n}.trace screen no"
        );
        let _ = writeln!(
            w,
            "dump            fin small custom {} {n}.dump id x y z vx vy vz omegax omegay omegaz",
            self.steps
        );
        let _ = writeln!(
            w,
            "dump_modify     fin sort id format \"%d %.17e %.17e %.17e %.17e %.17e %.17e %.17e %.17e %.17e\""
        );
        let _ = writeln!(w, "thermo          {}", self.steps);
        let _ = writeln!(w, "thermo_modify   lost ignore");
        let _ = writeln!(w, "run             {}", self.steps);

        let mut data = String::new();
        let w = &mut data;
        let _ = writeln!(w, "tamis two-body case {n}\n");
        let _ = writeln!(w, "2 atoms\n2 atom types\n");
        for ax in ["x", "y", "z"] {
            let _ = writeln!(w, "{:e} {:e} {ax}lo {ax}hi", -HALF_BOX, HALF_BOX);
        }
        let _ = writeln!(w, "\nAtoms\n");
        for (i, b) in self.bodies.iter().enumerate() {
            let ty = if b.fixed { 2 } else { 1 };
            let _ = writeln!(
                w,
                "{} {ty} {:e} {:e} {:e} {:e} {:e}",
                i + 1,
                b.diameter,
                b.density,
                b.pos.x,
                b.pos.y,
                b.pos.z
            );
        }
        let _ = writeln!(w, "\nVelocities\n");
        for (i, b) in self.bodies.iter().enumerate() {
            let _ = writeln!(
                w,
                "{} {:e} {:e} {:e} {:e} {:e} {:e}",
                i + 1,
                b.vel.x,
                b.vel.y,
                b.vel.z,
                b.omega.x,
                b.omega.y,
                b.omega.z
            );
        }
        Ok((deck, data))
    }

    /// Reads LIGGGHTS's outputs of the case: the overlap trace and the final dump.
    ///
    /// # Errors
    /// [`PeerError::Parse`] naming the file and line that could not be read.
    pub fn parse_liggghts(&self, trace: &str, dump: &str) -> Result<Outcome, PeerError> {
        let mut contact_steps = 0;
        let mut max_overlap: f64 = 0.0;
        for (k, line) in trace.lines().enumerate() {
            if line.starts_with('#') {
                continue;
            }
            let mut it = line.split_whitespace();
            let (Some(step), Some(ov)) = (it.next(), it.next()) else {
                continue;
            };
            let bad = || PeerError::Parse(format!("{}.trace line {}: {line:?}", self.name, k + 1));
            let step: u64 = step.parse().map_err(|_| bad())?;
            let ov: f64 = ov.parse().map_err(|_| bad())?;
            // The trace also prints the set-up state (step 0).
            if step > 0 && ov > 0.0 {
                contact_steps += 1;
                max_overlap = max_overlap.max(ov);
            }
        }
        // The dump holds the step-0 and the last snapshot; keep the last one.
        let mut vel = [DVec3::ZERO; 2];
        let mut omega = [DVec3::ZERO; 2];
        let mut pos = DVec3::ZERO;
        let mut last_step = None;
        let mut lines = dump.lines().enumerate().peekable();
        while let Some((k, line)) = lines.next() {
            if line.starts_with("ITEM: TIMESTEP") {
                last_step = lines.next().map(|(_, l)| l.trim().to_string());
            } else if line.starts_with("ITEM: ATOMS") {
                while let Some((k2, l)) = lines.next_if(|(_, l)| !l.starts_with("ITEM:")) {
                    let f: Vec<f64> = l
                        .split_whitespace()
                        .map(str::parse)
                        .collect::<Result<_, _>>()
                        .map_err(|_| {
                            PeerError::Parse(format!("{}.dump line {}: {l:?}", self.name, k2 + 1))
                        })?;
                    if f.len() < 10 {
                        return Err(PeerError::Parse(format!(
                            "{}.dump line {}: expected 10 columns, found {}",
                            self.name,
                            k2 + 1,
                            f.len()
                        )));
                    }
                    let i = (f[0] as usize).wrapping_sub(1);
                    if i < 2 {
                        vel[i] = DVec3::new(f[4], f[5], f[6]);
                        omega[i] = DVec3::new(f[7], f[8], f[9]);
                        if i == 0 {
                            pos = DVec3::new(f[1], f[2], f[3]);
                        }
                    }
                }
            }
            let _ = k;
        }
        if last_step.as_deref() != Some(&self.steps.to_string()) {
            return Err(PeerError::Parse(format!(
                "{}.dump: last snapshot is at step {:?}, expected {}",
                self.name, last_step, self.steps
            )));
        }
        Ok(Outcome {
            vel,
            omega,
            pos,
            contact_steps,
            max_overlap,
        })
    }

    /// The case as a tamis [`System`]: body 1 (and body 2 when free) as mobile particles, a
    /// frozen body 2 as the bed.
    ///
    /// # Errors
    /// [`PeerError`] if the state is invalid.
    pub fn system(&self) -> Result<System, PeerError> {
        let domain = Domain::new(DVec3::splat(-HALF_BOX), DVec3::splat(HALF_BOX), [false; 3])?;
        let steel = Material::new("steel", RHO_SMALL, 210e9, 0.3)?;
        let glass = Material::new("glass", RHO_GRAIN, 63e9, 0.23)?;
        let materials = MaterialTable::new(vec![steel, glass], PairProps::smooth(E_PP))?;
        let mut bed = Bed::new();
        let mut particles = Particles::new(self.mu > 0.0);
        for (i, b) in self.bodies.iter().enumerate() {
            if b.fixed {
                bed.push(b.pos, b.diameter / 2.0, 1);
            } else {
                particles.push(i as u32 + 1, b.pos, b.vel, b.diameter / 2.0, b.mass(), 0);
                if let Some(w) = &mut particles.omega {
                    *w.last_mut().expect("just pushed") = b.omega;
                }
            }
        }
        Ok(System {
            domain,
            materials,
            bed,
            particles,
            time: 0.0,
        })
    }

    /// The soft engine's run choice for the case: the peers' laws and integrator, with
    /// `conventions`.
    pub fn run_choice(&self, conventions: Conventions) -> RunChoice {
        let m = self.bodies[0].mass();
        let class = |e_n, m_ij| PairParams {
            k_n: K_N,
            e_n,
            k_t: Some(K_T),
            mu: self.mu,
            m_ij,
        };
        RunChoice {
            laws: LawChoice {
                normal: NormalChoice::Lsd,
                tangential: if self.mu > 0.0 {
                    TangentialChoice::CundallStrack
                } else {
                    TangentialChoice::Frictionless
                },
            },
            scheme: Scheme::VelocityVerletHalf,
            rotation: None,
            particle_contacts: true,
            search: "brute".into(),
            pg: class(E_PG, m),
            pp: class(E_PP, m / 2.0),
            conventions,
        }
    }
}

struct Steps {
    steps: u64,
    pg: bool,
}

impl EngineVisitor for Steps {
    type Output = Outcome;
    fn visit<N, T, I, const PP: bool>(
        self,
        mut engine: tamis_soft::Engine<N, T, I, PP>,
    ) -> Result<Outcome, SoftError>
    where
        N: tamis_contact::NormalLaw,
        T: tamis_contact::TangentialLaw,
        I: Integrator,
    {
        engine.run_steps(self.steps)?;
        let mut vel = [DVec3::ZERO; 2];
        let mut omega = [DVec3::ZERO; 2];
        let mut pos = DVec3::ZERO;
        for (k, &id) in engine.ids().iter().enumerate() {
            let i = id as usize - 1;
            vel[i] = engine.velocities()[k];
            if let Some(w) = engine.omegas().get(k) {
                omega[i] = *w;
            }
            if i == 0 {
                pos = engine.positions()[k];
            }
        }
        let s = engine.stats();
        let (contact_steps, diameter) = if self.pg {
            (s.pg_contacts, D_SMALL)
        } else {
            (s.pp_contacts / 2, D_SMALL)
        };
        Ok(Outcome {
            vel,
            omega,
            pos,
            contact_steps,
            max_overlap: s.max_overlap_ratio * diameter,
        })
    }
}

/// Runs `case` through the soft engine with `conventions`.
///
/// # Errors
/// [`PeerError`] if the case cannot be built or the run fails.
pub fn run_tamis(case: &Case, conventions: Conventions) -> Result<Outcome, PeerError> {
    let mut cfg = SoftConfig::new(DT, 4e-4);
    cfg.observers.sample_interval = f64::INFINITY;
    cfg.observers.exit_floor_z = -2.0 * HALF_BOX;
    cfg.stop.time_cap = 1e3;
    cfg.stop.rest_time = 1e3;
    tamis_soft::with_engine(
        case.system()?,
        &case.run_choice(conventions),
        cfg,
        Steps {
            steps: case.steps,
            pg: case.is_pg(),
        },
    )
    .map_err(PeerError::Soft)
}

/// How far two outcomes of a case lie apart.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Deviation {
    /// Largest |Δv| over the free bodies, relative to the largest speed of the case.
    pub velocity: f64,
    /// Largest |Δω| over the free bodies, relative to the largest speed over r (a spin of
    /// that size moves the surface as fast as the centre).
    pub spin: f64,
    /// |Δx| of body 1 relative to its path length scale (the small radius).
    pub position: f64,
    /// Difference in steps in contact.
    pub contact_steps: i64,
    /// Relative difference in the largest overlap (0 when neither touches).
    pub max_overlap: f64,
}

impl Deviation {
    /// Deviation of `a` from the reference `b` for `case`.
    pub fn between(case: &Case, a: &Outcome, b: &Outcome) -> Self {
        let vscale = b
            .vel
            .iter()
            .chain(case.bodies.iter().map(|x| &x.vel))
            .map(|v| v.length())
            .fold(0.0, f64::max)
            .max(1e-300);
        let wscale = vscale / R;
        let dv = (0..2)
            .map(|i| (a.vel[i] - b.vel[i]).length())
            .fold(0.0, f64::max);
        let dw = (0..2)
            .map(|i| (a.omega[i] - b.omega[i]).length())
            .fold(0.0, f64::max);
        let ov = if b.max_overlap > 0.0 {
            (a.max_overlap - b.max_overlap).abs() / b.max_overlap
        } else {
            a.max_overlap
        };
        Self {
            velocity: dv / vscale,
            spin: dw / wscale,
            position: (a.pos - b.pos).length() / R,
            contact_steps: a.contact_steps as i64 - b.contact_steps as i64,
            max_overlap: ov,
        }
    }

    /// The largest of the relative velocity, spin, position and overlap deviations.
    pub fn worst(&self) -> f64 {
        self.velocity
            .max(self.spin)
            .max(self.position)
            .max(self.max_overlap)
    }
}
