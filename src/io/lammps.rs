//! LAMMPS / LIGGGHTS data files with `atom_style granular` (LAMMPS: `sphere`).
//!
//! The `Atoms` section holds `id type diameter density x y z [ix iy iz]`; the optional
//! `Velocities` section holds `id vx vy vz wx wy wz`. The peer scenes of
//! `shared/peers/scenes/` use type 1 for the mobile small spheres and type 2 for the frozen
//! bed grains; [`LammpsData::to_system`] turns a file into a [`System`] (frozen type → [`Bed`],
//! every other type → [`Particles`]) so that tamis and the peers start from the identical state,
//! and [`LammpsData::from_system`] writes one back.
//!
//! A file is checked as it is read ([`LammpsData::parse`]): the header's atom count against
//! both sections (a file cut inside `Atoms` or `Velocities` is an error, not missing atoms or
//! zero velocities), one velocity per atom id, finite numbers, positive diameters and
//! densities, atoms inside the box, and no two spheres overlapping by more than
//! [`OVERLAP_TOLERANCE`] of the smaller diameter. Each error names the atom id and its line.

use std::fmt::Write as _;
use std::path::Path;

use tamis_core::{Bed, DVec3, Domain, Material, MaterialTable, PairProps, Particles, System};
use thiserror::Error;

/// Largest overlap of two spheres of a data file, as a fraction of the smaller diameter (1 %).
/// A file written mid-run by a soft-sphere code holds contacts that overlap: the peers'
/// `scene_perc_*` states overlap by up to 0.13 % of d between mobile particles and 0.1 % of D
/// between the (touching) frozen bed grains, and a contact at 1 m/s under the peers' laws
/// reaches δ_max < V₀ t_c/π (Lominé 2007 eq. (3.31)) ≈ 6.5 µm, 0.4 % of d = 1.6 mm. A larger
/// overlap is no contact state but a mistake (two atoms at one place, a wrong diameter column),
/// which would otherwise explode into a misleading "left the box" error once the run starts.
pub const OVERLAP_TOLERANCE: f64 = 0.01;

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
    /// One atom is unusable (a non-finite number, a non-positive diameter or density, outside
    /// the box, a duplicate id, overlapping another atom).
    #[error("line {line}: atom {id}: {detail}")]
    Atom {
        /// The atom id.
        id: u32,
        /// 1-based line of the atom (in `Atoms`, or in `Velocities` for a velocity).
        line: usize,
        /// What is wrong, and the bound.
        detail: String,
    },
    /// A section has fewer (or more) lines than the header's atom count.
    #[error(
        "the header declares {declared} atoms (line {header_line}) but the {section} section has {found}{}",
        if found < declared { " (the file is cut short?)" } else { "" }
    )]
    Count {
        /// `Atoms` or `Velocities`.
        section: &'static str,
        /// The header's count.
        declared: usize,
        /// Line of the header's count.
        header_line: usize,
        /// Lines found in the section.
        found: usize,
    },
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

/// Each atom's numbers, its place in the box, and the overlaps (see [`OVERLAP_TOLERANCE`]).
fn check_atoms(atoms: &[Atom], lines: &[usize], lo: DVec3, hi: DVec3) -> Result<(), LammpsError> {
    let bad = |k: usize, detail: String| LammpsError::Atom {
        id: atoms[k].id,
        line: lines[k],
        detail,
    };
    for (k, a) in atoms.iter().enumerate() {
        if a.kind == 0 {
            return Err(bad(k, "atom type 0: types start at 1".into()));
        }
        if !(a.diameter.is_finite() && a.diameter > 0.0) {
            return Err(bad(
                k,
                format!("diameter = {} must be finite and > 0, m", a.diameter),
            ));
        }
        if !(a.density.is_finite() && a.density > 0.0) {
            return Err(bad(
                k,
                format!("density = {} must be finite and > 0, kg/m^3", a.density),
            ));
        }
        if !a.pos.is_finite() {
            return Err(bad(k, format!("position {} is not finite", a.pos)));
        }
        if let Some(axis) = (0..3).find(|&i| !(lo[i] <= a.pos[i] && a.pos[i] <= hi[i])) {
            let name = ["x", "y", "z"][axis];
            return Err(bad(
                k,
                format!(
                    "{name} = {} is outside the box [{}, {}]",
                    a.pos[axis], lo[axis], hi[axis]
                ),
            ));
        }
    }
    check_overlaps(atoms, lines, lo, hi)
}

