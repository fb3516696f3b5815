//! The energy diagnostic of the soft engine: kinetic (translation + rotation), potential, the
//! elastic energy stored in the touching contacts' normal and tangential springs, and (with
//! [`SoftConfig::track_dissipation`](crate::SoftConfig::track_dissipation)) the energy the
//! contacts dissipated since t = 0 — the terms of the energy balance
//!
//! ```text
//! E_kin + E_pot + E_el,n + E_el,t + D_n + D_t + E_exited = E(0)
//! ```
//!
//! which holds up to the integrator's error (E_exited: the kinetic and potential energy the
//! exited particles took out of the system). How well it closes in discrete time is measured in
//! `tests/energy_balance.rs` (see [`Energy`]).

use std::collections::HashSet;

use tamis_contact::{Effective, Frame, NormalLaw, TangentialLaw};
use tamis_core::DVec3;
use tamis_integrate::Integrator;

use crate::Engine;

/// Energy of the mobile particles and their contacts (J).
///
/// [`Energy::total`] sums every field, so that with dissipation tracking it is conserved: it
/// stays at its initial value up to the integrator's error, exits included (their share is
/// [`Energy::exited`]). Without tracking the ledger fields stay 0 and the total decreases.
///
/// # Discrete time
/// The dissipated terms add up, per contact and per step, the power the contact removes
/// evaluated once, at the force point, with the velocities the integrator hands to the laws
/// (a one-point quadrature): for the normal slot (F_n − F_el(δ)) δ̇ dt, for the tangential
/// slot −P_t dt − ΔE_t (work of F_t and its torques, minus the change of the spring energy,
/// which is exact). The integrator applies those forces over a step centred a little
/// differently, so the balance is not exact. Its residual, measured on the test scenes
/// (`tests/energy_balance.rs`, dt = t_c/190 against a grain unless said):
///
/// | run | worst \|E.total() − E(0)\| |
/// |---|---|
/// | e = 1, μ = 0, velocity Verlet, dt = t_c/960 (nothing dissipates) | 7.9e-7 of E(0) (2.2e-5 at t_c/190; ∝ dt²) |
/// | head-on impact on a grain, e = 0.5 or 0.84, dt = t_c/2900 | 7e-7 of the impact energy |
/// | e = 0.84/0.99, μ = 0.3, 60 grains: velocity Verlet, full-step velocity | 3.5e-4 of D_n + D_t |
/// | the same, Störmer / Gear 4 | 2.3e-4 / 2.7e-4 of D_n + D_t |
/// | the same, velocity Verlet, half-step velocity (lags by dt/2; the thesis's default) | 1.4e-2 of D_n + D_t |
///
/// With the half-step velocity the residual is first order: it halves with dt (7.8e-3 at
/// t_c/380, 4.0e-3 at t_c/760). With the other estimates it stays about 2e-4 when dt is
/// halved or quartered (over the same number of steps, hence a shorter run), so that part is
/// not the quadrature's; its source was not pinned down. Dropping the dissipated terms leaves
/// the balance open by about all of them.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Energy {
    /// Kinetic energy (translation, and rotation when integrated, I = (2/5) m R²), J.
    pub kinetic: f64,
    /// Gravitational potential energy −m g·x, relative to the origin, J.
    pub potential: f64,
    /// Elastic energy of the normal springs at the current overlaps, J (½ k_n δ² for the LSD).
    pub elastic: f64,
    /// Elastic energy of the tangential springs, J: ½ k_t |φ|² per contact for
    /// Cundall–Strack (3.39)–(3.40), as the last force pass left the springs; 0 without
    /// friction.
    pub elastic_tangential: f64,
    /// Energy dissipated by the normal laws since t = 0, J: the dashpot of (3.27)/(3.33) and
    /// the spring energy the max(0, ·) clamp of (3.33) withholds. 0 unless
    /// [`SoftConfig::track_dissipation`](crate::SoftConfig::track_dissipation).
    pub dissipated_normal: f64,
    /// Energy dissipated by the tangential laws since t = 0, J: Coulomb sliding (3.40) and the
    /// springs' energy dropped when contacts separate. 0 unless
    /// [`SoftConfig::track_dissipation`](crate::SoftConfig::track_dissipation).
    pub dissipated_tangential: f64,
    /// Kinetic + potential energy the exited particles carried out of the system at their exit
    /// (the elastic energy, normal and tangential, of a contact an exiting particle still had
    /// is counted nowhere: a residual of the balance, zero unless it exits touching), J. 0
    /// unless [`SoftConfig::track_dissipation`](crate::SoftConfig::track_dissipation).
    pub exited: f64,
}

