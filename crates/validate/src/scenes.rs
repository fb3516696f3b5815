//! The thesis's scenes as descriptions that become a `tamis::scene::Scene` (the only way a
//! figure builds a scene): the percolation experiment of chapter 4 and the two-blob mixing
//! experiment of chapter 5, on either engine.
//!
//! Thesis values wherever the thesis states them (Lominé 2007): glass bed D = 16 mm in a
//! laterally periodic box, 20 % bed size dispersion (§3.3; JSTAT says 5 %, used for the Annex A
//! figures), steel particles d = D/(D/d) released at rest as a cube one D above the bed top,
//! e_pg = 0.84, e_pp = 0.99, H/D = 14 (ch. 4), k_npg = 2e5 and k_npp = 5e5 N/m, dt = t_c/100
//! (§3.5.3). Unstated values take the defaults of `Scene::thesis_default` (μ = 0.3,
//! Cundall–Strack, rotation, velocity Verlet) and of the `[event]` section (TC t_c = 1 µs,
//! the rest rule). [`Percolation::deviations`] lists, in words, every way a description
//! differs from the thesis's scene.

use tamis::scene::{BedSpec, BlobSpec, EngineKind, Scene};
use tamis_analysis::geometry::crowding_number;

use crate::campaign::RunSpec;

/// Bed-sphere mean diameter D, m (the thesis's glass beads).
pub const BED_D: f64 = 0.016;

/// The thesis's bed size dispersion (§3.3: "une dispersion en taille de 20 %").
pub const THESIS_DISPERSION: f64 = 0.20;

/// JSTAT's bed size dispersion (Annex A: 5 %).
pub const JSTAT_DISPERSION: f64 = 0.05;

/// Event budget per released particle of an event-driven run at H/D ≤ 14 (proportionally more
/// for taller beds): a run that grinds through TC chatter fails with a message instead of
/// holding the campaign.
pub const EVENTS_PER_PARTICLE: u64 = 30_000;

/// A second blob (chapter 5): N₂ particles of diameter d/(d/d₂), face-to-face gap l_sep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SecondBlob {
    /// d/d₂ (type 2 smaller for d/d₂ > 1).
    pub size_ratio: f64,
    /// Face-to-face gap l_sep / D along x.
    pub l_sep_over_d: f64,
    /// N₂ (Table 5.1: round(N (d/d₂)³), equal volumes).
    pub n2: usize,
}

/// One percolation scene (lengths relative to D).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Percolation {
    /// Engine.
    pub engine: EngineKind,
    /// Particles N (of the first blob).
    pub n: usize,
    /// D/d.
    pub ratio: f64,
    /// Bed height H/D.
    pub h_over_d: f64,
    /// Lateral box side L/D.
    pub lateral_over_d: f64,
    /// Bed size dispersion δ: uniform, relative half-width (diameters in [D(1−δ), D(1+δ)]).
    pub dispersion: f64,
    /// Particle–bed restitution e_pg.
    pub e_pg: f64,
    /// Particle–particle restitution e_pp.
    pub e_pp: f64,
    /// Friction coefficient μ (soft engine; 0 turns friction and rotation off).
    pub mu: f64,
    /// Contact stiffness factor (1: the thesis's k; 1/16 softens t_c by 4).
    pub stiffness: f64,
    /// Soft engine: dt = t_c / `dt_divisor` (thesis: 100).
    pub dt_divisor: f64,
    /// Seed of the bed and blobs (`Scene::reseed`).
    pub seed: u64,
    /// Moment sampling interval, s.
    pub sample_interval: f64,
    /// Simulated-time cap, s.
    pub time_cap: f64,
    /// A second blob (chapter 5), if any.
    pub second: Option<SecondBlob>,
    /// TC pair rule of the event engine (`None`: the scene default).
    pub tc_pair_rule: Option<tamis::event::TcPairRule>,
}

