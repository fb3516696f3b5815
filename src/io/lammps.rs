//! LAMMPS / LIGGGHTS data files with `atom_style granular` (LAMMPS: `sphere`).
//!
//! The `Atoms` section holds `id type diameter density x y z [ix iy iz]`; the optional
//! `Velocities` section holds `id vx vy vz wx wy wz`. The peer scenes of
//! `shared/peers/scenes/` use type 1 for the mobile small spheres and type 2 for the frozen
//! bed grains; [`LammpsData::to_system`] turns a file into a [`System`] (frozen type → [`Bed`],
//! every other type → [`Particles`]) so that tamis and the peers start from the identical state,
//! and [`LammpsData::from_system`] writes one back.

use std::fmt::Write as _;
use std::path::Path;

use tamis_core::{Bed, DVec3, Domain, Material, MaterialTable, PairProps, Particles, System};
use thiserror::Error;

/// Errors while reading or converting a data file; each names the line or the value.
#[derive(Debug, Error)]
pub enum LammpsError {
    /// The file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// File path.
        path: String,
        /// Underlying error.
        source: std::io::Error,
    },
    /// A line could not be parsed.
    #[error("line {line}: {detail}")]
    Parse {
        /// 1-based line number.
        line: usize,
        /// What was wrong.
        detail: String,
    },
    /// The file parsed but is inconsistent or unusable.
    #[error("{0}")]
    Invalid(String),
    /// The state failed tamis-core validation.
    #[error(transparent)]
    Core(#[from] tamis_core::CoreError),
}

/// One atom of the data file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Atom {
    /// LAMMPS atom id (1-based in the peer files).
    pub id: u32,
    /// Atom type (1 = small spheres, 2 = frozen bed in the peer scenes).
    pub kind: u32,
    /// Diameter, m.
    pub diameter: f64,
    /// Density, kg/m^3.
    pub density: f64,
    /// Centre, m.
    pub pos: DVec3,
    /// Velocity, m/s (zero when the file has no `Velocities` section).
    pub vel: DVec3,
    /// Angular velocity, rad/s.
    pub omega: DVec3,
}

/// The content of a data file.
#[derive(Debug, Clone, PartialEq)]
pub struct LammpsData {
    /// First (comment) line.
    pub title: String,
    /// Box lower corner, m.
    pub lo: DVec3,
    /// Box upper corner, m.
    pub hi: DVec3,
    /// Number of atom types declared.
    pub atom_types: u32,
    /// Atoms in file order.
    pub atoms: Vec<Atom>,
}

fn num<T: std::str::FromStr>(tok: Option<&str>, line: usize, what: &str) -> Result<T, LammpsError> {
    let t = tok.ok_or_else(|| LammpsError::Parse {
        line,
        detail: format!("missing {what}"),
    })?;
    t.parse().map_err(|_| LammpsError::Parse {
        line,
        detail: format!("{what} = {t:?} is not a number"),
    })
}

impl LammpsData {
    /// Reads a data file from disk.
    pub fn read(path: impl AsRef<Path>) -> Result<Self, LammpsError> {
        let p = path.as_ref();
        let text = std::fs::read_to_string(p).map_err(|source| LammpsError::Io {
            path: p.display().to_string(),
            source,
        })?;
        Self::parse(&text)
    }