/// No two spheres overlap by more than [`OVERLAP_TOLERANCE`] of the smaller diameter; periodic
/// in x and y (the peers' `boundary p p fm`). Atoms are grouped in size classes (a factor 2 in
/// diameter each) and each class gets a cell grid as fine as its largest sphere, so a bed of
/// 16 mm grains with 1.6 mm particles costs O(N), not O(N²) nor a coarse grid full of small
/// particles: every atom is tested against the classes of its size and above, within ±1 cell.
fn check_overlaps(
    atoms: &[Atom],
    lines: &[usize],
    lo: DVec3,
    hi: DVec3,
) -> Result<(), LammpsError> {
    use std::collections::HashMap;
    if atoms.is_empty() {
        return Ok(());
    }
    let len = hi - lo;
    let class_of = |d: f64| d.log2().floor() as i32;
    let mut classes: Vec<i32> = atoms.iter().map(|a| class_of(a.diameter)).collect();
    classes.sort_unstable();
    classes.dedup();
    struct Grid {
        cell: [f64; 3],
        n: [i64; 3],
        max_d: f64,
        cells: HashMap<[i64; 3], Vec<u32>>,
    }
    let grids: Vec<Grid> = classes
        .iter()
        .map(|&c| {
            let members: Vec<usize> = (0..atoms.len())
                .filter(|&k| class_of(atoms[k].diameter) == c)
                .collect();
            let max_d = members
                .iter()
                .map(|&k| atoms[k].diameter)
                .fold(0.0, f64::max);
            // At least one cell per axis, no more than 2^20: a cell is never smaller than the
            // class's largest sphere, so its neighbours lie within ±1 cell.
            let n = [0, 1, 2].map(|i| ((len[i] / max_d).floor() as i64).clamp(1, 1 << 20));
            let cell = [0, 1, 2].map(|i| len[i] / n[i] as f64);
            let mut cells: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
            for &k in &members {
                let p = atoms[k].pos - lo;
                let idx = [0, 1, 2].map(|i| ((p[i] / cell[i]).floor() as i64).clamp(0, n[i] - 1));
                cells.entry(idx).or_default().push(k as u32);
            }
            Grid {
                cell,
                n,
                max_d,
                cells,
            }
        })
        .collect();
    let delta = |a: DVec3, b: DVec3| {
        let mut d = a - b;
        for i in 0..2 {
            if d[i] > 0.5 * len[i] {
                d[i] -= len[i];
            } else if d[i] < -0.5 * len[i] {
                d[i] += len[i];
            }
        }
        d
    };
    for (k, a) in atoms.iter().enumerate() {
        let own = classes.partition_point(|&c| c < class_of(a.diameter));
        for (g_idx, g) in grids.iter().enumerate().skip(own) {
            let _ = g.max_d;
            let p = a.pos - lo;
            let c = [0, 1, 2].map(|i| ((p[i] / g.cell[i]).floor() as i64).clamp(0, g.n[i] - 1));
            let mut offsets: [Vec<i64>; 3] = Default::default();
            for i in 0..3 {
                let mut o: Vec<i64> = (-1..=1)
                    .map(|d| c[i] + d)
                    .filter_map(|x| {
                        if i < 2 {
                            Some(x.rem_euclid(g.n[i]))
                        } else {
                            (0..g.n[i]).contains(&x).then_some(x)
                        }
                    })
                    .collect();
                o.sort_unstable();
                o.dedup();
                offsets[i] = o;
            }
            for &x in &offsets[0] {
                for &y in &offsets[1] {
                    for &z in &offsets[2] {
                        let Some(list) = g.cells.get(&[x, y, z]) else {
                            continue;
                        };
                        for &j in list {
                            let j = j as usize;
                            // Within its own class each pair once; the classes above whole.
                            if g_idx == own && j <= k {
                                continue;
                            }
                            let b = &atoms[j];
                            let dist = delta(a.pos, b.pos).length();
                            let overlap = 0.5 * (a.diameter + b.diameter) - dist;
                            let allowed = OVERLAP_TOLERANCE * a.diameter.min(b.diameter);
                            if overlap > allowed {
                                return Err(LammpsError::Atom {
                                    id: a.id,
                                    line: lines[k],
                                    detail: format!(
                                        "overlaps atom {} (line {}) by {overlap:.3e} m, more than \
                                         {:.0} % of the smaller diameter ({allowed:.3e} m): \
                                         centres {dist:.6e} m apart, diameters {} and {} m",
                                        b.id,
                                        lines[j],
                                        OVERLAP_TOLERANCE * 100.0,
                                        a.diameter,
                                        b.diameter
                                    ),
                                });
                            }
                        }
                    }
                }
            }
        }
    }
    Ok(())
}