impl Energy {
    /// Sum of every field, J: kinetic + potential + both elastic parts + both dissipated
    /// parts + what exits carried away — the conserved quantity of the energy balance when
    /// dissipation is tracked (without tracking the ledger parts are 0 and the sum decreases).
    pub fn total(&self) -> f64 {
        self.mechanical() + self.dissipated_normal + self.dissipated_tangential + self.exited
    }

    /// Energy still in the system, J: kinetic + potential + both elastic parts.
    pub fn mechanical(&self) -> f64 {
        self.kinetic + self.potential + self.elastic + self.elastic_tangential
    }
}

/// One touching pair: particle `i` against a bed grain, or against particle `j`.
enum Touch {
    Grain {
        i: usize,
        grain_radius: f64,
        frame: Frame,
    },
    Particle {
        i: usize,
        j: usize,
        frame: Frame,
    },
}

impl<N: NormalLaw, T: TangentialLaw, I: Integrator, const PP: bool> Engine<N, T, I, PP> {
    /// Energy of the mobile particles at the current state: kinetic, −m g·x (along the
    /// configured gravity), the normal springs' elastic energy at the current overlaps (each
    /// pair once; history-dependent normal laws are evaluated with a fresh history), the
    /// tangential springs' energy, and the energy dissipated so far (see [`Energy`]).
    pub fn energy(&self) -> Energy {
        let c = &self.cols;
        let mut kinetic = 0.0;
        let mut potential = 0.0;
        for i in 0..c.len() {
            let (k, p) = self.kinetic_potential(i);
            kinetic += k;
            potential += p;
        }
        self.for_each_free(|g, x, v| {
            kinetic += 0.5 * g.mass * v.length_squared();
            if I::ROTATION {
                kinetic += 0.2 * g.mass * g.radius * g.radius * g.omega.length_squared();
            }
            potential -= g.mass * self.cfg.gravity.dot(x);
        });
        let mut elastic = 0.0;
        self.for_each_touching(|t| {
            elastic += match t {
                Touch::Grain {
                    i,
                    grain_radius,
                    frame,
                } => {
                    let eff = Effective::sphere_fixed_sphere(c.mass[i], c.radius[i], grain_radius);
                    let law = &self.laws.pg.normal;
                    law.elastic_energy(frame.overlap, &eff, &Default::default())
                }
                Touch::Particle { i, j, frame } => {
                    let eff =
                        Effective::sphere_sphere(c.mass[i], c.mass[j], c.radius[i], c.radius[j]);
                    let law = &self.laws.pp.normal;
                    law.elastic_energy(frame.overlap, &eff, &Default::default())
                }
            };
        });
        Energy {
            kinetic,
            potential,
            elastic,
            elastic_tangential: self.tangential_spring_energy(),
            dissipated_normal: self.ledger.normal,
            dissipated_tangential: self.ledger.tangential,
            exited: self.ledger.exited,
        }
    }

    /// Kinetic (translation, and rotation when integrated) and potential energy of particle
    /// `i`, J.
    fn kinetic_potential(&self, i: usize) -> (f64, f64) {
        let c = &self.cols;
        let mut kinetic = 0.5 * c.mass[i] * c.vel[i].length_squared();
        if I::ROTATION {
            let inertia = 0.4 * c.mass[i] * c.radius[i] * c.radius[i];
            kinetic += 0.5 * inertia * c.omega[i].length_squared();
        }
        (kinetic, -c.mass[i] * self.cfg.gravity.dot(c.pos[i]))
    }

    /// Kinetic + potential energy of particle `i`, J (what it takes away when it exits).
    pub(crate) fn mechanical_energy_of(&self, i: usize) -> f64 {
        let (k, p) = self.kinetic_potential(i);
        k + p
    }