    /// Parses the text of a data file.
    pub fn parse(text: &str) -> Result<Self, LammpsError> {
        #[derive(PartialEq)]
        enum Sec {
            Header,
            Atoms,
            Velocities,
            Skip,
        }
        let mut lines = text.lines().enumerate();
        let title = lines
            .next()
            .map(|(_, l)| l.trim().to_string())
            .unwrap_or_default();
        let mut n_atoms: Option<usize> = None;
        let mut atom_types = 0;
        let mut lo = [f64::NAN; 3];
        let mut hi = [f64::NAN; 3];
        let mut atoms: Vec<Atom> = Vec::new();
        let mut vels: Vec<(u32, DVec3, DVec3, usize)> = Vec::new();
        let mut sec = Sec::Header;
        for (i, raw) in lines {
            let ln = i + 1;
            let line = raw.split('#').next().unwrap_or("").trim();
            if line.is_empty() {
                continue;
            }
            let first = line.split_whitespace().next().unwrap_or("");
            if first
                .chars()
                .next()
                .is_some_and(|c| c.is_ascii_alphabetic())
            {
                sec = match first {
                    "Atoms" => Sec::Atoms,
                    "Velocities" => Sec::Velocities,
                    _ => Sec::Skip,
                };
                continue;
            }
            let mut tok = line.split_whitespace();
            match sec {
                Sec::Header => {
                    let toks: Vec<&str> = line.split_whitespace().collect();
                    if line.ends_with("atoms") {
                        n_atoms = Some(num(toks.first().copied(), ln, "atom count")?);
                    } else if line.ends_with("atom types") {
                        atom_types = num(toks.first().copied(), ln, "atom type count")?;
                    } else if let Some(axis) = ["xlo xhi", "ylo yhi", "zlo zhi"]
                        .iter()
                        .position(|s| line.ends_with(s))
                    {
                        lo[axis] = num(toks.first().copied(), ln, "box lo")?;
                        hi[axis] = num(toks.get(1).copied(), ln, "box hi")?;
                    }
                }
                Sec::Atoms => {
                    let id = num(tok.next(), ln, "atom id")?;
                    let kind = num(tok.next(), ln, "atom type")?;
                    let diameter = num(tok.next(), ln, "diameter")?;
                    let density = num(tok.next(), ln, "density")?;
                    let x = num(tok.next(), ln, "x")?;
                    let y = num(tok.next(), ln, "y")?;
                    let z = num(tok.next(), ln, "z")?;
                    atoms.push(Atom {
                        id,
                        kind,
                        diameter,
                        density,
                        pos: DVec3::new(x, y, z),
                        vel: DVec3::ZERO,
                        omega: DVec3::ZERO,
                    });
                }
                Sec::Velocities => {
                    let id = num(tok.next(), ln, "atom id")?;
                    let mut v = [0.0; 6];
                    for (k, name) in ["vx", "vy", "vz", "wx", "wy", "wz"].iter().enumerate() {
                        v[k] = num(tok.next(), ln, name)?;
                    }
                    vels.push((
                        id,
                        DVec3::new(v[0], v[1], v[2]),
                        DVec3::new(v[3], v[4], v[5]),
                        ln,
                    ));
                }
                Sec::Skip => {}
            }
        }
        if lo.iter().chain(&hi).any(|v| v.is_nan()) {
            return Err(LammpsError::Invalid(
                "the header lacks one of the xlo xhi / ylo yhi / zlo zhi lines".into(),
            ));
        }
        if let Some(n) = n_atoms
            && n != atoms.len()
        {
            return Err(LammpsError::Invalid(format!(
                "header declares {n} atoms but the Atoms section has {}",
                atoms.len()
            )));
        }
        if !vels.is_empty() {
            let mut index = std::collections::HashMap::with_capacity(atoms.len());
            for (k, a) in atoms.iter().enumerate() {
                if index.insert(a.id, k).is_some() {
                    return Err(LammpsError::Invalid(format!(
                        "atom id {} appears twice",
                        a.id
                    )));
                }
            }
            for (id, v, w, ln) in vels {
                let k = *index.get(&id).ok_or_else(|| LammpsError::Parse {
                    line: ln,
                    detail: format!("velocity for unknown atom id {id}"),
                })?;
                atoms[k].vel = v;
                atoms[k].omega = w;
            }
        }
        Ok(Self {
            title,
            lo: DVec3::from_array(lo),
            hi: DVec3::from_array(hi),
            atom_types,
            atoms,
        })
    }