impl LammpsData {
    /// Reads a data file from disk (a regular file: a device or a fifo could never end).
    ///
    /// # Errors
    /// [`LammpsError::Io`], or those of [`LammpsData::parse`].
    pub fn read(path: impl AsRef<Path>) -> Result<Self, LammpsError> {
        let p = path.as_ref();
        let io = |source| LammpsError::Io {
            path: p.display().to_string(),
            source,
        };
        if !std::fs::metadata(p).map_err(io)?.is_file() {
            return Err(io(std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                "not a regular file",
            )));
        }
        let text = std::fs::read_to_string(p).map_err(io)?;
        Self::parse(&text)
    }

    /// Parses the text of a data file and checks it (see the module documentation).
    ///
    /// # Errors
    /// [`LammpsError::Parse`] for a line that does not parse, [`LammpsError::Count`] for a
    /// section shorter or longer than the header says, [`LammpsError::Atom`] for an unusable
    /// atom, [`LammpsError::Invalid`] for a missing or empty box.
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
        let mut n_atoms: Option<(usize, usize)> = None;
        let mut atom_lines: Vec<usize> = Vec::new();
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
                        n_atoms = Some((num(toks.first().copied(), ln, "atom count")?, ln));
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
                    atom_lines.push(ln);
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
        if let Some(axis) =
            (0..3).find(|&a| !(lo[a].is_finite() && hi[a].is_finite() && lo[a] < hi[a]))
        {
            let name = ["x", "y", "z"][axis];
            return Err(LammpsError::Invalid(format!(
                "the box {name}lo {name}hi = {} {} must be finite with {name}lo < {name}hi",
                lo[axis], hi[axis]
            )));
        }
        if let Some((n, header_line)) = n_atoms
            && atoms.len() != n
        {
            return Err(LammpsError::Count {
                section: "Atoms",
                declared: n,
                header_line,
                found: atoms.len(),
            });
        }
        let n_vels = vels.len();
        let mut index = std::collections::HashMap::with_capacity(atoms.len());
        for (k, a) in atoms.iter().enumerate() {
            if let Some(first) = index.insert(a.id, k) {
                return Err(LammpsError::Atom {
                    id: a.id,
                    line: atom_lines[k],
                    detail: format!("the id appears twice (first on line {})", atom_lines[first]),
                });
            }
        }
        let mut seen = vec![None; atoms.len()];
        for (id, v, w, ln) in vels {
            let k = *index.get(&id).ok_or_else(|| LammpsError::Atom {
                id,
                line: ln,
                detail: "a velocity for an atom id the Atoms section does not have".into(),
            })?;
            if let Some(first) = seen[k].replace(ln) {
                return Err(LammpsError::Atom {
                    id,
                    line: ln,
                    detail: format!("a second velocity (the first is on line {first})"),
                });
            }
            if let Some(c) = [v, w]
                .iter()
                .flat_map(|u| u.to_array())
                .find(|c| !c.is_finite())
            {
                return Err(LammpsError::Atom {
                    id,
                    line: ln,
                    detail: format!("velocity component {c} is not finite"),
                });
            }
            atoms[k].vel = v;
            atoms[k].omega = w;
        }
        // A file without a Velocities section starts at rest; one with it must cover every
        // atom (duplicates and unknown ids were refused above, so fewer lines means missing).
        if n_vels > 0 && n_vels != atoms.len() {
            return Err(LammpsError::Count {
                section: "Velocities",
                declared: atoms.len(),
                header_line: n_atoms.map_or(0, |(_, l)| l),
                found: n_vels,
            });
        }
        let (lo, hi) = (DVec3::from_array(lo), DVec3::from_array(hi));
        check_atoms(&atoms, &atom_lines, lo, hi)?;
        Ok(Self {
            title,
            lo,
            hi,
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

    /// Builds a data file from a [`System`]: mobile particles get type `material + 1` (or, where
    /// that is `frozen_type`, the first type above every material's), bed grains type
    /// `frozen_type`; bed ids follow the particles' largest id.
    pub fn from_system(system: &System, frozen_type: u32) -> Self {
        let p = &system.particles;
        let mut atoms = Vec::with_capacity(p.len() + system.bed.len());
        // A particle material whose type would be the frozen one (a scene's table puts the bed
        // material first, so its particles' material 1 is type 2) takes the next free type.
        let spare = system.materials.len() as u32 + 1;
        for i in 0..p.len() {
            let r = p.radius[i];
            let volume = 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
            let kind = match p.material[i] as u32 + 1 {
                k if k == frozen_type => spare.max(frozen_type + 1),
                k => k,
            };
            atoms.push(Atom {
                id: p.id[i],
                kind,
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
        let e = LammpsData::parse(&outside).unwrap_err().to_string();
        assert!(
            e.contains("atom 2") && e.contains("z = 0.5") && e.contains("outside"),
            "{e}"
        );
    }
}