impl Percolation {
    /// The thesis's chapter-4 defaults on `engine`: D/d = 10, H/D = 14, e_pg = 0.84,
    /// e_pp = 0.99, 20 % dispersion, a 10 D × 10 D base, μ = 0.3 (soft), dt = t_c/100.
    pub fn thesis(engine: EngineKind, n: usize, seed: u64) -> Self {
        Self {
            engine,
            n,
            ratio: 10.0,
            h_over_d: 14.0,
            lateral_over_d: 10.0,
            dispersion: THESIS_DISPERSION,
            e_pg: 0.84,
            e_pp: 0.99,
            mu: 0.3,
            stiffness: 1.0,
            dt_divisor: 100.0,
            seed,
            sample_interval: 0.01,
            time_cap: 40.0,
            second: None,
            tc_pair_rule: None,
        }
    }

    /// MD (soft spheres) with the thesis's defaults.
    pub fn md(n: usize, seed: u64) -> Self {
        Self::thesis(EngineKind::Soft, n, seed)
    }

    /// ED (event-driven hard spheres) with the thesis's defaults.
    pub fn ed(n: usize, seed: u64) -> Self {
        Self::thesis(EngineKind::Event, n, seed)
    }

    /// Particle diameter d, m.
    pub fn d(&self) -> f64 {
        BED_D / self.ratio
    }

    /// Crowding number N_p (§1.3.2) of all particles (both species in chapter 5, Table 5.1).
    pub fn n_p(&self) -> f64 {
        let c = |n: usize, d: f64| crowding_number(n as f64, d, BED_D).unwrap_or(f64::NAN);
        c(self.n, self.d())
            + self
                .second
                .map_or(0.0, |s| c(s.n2, self.d() / s.size_ratio))
    }

    /// The number of particles N of D/d `ratio` at crowding number `n_p` (rounded).
    pub fn n_for(n_p: f64, ratio: f64) -> usize {
        let one = crowding_number(1.0, BED_D / ratio, BED_D).unwrap_or(f64::NAN);
        (n_p / one).round().max(1.0) as usize
    }

    /// The facade scene.
    pub fn scene(&self) -> Scene {
        let mut s = Scene::thesis_default();
        s.engine = self.engine;
        s.bed = BedSpec::Powell {
            diameter: BED_D,
            height_over_d: self.h_over_d,
            lateral_over_d: self.lateral_over_d,
            dispersion: self.dispersion,
            seed: self.seed,
        };
        s.blobs.truncate(1);
        s.blobs[0].count = self.n as i64;
        s.blobs[0].diameter = self.d();
        if let Some(b) = self.second {
            s.blobs.push(BlobSpec {
                count: b.n2 as i64,
                diameter: self.d() / b.size_ratio,
                ..s.blobs[0].clone()
            });
            s.blob_separation = Some(b.l_sep_over_d * BED_D);
        }
        s.reseed(self.seed);
        s.contact.e_pg = self.e_pg;
        s.contact.e_pp = self.e_pp;
        s.contact.k_npg *= self.stiffness;
        s.contact.k_npp *= self.stiffness;
        if self.mu > 0.0 {
            s.contact.mu = self.mu;
        } else {
            s.effects.friction = false;
            s.effects.rotation = Some(false);
        }
        if self.engine == EngineKind::Event {
            // The thesis's production ED is frictionless and spin-free (§3.4).
            s.effects.friction = false;
            s.effects.rotation = Some(false);
        }
        s.dt_divisor = self.dt_divisor;
        s.observers.sample_interval = self.sample_interval;
        s.stop.time_cap = self.time_cap;
        s.threads = 1;
        s.event.max_events_per_particle =
            Some((EVENTS_PER_PARTICLE as f64 * (self.h_over_d / 14.0).max(1.0)) as u64);
        if let Some(r) = self.tc_pair_rule {
            s.event.tc_pair_rule = r;
        }
        s
    }

    /// The run of this scene with no extra probes.
    pub fn run(&self) -> RunSpec {
        RunSpec::new(self.scene())
    }

