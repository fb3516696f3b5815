//! One small sphere through the peers' bed, from the same initial state in tamis and
//! LIGGGHTS: the two trajectories agree collision by collision until chaos separates them.
//!
//! The state is `scene_blob_1000.data` with one small sphere kept (the bed and that sphere's
//! position and velocity). Both codes write the sphere's centre every [`EVERY`] steps;
//! [`Divergence`] finds when the separation first exceeds 1e-9, 1e-6, 1e-3 and 1 small radius,
//! how many contacts tamis's sphere had begun by then, and the exponential rate at which the
//! separation grows.

use std::fmt::Write as _;

use serde::{Deserialize, Serialize};
use tamis_contact::Conventions;
use tamis_core::DVec3;
use tamis_soft::{EngineVisitor, SoftError};

use super::PeerError;
use crate::io::lammps::LammpsData;
use crate::scene::BuiltScene;

/// Steps between two recorded positions (0.1 ms at the peers' dt).
pub const EVERY: u64 = 500;
/// Steps run: 0.6 s of simulated time, through most of the bed.
pub const STEPS: u64 = 3_000_000;
/// Id of the sphere kept (a corner of the blob's lowest layer).
pub const KEPT_ID: u32 = 1;
/// Small-sphere radius, m.
pub const R: f64 = 0.8e-3;

/// The blob file reduced to its bed and sphere `id`.
///
/// # Errors
/// [`PeerError::Case`] when the file has no mobile atom `id`.
pub fn single_sphere(
    blob: &LammpsData,
    id: u32,
    frozen_type: u32,
) -> Result<LammpsData, PeerError> {
    let mut d = blob.clone();
    d.atoms.retain(|a| a.kind == frozen_type || a.id == id);
    if !d.atoms.iter().any(|a| a.id == id) {
        return Err(PeerError::Case(format!(
            "no mobile atom {id} in the data file"
        )));
    }
    d.title = format!("{} (only small sphere {id})", d.title.trim());
    Ok(d)
}

/// The LIGGGHTS deck: the peers' model on `data`, the sphere's centre dumped every [`EVERY`]
/// steps to `trajectory.dump`.
pub fn liggghts_deck(data: &str, params: &str) -> String {
    let mut w = String::new();
    let _ = writeln!(
        w,
        "# One small sphere through the peers' bed (tamis cross-code trajectory).\n\
         # Written by `cargo xtask peers --physics`; run: liggghts -in trajectory.in\n\
         units           si\n\
         atom_style      granular\n\
         atom_modify     map array\n\
         boundary        p p fm\n\
         newton          off\n\
         communicate     single vel yes\n\
         processors      1 1 1\n\
         read_data       {data}\n\
         include         {params}\n\
         neighbor        ${{skin}} bin\n\
         neigh_modify    delay 0 every 1 check yes exclude type 2 2\n\
         group           small type 1\n\
         group           bed type 2\n\
         fix             frz bed freeze\n\
         fix             m1 all property/global kn peratomtypepair 2 ${{kn}} ${{kn}} ${{kn}} ${{kn}}\n\
         fix             m2 all property/global kt peratomtypepair 2 ${{kt}} ${{kt}} ${{kt}} ${{kt}}\n\
         fix             m3 all property/global gamman peratomtypepair 2 ${{gn_pp}} ${{gn_pg}} ${{gn_pg}} ${{gn_pg}}\n\
         fix             m4 all property/global gammat peratomtypepair 2 0 0 0 0\n\
         fix             m5 all property/global coefficientFriction peratomtypepair 2 ${{mu}} ${{mu}} ${{mu}} ${{mu}}\n\
         pair_style      gran model hooke/stiffness tangential history tangential_damping off\n\
         pair_coeff      * *\n\
         timestep        ${{dt}}\n\
         fix             grav small gravity 9.81 vector 0.0 0.0 -1.0\n\
         fix             integr small nve/sphere\n\
         dump            tr small custom {EVERY} trajectory.dump id x y z\n\
         dump_modify     tr format \"%d %.17e %.17e %.17e\"\n\
         thermo          100000\n\
         thermo_modify   lost ignore\n\
         run             {STEPS}"
    );
    w
}