    /// Converts to a [`System`]: atoms of `frozen_type` form the fixed bed, all others the
    /// mobile particles (their id is the LAMMPS id). The box is periodic in x and y (the peers'
    /// `boundary p p fm`). One [`Material`] per atom type, named `type<k>`, with the file's
    /// density (the first atom of the type) and glass-like elastic constants (the soft-sphere
    /// laws are set by stiffness, not by Young's modulus). `pair` is the default pair table
    /// entry. `rotation` adds the angular-velocity column (filled from the file).
    pub fn to_system(
        &self,
        frozen_type: u32,
        pair: PairProps,
        rotation: bool,
    ) -> Result<System, LammpsError> {
        let n_types = self
            .atoms
            .iter()
            .map(|a| a.kind)
            .max()
            .unwrap_or(0)
            .max(self.atom_types)
            .max(frozen_type);
        if n_types == 0 {
            return Err(LammpsError::Invalid("no atom types".into()));
        }
        let mut materials = Vec::new();
        for k in 1..=n_types {
            let density = self
                .atoms
                .iter()
                .find(|a| a.kind == k)
                .map_or(2500.0, |a| a.density);
            let mut m = Material::glass();
            m.name = format!("type{k}");
            m.density = density;
            materials.push(m);
        }
        let materials = MaterialTable::new(materials, pair)?;
        let mut bed = Bed::new();
        let mut particles = Particles::new(rotation);
        for a in &self.atoms {
            if a.kind == 0 {
                return Err(LammpsError::Invalid(format!("atom {} has type 0", a.id)));
            }
            let mat = (a.kind - 1) as u16;
            let r = 0.5 * a.diameter;
            if a.kind == frozen_type {
                bed.push(a.pos, r, mat);
            } else {
                let mass = a.density * 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
                particles.push(a.id, a.pos, a.vel, r, mass, mat);
                if let Some(w) = &mut particles.omega {
                    *w.last_mut().expect("just pushed") = a.omega;
                }
            }
        }
        let domain = Domain::new(self.lo, self.hi, [true, true, false])?;
        Ok(System::new(domain, materials, bed, particles)?)
    }

    /// Builds a data file from a [`System`]: mobile particles get type `material + 1`, bed
    /// grains type `frozen_type`; bed ids follow the particles' largest id.
    pub fn from_system(system: &System, frozen_type: u32) -> Self {
        let p = &system.particles;
        let mut atoms = Vec::with_capacity(p.len() + system.bed.len());
        for i in 0..p.len() {
            let r = p.radius[i];
            let volume = 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
            atoms.push(Atom {
                id: p.id[i],
                kind: p.material[i] as u32 + 1,
                diameter: 2.0 * r,
                density: p.mass[i] / volume,
                pos: p.pos[i],
                vel: p.vel[i],
                omega: p.omega.as_ref().map_or(DVec3::ZERO, |w| w[i]),
            });
        }
        let next = p.id.iter().copied().max().map_or(1, |m| m + 1);
        for (k, (&pos, &r)) in system.bed.pos.iter().zip(&system.bed.radius).enumerate() {
            let density = system
                .materials
                .material(system.bed.material[k])
                .map_or(2500.0, |m| m.density);
            atoms.push(Atom {
                id: next + k as u32,
                kind: frozen_type,
                diameter: 2.0 * r,
                density,
                pos,
                vel: DVec3::ZERO,
                omega: DVec3::ZERO,
            });
        }
        let atom_types = atoms.iter().map(|a| a.kind).max().unwrap_or(1);
        Self {
            title: "written by tamis".into(),
            lo: system.domain.lo(),
            hi: system.domain.hi(),
            atom_types,
            atoms,
        }
    }