    /// ½ k_t |φ|² summed over the springs in the lists (a spring is non-zero only while its
    /// contact touches; the springs of particles that exited since the lists were filed are
    /// gone with them).
    fn tangential_spring_energy(&self) -> f64 {
        if !T::HAS_HISTORY {
            return 0.0;
        }
        let l = &self.lists;
        let current = self.lists_current();
        let present: HashSet<u32> = if current {
            HashSet::new()
        } else {
            self.cols.id.iter().copied().collect()
        };
        let here = |id: u32| current || present.contains(&id);
        let mut e = 0.0;
        for (k, &owner) in l.owner.iter().enumerate() {
            if !here(owner) {
                continue;
            }
            for ent in &l.bed[l.bed_start[k] as usize..l.bed_start[k + 1] as usize] {
                e += self.laws.pg.tangential.elastic_energy(&ent.hist.tangential);
            }
            if PP {
                for idx in l.pp_start[k] as usize..l.pp_start[k + 1] as usize {
                    if here(l.pp_key[idx]) {
                        e += self
                            .laws
                            .pp
                            .tangential
                            .elastic_energy(&l.pp[idx].hist.tangential);
                    }
                }
            }
        }
        e
    }

    /// Mobile particles' radii, m, in the engine's current order (that of
    /// [`Engine::positions`] and [`Engine::ids`]).
    pub fn radii(&self) -> &[f64] {
        &self.cols.radius
    }

    /// Per mobile particle, in the engine's current order (that of [`Engine::positions`] and
    /// [`Engine::ids`]): how many bed grains and other particles it touches now (overlap
    /// δ > 0, (3.18)), each pair counted for both particles; the coordination number of a
    /// snapshot. Other particles count only with particle contacts on (`PP`; in tracer mode
    /// particles do not interact).
    pub fn contact_counts(&self) -> Vec<u32> {
        let mut counts = vec![0u32; self.cols.len()];
        self.for_each_touching(|t| match t {
            Touch::Grain { i, .. } => counts[i] += 1,
            Touch::Particle { i, j, .. } => {
                counts[i] += 1;
                counts[j] += 1;
            }
        });
        counts
    }

    /// Calls `f` for every touching pair once. The lists hold every touching pair (the
    /// displacement rule keeps a margin, so they are still complete when flagged for a
    /// rebuild); after an exit they are stale until the next step, and the pairs are then found
    /// by brute force.
    fn for_each_touching(&self, mut f: impl FnMut(Touch)) {
        let c = &self.cols;
        if !self.lists_current() {
            for i in 0..c.len() {
                let (p, r) = (c.pos[i], c.radius[i]);
                for k in 0..self.bed.len() {
                    let d = self.domain.min_image(p - self.bed.pos[k]);
                    let grain_radius = self.bed.radius[k];
                    if let Some(frame) = Frame::sphere_sphere(d, r, grain_radius) {
                        f(Touch::Grain {
                            i,
                            grain_radius,
                            frame,
                        });
                    }
                }
                if PP {
                    for j in i + 1..c.len() {
                        let d = self.domain.min_image(p - c.pos[j]);
                        if let Some(frame) = Frame::sphere_sphere(d, r, c.radius[j]) {
                            f(Touch::Particle { i, j, frame });
                        }
                    }
                }
            }
            return;
        }
        let l = &self.lists;
        for i in 0..c.len() {
            let (p, r) = (c.pos[i], c.radius[i]);
            for ent in &l.bed[l.bed_start[i] as usize..l.bed_start[i + 1] as usize] {
                if let Some(frame) = Frame::sphere_sphere(p - ent.centre, r, ent.radius) {
                    f(Touch::Grain {
                        i,
                        grain_radius: ent.radius,
                        frame,
                    });
                }
            }
            if PP {
                for ent in &l.pp[l.pp_start[i] as usize..l.pp_start[i + 1] as usize] {
                    let j = ent.j as usize;
                    let rij: DVec3 = p - (c.pos[j] + self.shifts[ent.shift as usize]);
                    if let Some(frame) = Frame::sphere_sphere(rij, r, c.radius[j]) {
                        f(Touch::Particle { i, j, frame });
                    }
                }
            }
        }
    }
}