/// Positions of the sphere every [`EVERY`] steps, from step 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Trajectory {
    /// Centre at steps 0, EVERY, 2 EVERY, …, m.
    pub pos: Vec<DVec3>,
    /// Steps at which a contact began (tamis only; empty for the peer).
    pub onsets: Vec<u64>,
}

impl Trajectory {
    /// Reads LIGGGHTS's `trajectory.dump`.
    ///
    /// # Errors
    /// [`PeerError::Parse`] naming the line.
    pub fn from_liggghts(dump: &str) -> Result<Self, PeerError> {
        let mut pos = Vec::new();
        let mut lines = dump.lines().enumerate();
        while let Some((_, line)) = lines.next() {
            if line.starts_with("ITEM: ATOMS") {
                let (k, l) = lines
                    .next()
                    .ok_or_else(|| PeerError::Parse("trajectory: snapshot without atom".into()))?;
                let f: Vec<f64> = l
                    .split_whitespace()
                    .skip(1)
                    .map(str::parse)
                    .collect::<Result<_, _>>()
                    .map_err(|_| PeerError::Parse(format!("trajectory line {}: {l:?}", k + 1)))?;
                if f.len() != 3 {
                    return Err(PeerError::Parse(format!(
                        "trajectory line {}: {l:?}",
                        k + 1
                    )));
                }
                pos.push(DVec3::new(f[0], f[1], f[2]));
            }
        }
        Ok(Self {
            pos,
            onsets: Vec::new(),
        })
    }

    /// CSV text `t_s,x,y,z` at the peers' dt.
    pub fn to_csv(&self, dt: f64, comment: &[String]) -> String {
        let mut out = String::new();
        for c in comment {
            let _ = writeln!(out, "# {c}");
        }
        let _ = writeln!(out, "t_s,x,y,z");
        for (k, p) in self.pos.iter().enumerate() {
            let t = (k as u64 * EVERY) as f64 * dt;
            let _ = writeln!(out, "{t:.7e},{:.17e},{:.17e},{:.17e}", p.x, p.y, p.z);
        }
        out
    }

    /// Reads [`Trajectory::to_csv`]'s format.
    ///
    /// # Errors
    /// [`PeerError::Parse`] naming the line.
    pub fn from_csv(text: &str) -> Result<Self, PeerError> {
        let mut pos = Vec::new();
        for (k, line) in text.lines().enumerate() {
            if line.starts_with('#') || line.starts_with("t_s") || line.is_empty() {
                continue;
            }
            let f: Vec<f64> = line
                .split(',')
                .map(str::parse)
                .collect::<Result<_, _>>()
                .map_err(|_| PeerError::Parse(format!("trajectory csv line {}", k + 1)))?;
            if f.len() != 4 {
                return Err(PeerError::Parse(format!("trajectory csv line {}", k + 1)));
            }
            pos.push(DVec3::new(f[1], f[2], f[3]));
        }
        Ok(Self {
            pos,
            onsets: Vec::new(),
        })
    }
}

struct Record {
    steps: u64,
}

impl EngineVisitor for Record {
    type Output = Trajectory;
    fn visit<N, T, I, const PP: bool>(
        self,
        mut e: tamis_soft::Engine<N, T, I, PP>,
    ) -> Result<Trajectory, SoftError>
    where
        N: tamis_contact::NormalLaw,
        T: tamis_contact::TangentialLaw,
        I: tamis_integrate::Integrator,
    {
        let mut pos = vec![e.positions()[0]];
        let mut onsets = Vec::new();
        let mut touching = false;
        let mut last = 0;
        for s in 1..=self.steps {
            e.step()?;
            if e.is_empty() {
                break;
            }
            let c = e.stats().pg_contacts;
            let now = c > last;
            if now && !touching {
                onsets.push(s);
            }
            touching = now;
            last = c;
            if s % EVERY == 0 {
                pos.push(e.positions()[0]);
            }
        }
        Ok(Trajectory { pos, onsets })
    }
}

/// Runs the single-sphere state through the soft engine with `conventions`.
///
/// # Errors
/// [`PeerError::Soft`] from the engine.
pub fn run_tamis(built: &BuiltScene, conventions: Conventions) -> Result<Trajectory, PeerError> {
    let mut choice = built.choice.clone();
    choice.conventions = conventions;
    Ok(tamis_soft::with_engine(
        built.system.clone(),
        &choice,
        built.config,
        Record { steps: STEPS },
    )?)
}