    /// Renders the file (full round-trip precision: `{:e}` prints the shortest exact form).
    pub fn render(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "{}\n", self.title);
        let _ = writeln!(s, "{} atoms", self.atoms.len());
        let _ = writeln!(s, "{} atom types\n", self.atom_types);
        for (a, name) in ["xlo xhi", "ylo yhi", "zlo zhi"].iter().enumerate() {
            let _ = writeln!(s, "{:e} {:e} {name}", self.lo[a], self.hi[a]);
        }
        let _ = writeln!(s, "\nAtoms # granular\n");
        for a in &self.atoms {
            let _ = writeln!(
                s,
                "{} {} {:e} {:e} {:e} {:e} {:e}",
                a.id, a.kind, a.diameter, a.density, a.pos.x, a.pos.y, a.pos.z
            );
        }
        let _ = writeln!(s, "\nVelocities\n");
        for a in &self.atoms {
            let _ = writeln!(
                s,
                "{} {:e} {:e} {:e} {:e} {:e} {:e}",
                a.id, a.vel.x, a.vel.y, a.vel.z, a.omega.x, a.omega.y, a.omega.z
            );
        }
        s
    }

    /// Writes the file to disk.
    pub fn write(&self, path: impl AsRef<Path>) -> Result<(), LammpsError> {
        let p = path.as_ref();
        std::fs::write(p, self.render()).map_err(|source| LammpsError::Io {
            path: p.display().to_string(),
            source,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SMALL: &str = "tiny\n\n3 atoms\n2 atom types\n\n0 0.16 xlo xhi\n0 0.16 ylo yhi\n0 0.3 zlo zhi\n\nAtoms\n\n\
1 1 0.0016 7800 0.07 0.07 0.2253\n2 1 0.0016 7800 0.072 0.07 0.2253 0 0 0\n3 2 0.016 2500 0.08 0.08 0.008\n\n\
Velocities\n\n1 0 0 -1 0 0 0\n2 0.5 0 -1 0 0 3\n3 0 0 0 0 0 0\n";

    #[test]
    fn parses_and_splits_bed_from_particles() {
        let d = LammpsData::parse(SMALL).unwrap();
        assert_eq!(d.atoms.len(), 3);
        assert_eq!(d.atoms[1].vel, DVec3::new(0.5, 0.0, -1.0));
        let s = d.to_system(2, PairProps::smooth(0.9), true).unwrap();
        assert_eq!(s.bed.len(), 1);
        assert_eq!(s.particles.len(), 2);
        assert_eq!(s.bed.radius[0], 0.008);
        assert_eq!(
            s.particles.omega.as_ref().unwrap()[1],
            DVec3::new(0.0, 0.0, 3.0)
        );
        let m = 7800.0 * 4.0 / 3.0 * std::f64::consts::PI * 0.0008f64.powi(3);
        assert!((s.particles.mass[0] - m).abs() < 1e-15);
    }

    #[test]
    fn round_trip_is_exact() {
        let d = LammpsData::parse(SMALL).unwrap();
        let s = d.to_system(2, PairProps::smooth(0.9), true).unwrap();
        let back = LammpsData::parse(&LammpsData::from_system(&s, 2).render()).unwrap();
        let s2 = back.to_system(2, PairProps::smooth(0.9), true).unwrap();
        assert_eq!(s.bed, s2.bed);
        assert_eq!(s.particles.pos, s2.particles.pos);
        assert_eq!(s.particles.vel, s2.particles.vel);
        assert_eq!(s.particles.id, s2.particles.id);
    }

    #[test]
    fn errors_name_the_line() {
        let bad = SMALL.replace("0.072 0.07", "0.072 abc");
        let e = LammpsData::parse(&bad).unwrap_err().to_string();
        assert!(e.contains("line 13") && e.contains("abc"), "{e}");
        let short = SMALL.replace("3 atoms", "4 atoms");
        assert!(
            LammpsData::parse(&short)
                .unwrap_err()
                .to_string()
                .contains("4 atoms")
        );
        let outside = SMALL.replace("0.2253 0 0 0", "0.5");
        let d = LammpsData::parse(&outside).unwrap();
        assert!(d.to_system(2, PairProps::smooth(0.9), false).is_err());
    }
}