    /// The runs of this scene at each seed.
    pub fn seeds(&self, seeds: &[u64]) -> Vec<RunSpec> {
        seeds
            .iter()
            .map(|&seed| Percolation { seed, ..*self }.run())
            .collect()
    }

    /// How this scene differs from the thesis's (chapter 4/5 defaults), one sentence each.
    /// `thesis_h` is the figure's height H/D and `thesis_engine` the thesis's engine.
    pub fn deviations(&self, thesis_h: f64, thesis_n: Option<usize>) -> Vec<String> {
        let mut v = Vec::new();
        if (self.h_over_d - thesis_h).abs() > 1e-9 {
            v.push(format!("H/D = {} (thesis {thesis_h})", self.h_over_d));
        }
        if let Some(n) = thesis_n
            && n != self.n
        {
            v.push(format!("N = {} (thesis {n})", self.n));
        }
        if (self.dispersion - THESIS_DISPERSION).abs() > 1e-12 {
            v.push(format!(
                "bed dispersion {:.0} % (thesis 20 %, §3.3)",
                100.0 * self.dispersion
            ));
        }
        v.push(format!(
            "base {0} D × {0} D, laterally periodic (unstated in chapter 4)",
            self.lateral_over_d
        ));
        if self.engine == EngineKind::Soft {
            if (self.stiffness - 1.0).abs() > 1e-12 {
                v.push(format!(
                    "contacts {}× softer (t_c × {:.1}), dt = t_c/{} (thesis: k_npg 2e5, k_npp 5e5 N/m, dt = t_c/100)",
                    fmt_ratio(1.0 / self.stiffness),
                    (1.0 / self.stiffness).sqrt(),
                    self.dt_divisor
                ));
            } else if (self.dt_divisor - 100.0).abs() > 1e-9 {
                v.push(format!("dt = t_c/{} (thesis t_c/100)", self.dt_divisor));
            }
            if self.mu > 0.0 {
                v.push(format!(
                    "unstated in the thesis, chosen: μ = {}, Cundall–Strack with k_t = 2/7 k_n, rotation on, velocity Verlet",
                    self.mu
                ));
            }
        } else {
            v.push(
                "event engine's rest rule: a particle that stops bouncing becomes a fixed \
                 obstacle and is counted trapped (the thesis states no such rule)"
                    .into(),
            );
        }
        v
    }
}

fn fmt_ratio(x: f64) -> String {
    if (x - x.round()).abs() < 1e-9 {
        format!("{}", x.round())
    } else {
        format!("{x:.2}")
    }
}

/// N₂ = round(N (d/d₂)³): the equal-volume rule behind Table 5.1.
pub fn equal_volume_n2(n: usize, size_ratio: f64) -> usize {
    (n as f64 * size_ratio.powi(3)).round() as usize
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_engines_share_bed_and_blob() {
        let p = Percolation {
            h_over_d: 3.0,
            lateral_over_d: 5.0,
            ..Percolation::ed(20, 3)
        };
        let (a, b) = (
            p.scene().build().unwrap(),
            Percolation {
                engine: EngineKind::Soft,
                ..p
            }
            .scene()
            .build()
            .unwrap(),
        );
        assert_eq!(a.system.particles.pos, b.system.particles.pos);
        assert_eq!(a.h_init(), b.h_init());
        assert!((Percolation::n_for(p.n_p(), 10.0) as i64 - 20).abs() <= 1);
        assert!(
            p.deviations(14.0, Some(20))
                .iter()
                .any(|d| d.contains("H/D = 3"))
        );
    }

    #[test]
    fn second_blob_is_built() {
        let p = Percolation {
            h_over_d: 3.0,
            lateral_over_d: 6.0,
            second: Some(SecondBlob {
                size_ratio: 1.5,
                l_sep_over_d: 1.0,
                n2: equal_volume_n2(20, 1.5),
            }),
            ..Percolation::ed(20, 3)
        };
        let b = p.scene().build().unwrap();
        assert_eq!(b.blob_ids.len(), 2);
        assert_eq!(b.blob_ids[1].len(), 68);
    }
}
