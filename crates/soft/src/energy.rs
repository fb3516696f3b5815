//! The energy diagnostic of the soft engine: kinetic (translation + rotation), potential and the
//! elastic energy stored in the touching normal springs.

use tamis_contact::{Effective, Frame, NormalLaw, TangentialLaw};
use tamis_core::DVec3;
use tamis_integrate::Integrator;

use crate::Engine;

/// Energy of the mobile particles (J): kinetic (translation + rotation), potential m g z, and
/// elastic energy stored in the touching contacts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Energy {
    /// Kinetic energy, J.
    pub kinetic: f64,
    /// Gravitational potential energy relative to z = 0, J.
    pub potential: f64,
    /// Elastic energy of the normal springs, J.
    pub elastic: f64,
}

impl Energy {
    /// Sum of the three parts, J.
    pub fn total(&self) -> f64 {
        self.kinetic + self.potential + self.elastic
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
    /// Energy of the mobile particles at the current state: kinetic, m g z (along the
    /// configured gravity), and the normal springs' elastic energy at the current overlaps
    /// (each pair once; history-dependent normal laws are evaluated with a fresh history, and
    /// tangential springs are not included).
    pub fn energy(&self) -> Energy {
        let c = &self.cols;
        let g = self.cfg.gravity;
        let mut kinetic = 0.0;
        let mut potential = 0.0;
        for i in 0..c.len() {
            kinetic += 0.5 * c.mass[i] * c.vel[i].length_squared();
            if I::ROTATION {
                let inertia = 0.4 * c.mass[i] * c.radius[i] * c.radius[i];
                kinetic += 0.5 * inertia * c.omega[i].length_squared();
            }
            potential -= c.mass[i] * g.dot(c.pos[i]);
        }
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
        }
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