/// How two trajectories of the same state separate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Divergence {
    /// For each threshold (in small radii) of [`THRESHOLDS`]: the first time the separation
    /// exceeds it (s) and the contacts tamis's sphere had begun by then.
    pub first_beyond: Vec<(f64, Option<(f64, usize)>)>,
    /// Exponential growth rate of the separation between 1e-9 r and 1e-3 r, 1/s (least-squares
    /// slope of ln |Δx| against t over that range).
    pub rate: Option<f64>,
    /// Contacts tamis's sphere began over the compared time.
    pub contacts: usize,
    /// Compared time, s.
    pub span: f64,
}

/// Separation thresholds, in small radii.
pub const THRESHOLDS: [f64; 4] = [1e-9, 1e-6, 1e-3, 1.0];

impl Divergence {
    /// Compares `a` (tamis, with its contact onsets) with `b` at the peers' `dt`.
    pub fn between(a: &Trajectory, b: &Trajectory, dt: f64) -> Self {
        let n = a.pos.len().min(b.pos.len());
        let t = |k: usize| (k as u64 * EVERY) as f64 * dt;
        let sep: Vec<f64> = (0..n).map(|k| (a.pos[k] - b.pos[k]).length() / R).collect();
        let onsets_before = |time: f64| a.onsets.iter().filter(|&&s| s as f64 * dt <= time).count();
        let first_beyond = THRESHOLDS
            .iter()
            .map(|&th| {
                let hit = sep
                    .iter()
                    .position(|&s| s > th)
                    .map(|k| (t(k), onsets_before(t(k))));
                (th, hit)
            })
            .collect();
        let pts: Vec<(f64, f64)> = (0..n)
            .filter(|&k| sep[k] > 1e-9 && sep[k] < 1e-3)
            .map(|k| (t(k), sep[k].ln()))
            .collect();
        let rate = (pts.len() >= 3).then(|| {
            let m = pts.len() as f64;
            let (sx, sy) = pts.iter().fold((0.0, 0.0), |s, p| (s.0 + p.0, s.1 + p.1));
            let (mx, my) = (sx / m, sy / m);
            let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
            let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
            sxy / sxx
        });
        Self {
            first_beyond,
            rate,
            contacts: onsets_before(t(n.saturating_sub(1))),
            span: t(n.saturating_sub(1)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn divergence_finds_thresholds_rate_and_onsets() {
        let dt = 1e-7;
        // Separation r·1e-12·e^{t/τ} with τ = 1e-3 s: rate 1000/s.
        // 700 samples: 35 ms, past the 1 r crossing at 1e-3 ln(1e12) = 27.6 ms.
        let n = 700;
        let a = Trajectory {
            pos: vec![DVec3::ZERO; n],
            onsets: vec![0, 10 * EVERY, 300 * EVERY],
        };
        let b = Trajectory {
            pos: (0..n)
                .map(|k| {
                    let t = (k as u64 * EVERY) as f64 * dt;
                    DVec3::X * (R * 1e-12 * (t / 1e-3).exp())
                })
                .collect(),
            onsets: Vec::new(),
        };
        let d = Divergence::between(&a, &b, dt);
        let rate = d.rate.unwrap();
        assert!((rate - 1000.0).abs() < 1e-6 * 1000.0, "{rate}");
        // 1e-6 r is reached at t = 1e-3 ln(1e6) = 13.8 ms: after two onsets.
        let (t6, c6) = d.first_beyond[1].1.unwrap();
        assert!((t6 - 1e-3 * 1e6f64.ln()).abs() < EVERY as f64 * dt);
        assert_eq!(c6, 2);
        assert_eq!(d.contacts, 3);
        assert!(d.first_beyond[3].1.is_some());
    }

    #[test]
    fn csv_round_trip() {
        let a = Trajectory {
            pos: vec![DVec3::new(0.1, 0.2, 0.3), DVec3::new(1.0 / 3.0, 0.0, 1e-9)],
            onsets: Vec::new(),
        };
        let b = Trajectory::from_csv(&a.to_csv(2e-7, &["x".into()])).unwrap();
        assert_eq!(a.pos, b.pos);
    }
}
