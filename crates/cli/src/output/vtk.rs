//! ParaView output: a snapshot series `snapshots/particles_NNNNNN.vtu` (VTK XML
//! UnstructuredGrid, one vertex cell per particle) listed with its simulated times in the
//! collection `particles.pvd`, and the fixed bed `bed.vtu`.
//!
//! The `.vtu` files are written and read with `vtkio` (inline base64 binary arrays, little
//! endian, 64-bit headers: what ParaView and VTK ≥ 6 read). The `.pvd` collection is a few
//! lines that `vtkio` does not write; it is generated here, rewritten atomically after each
//! snapshot, and parsed back with `quick-xml`.

use std::fs;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use tamis_core::{Bed, DVec3, SampleClock, View};
use vtkio::model::{
    Attribute, Attributes, ByteOrder, CellType, Cells, DataArray, DataSet, ElementType, IOBuffer,
    UnstructuredGridPiece, Version, VertexNumbers, Vtk,
};

use super::{Num, OutputError, write_atomic};

/// Folder of the snapshots, inside the run folder.
pub const FOLDER: &str = "snapshots";
/// File name of the collection.
pub const PVD: &str = "particles.pvd";
/// File name of the bed.
pub const BED: &str = "bed.vtu";

/// The particles at one instant, as parallel slices (one entry per particle).
#[derive(Debug, Clone, Copy)]
pub struct Snapshot<'a> {
    /// Simulated time, s.
    pub time: f64,
    /// Particle ids.
    pub ids: &'a [u32],
    /// Centres, m, as the caller gives them (`tamis run` folds them into the periodic box;
    /// [`Snapshot::from_view`] keeps the engine's unwrapped ones).
    pub pos: &'a [DVec3],
    /// Velocities, m/s.
    pub vel: &'a [DVec3],
    /// Angular velocities, rad/s (empty: the engine has none; written as zeros).
    pub omega: &'a [DVec3],
    /// Radii, m.
    pub radius: &'a [f64],
    /// Touching contacts per particle (empty: not available; the array is then left out).
    pub contacts: &'a [u32],
}

impl<'a> Snapshot<'a> {
    /// The particles of an engine's [`View`] (an observer's sample): no spin, no contact
    /// counts (the event engine's hard spheres have neither).
    pub fn from_view(view: &View<'a>) -> Self {
        Self {
            time: view.time,
            ids: view.id,
            pos: view.pos,
            vel: view.vel,
            omega: &[],
            radius: view.radius,
            contacts: &[],
        }
    }

    fn check(&self) -> Result<(), OutputError> {
        let n = self.pos.len();
        let shape = |field, got| OutputError::SnapshotShape {
            time: self.time,
            field,
            got,
            particles: n,
        };
        for (field, got, optional) in [
            ("ids", self.ids.len(), false),
            ("vel", self.vel.len(), false),
            ("radius", self.radius.len(), false),
            ("omega", self.omega.len(), true),
            ("contacts", self.contacts.len(), true),
        ] {
            if got != n && !(optional && got == 0) {
                return Err(shape(field, got));
            }
        }
        Ok(())
    }
}

/// One entry of the collection: a snapshot's time and its file, relative to the run folder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PvdEntry {
    /// Simulated time, s.
    pub time: f64,
    /// File, relative to the run folder (`snapshots/particles_000000.vtu`).
    pub file: String,
}

/// Where the series stood: the snapshots written, the cadence, whether `bed.vtu` is there.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SnapshotState {
    /// Every snapshot written, in order.
    pub entries: Vec<PvdEntry>,
    /// The cadence.
    pub clock: SampleClock,
    /// Whether `bed.vtu` was written.
    pub bed_written: bool,
}

/// Writes the snapshot series and the bed.
#[derive(Debug)]
pub struct SnapshotWriter {
    dir: PathBuf,
    state: SnapshotState,
}

fn snapshot_name(index: usize) -> String {
    format!("{FOLDER}/particles_{index:06}.vtu")
}

/// Index of a snapshot file name (`particles_000012.vtu` → 12).
fn snapshot_index(name: &str) -> Option<usize> {
    name.strip_prefix("particles_")?
        .strip_suffix(".vtu")?
        .parse()
        .ok()
}

/// Deletes the snapshots of `dir/snapshots` numbered `from` and beyond (and `.tmp` files left
/// by a crash).
pub(crate) fn remove_snapshots_from(dir: &Path, from: usize) -> Result<(), OutputError> {
    let folder = dir.join(FOLDER);
    let Ok(list) = fs::read_dir(&folder) else {
        return Ok(()); // no folder, nothing to remove
    };
    for entry in list {
        let entry = entry.map_err(|e| OutputError::io(&folder, "list", e))?;
        let name = entry.file_name();
        let name = name.to_string_lossy();
        let stale = name.ends_with(".vtu.tmp") || snapshot_index(&name).is_some_and(|i| i >= from);
        if stale {
            let p = entry.path();
            fs::remove_file(&p).map_err(|e| OutputError::io(&p, "remove", e))?;
        }
    }
    Ok(())
}

impl SnapshotWriter {
    /// Creates `dir/snapshots/` and an empty `dir/particles.pvd`; snapshots are due from `t0`
    /// every `interval` s.
    ///
    /// # Errors
    /// [`OutputError::Io`] naming the folder or the collection.
    pub fn create(dir: &Path, t0: f64, interval: f64) -> Result<Self, OutputError> {
        let folder = dir.join(FOLDER);
        fs::create_dir_all(&folder).map_err(|e| OutputError::io(&folder, "create", e))?;
        let w = Self {
            dir: dir.to_path_buf(),
            state: SnapshotState {
                entries: Vec::new(),
                clock: SampleClock::new(t0, interval),
                bed_written: false,
            },
        };
        w.write_pvd()?;
        Ok(w)
    }

    /// Reopens the series of `dir` at `state`: the snapshots it lists must be there, later
    /// ones are deleted, the collection is rewritten.
    ///
    /// # Errors
    /// [`OutputError::Malformed`] naming a listed snapshot that is missing;
    /// [`OutputError::Io`].
    pub fn reopen(dir: &Path, state: &SnapshotState) -> Result<Self, OutputError> {
        let folder = dir.join(FOLDER);
        fs::create_dir_all(&folder).map_err(|e| OutputError::io(&folder, "create", e))?;
        for (i, e) in state.entries.iter().enumerate() {
            let expected = snapshot_name(i);
            let path = dir.join(&e.file);
            if e.file != expected || !path.is_file() {
                return Err(OutputError::malformed(
                    &path,
                    format!(
                        "snapshot {i} listed in the checkpoint as {} is missing (expected {expected})",
                        e.file
                    ),
                ));
            }
        }
        remove_snapshots_from(dir, state.entries.len())?;
        let w = Self {
            dir: dir.to_path_buf(),
            state: state.clone(),
        };
        w.write_pvd()?;
        Ok(w)
    }

    /// Time of the next snapshot, s.
    pub fn next_due(&self) -> f64 {
        self.state.clock.next()
    }

    /// Whether `bed.vtu` was written.
    pub fn bed_written(&self) -> bool {
        self.state.bed_written
    }

    /// The series so far.
    pub fn state(&self) -> SnapshotState {
        self.state.clone()
    }

    /// Writes the next `snapshots/particles_NNNNNN.vtu`, lists it in `particles.pvd` and
    /// moves the cadence past its time. Returns the snapshot's path.
    ///
    /// # Errors
    /// [`OutputError::SnapshotShape`] when the slices differ in length;
    /// [`OutputError::Vtk`] or [`OutputError::Io`] naming the file.
    pub fn write(&mut self, s: &Snapshot<'_>) -> Result<PathBuf, OutputError> {
        s.check()?;
        let n = s.pos.len();
        let mut point = vec![
            Attribute::DataArray(generic("id", IOBuffer::U32(s.ids.to_vec()))),
            Attribute::DataArray(generic("radius", IOBuffer::F64(s.radius.to_vec()))),
            Attribute::DataArray(DataArray {
                name: "diameter".into(),
                elem: ElementType::Scalars {
                    num_comp: 1,
                    lookup_table: None,
                },
                data: IOBuffer::F64(s.radius.iter().map(|r| 2.0 * r).collect()),
            }),
            Attribute::DataArray(DataArray {
                name: "velocity".into(),
                elem: ElementType::Vectors,
                data: IOBuffer::F64(flatten(s.vel)),
            }),
            Attribute::DataArray(DataArray {
                name: "spin".into(),
                elem: ElementType::Generic(3),
                data: IOBuffer::F64(if s.omega.is_empty() {
                    vec![0.0; 3 * n]
                } else {
                    flatten(s.omega)
                }),
            }),
        ];
        if !s.contacts.is_empty() {
            point.push(Attribute::DataArray(generic(
                "contacts",
                IOBuffer::U32(s.contacts.to_vec()),
            )));
        }
        let index = self.state.entries.len();
        let file = snapshot_name(index);
        let path = self.dir.join(&file);
        write_vtu(&path, s.pos, point)?;
        self.state.entries.push(PvdEntry { time: s.time, file });
        self.state.clock.advance(s.time);
        self.write_pvd()?;
        Ok(path)
    }

    /// Writes `bed.vtu`: the bed spheres' centres with `id` (index in the bed), `radius` and
    /// `diameter`. Returns its path.
    ///
    /// # Errors
    /// [`OutputError::Vtk`] or [`OutputError::Io`] naming the file.
    pub fn write_bed(&mut self, bed: &Bed) -> Result<PathBuf, OutputError> {
        let path = self.dir.join(BED);
        write_bed_file(&path, bed)?;
        self.state.bed_written = true;
        Ok(path)
    }

    fn write_pvd(&self) -> Result<(), OutputError> {
        let mut xml = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n",
        );
        for e in &self.state.entries {
            // The file names are ours (digits, letters, '/', '_', '.'): nothing to escape.
            xml.push_str(&format!(
                "    <DataSet timestep=\"{}\" group=\"\" part=\"0\" file=\"{}\"/>\n",
                Num(e.time),
                e.file
            ));
        }
        xml.push_str("  </Collection>\n</VTKFile>\n");
        write_atomic(&self.dir.join(PVD), xml.as_bytes(), false)
    }
}

/// Writes the atoms of a LAMMPS/LIGGGHTS data file to `path` as one `.vtu` (`tamis convert`):
/// centres with `id`, `type`, `frozen` (1 for the bed's atom type), `radius`, `diameter`
/// and `velocity`.
///
/// # Errors
/// [`OutputError::Vtk`] or [`OutputError::Io`] naming the file.
pub fn write_atoms(
    path: &Path,
    atoms: &[tamis::io::lammps::Atom],
    frozen_type: u32,
) -> Result<(), OutputError> {
    let pos: Vec<DVec3> = atoms.iter().map(|a| a.pos).collect();
    let vel: Vec<DVec3> = atoms.iter().map(|a| a.vel).collect();
    let point = vec![
        Attribute::DataArray(generic(
            "id",
            IOBuffer::U32(atoms.iter().map(|a| a.id).collect()),
        )),
        Attribute::DataArray(generic(
            "type",
            IOBuffer::U32(atoms.iter().map(|a| a.kind).collect()),
        )),
        Attribute::DataArray(generic(
            "frozen",
            IOBuffer::U32(
                atoms
                    .iter()
                    .map(|a| u32::from(a.kind == frozen_type))
                    .collect(),
            ),
        )),
        Attribute::DataArray(generic(
            "radius",
            IOBuffer::F64(atoms.iter().map(|a| 0.5 * a.diameter).collect()),
        )),
        Attribute::DataArray(DataArray {
            name: "diameter".into(),
            elem: ElementType::Scalars {
                num_comp: 1,
                lookup_table: None,
            },
            data: IOBuffer::F64(atoms.iter().map(|a| a.diameter).collect()),
        }),
        Attribute::DataArray(DataArray {
            name: "velocity".into(),
            elem: ElementType::Vectors,
            data: IOBuffer::F64(flatten(&vel)),
        }),
    ];
    write_vtu(path, &pos, point)
}

/// Writes `bed` to `path` as a `.vtu` (what [`SnapshotWriter::write_bed`] writes).
///
/// # Errors
/// [`OutputError::Vtk`] or [`OutputError::Io`] naming the file.
pub fn write_bed_file(path: &Path, bed: &Bed) -> Result<(), OutputError> {
    let n = bed.pos.len().min(bed.radius.len());
    let point = vec![
        Attribute::DataArray(generic("id", IOBuffer::U32((0..n as u32).collect()))),
        Attribute::DataArray(generic("radius", IOBuffer::F64(bed.radius[..n].to_vec()))),
        Attribute::DataArray(DataArray {
            name: "diameter".into(),
            elem: ElementType::Scalars {
                num_comp: 1,
                lookup_table: None,
            },
            data: IOBuffer::F64(bed.radius[..n].iter().map(|r| 2.0 * r).collect()),
        }),
    ];
    write_vtu(path, &bed.pos[..n], point)
}

fn generic(name: &str, data: IOBuffer) -> DataArray {
    DataArray {
        name: name.into(),
        elem: ElementType::Generic(1),
        data,
    }
}

fn flatten(v: &[DVec3]) -> Vec<f64> {
    v.iter().flat_map(|p| p.to_array()).collect()
}

/// Encodes the points (one vertex cell each, so that every ParaView representation shows
/// them) with their point data, and writes the file atomically.
fn write_vtu(path: &Path, pos: &[DVec3], point: Vec<Attribute>) -> Result<(), OutputError> {
    let n = pos.len() as u64;
    let vtk = Vtk {
        // XML format 1.0: the version that allows 64-bit headers (vtkio writes UInt64 ones).
        version: Version::new((1, 0)),
        byte_order: ByteOrder::LittleEndian,
        title: String::new(),
        file_path: None,
        data: DataSet::inline(UnstructuredGridPiece {
            points: IOBuffer::F64(flatten(pos)),
            cells: Cells {
                cell_verts: VertexNumbers::XML {
                    connectivity: (0..n).collect(),
                    offsets: (1..=n).collect(),
                },
                types: vec![CellType::Vertex; pos.len()],
            },
            data: Attributes {
                point,
                cell: Vec::new(),
            },
        }),
    };
    let mut bytes = Vec::with_capacity(pos.len() * 160 + 2048);
    vtk.write_xml(&mut bytes).map_err(|e| OutputError::Vtk {
        path: path.to_path_buf(),
        detail: e.to_string(),
    })?;
    write_atomic(path, &bytes, false)
}

/// A `.vtu` read back: the particles (or bed spheres) with the point data found (an array the
/// file does not hold is left empty).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ParticlesBack {
    /// Ids.
    pub ids: Vec<u32>,
    /// Centres, m.
    pub pos: Vec<DVec3>,
    /// Radii, m.
    pub radius: Vec<f64>,
    /// Diameters, m.
    pub diameter: Vec<f64>,
    /// Velocities, m/s.
    pub vel: Vec<DVec3>,
    /// Angular velocities, rad/s.
    pub spin: Vec<DVec3>,
    /// Contacts per particle.
    pub contacts: Vec<u32>,
    /// Number of cells.
    pub cells: usize,
}

/// Reads a `.vtu` this module wrote (with `vtkio`).
///
/// # Errors
/// [`OutputError::Vtk`] naming the file when `vtkio` cannot read it (a damaged file included:
/// a panic inside `vtkio` is caught and reported) or it is not an unstructured grid with the
/// expected arrays.
pub fn read_vtu(path: &Path) -> Result<ParticlesBack, OutputError> {
    let bad = |detail: String| OutputError::Vtk {
        path: path.to_path_buf(),
        detail,
    };
    // vtkio indexes into what it decodes without always checking lengths: a damaged file
    // can make it panic, which is caught here and reported as the file's error.
    let vtk = std::panic::catch_unwind(|| Vtk::import(path))
        .map_err(|_| bad("malformed file (the VTK reader gave up on it)".into()))?
        .map_err(|e| bad(e.to_string()))?;
    let DataSet::UnstructuredGrid { pieces, .. } = vtk.data else {
        return Err(bad("not an UnstructuredGrid".into()));
    };
    let piece = pieces
        .into_iter()
        .next()
        .ok_or_else(|| bad("no piece".into()))?
        .into_loaded_piece_data(None)
        .map_err(|e| bad(e.to_string()))?;
    let points: Vec<f64> = piece
        .points
        .cast_into()
        .ok_or_else(|| bad("points are not numbers".into()))?;
    let mut back = ParticlesBack {
        pos: unflatten(&points),
        cells: piece.cells.types.len(),
        ..ParticlesBack::default()
    };
    for a in piece.data.point {
        let Attribute::DataArray(DataArray { name, data, .. }) = a else {
            continue;
        };
        let f64s = || -> Result<Vec<f64>, OutputError> {
            data.clone()
                .cast_into()
                .ok_or_else(|| bad(format!("array {name} is not numbers")))
        };
        match name.as_str() {
            "id" => back.ids = data.cast_into().unwrap_or_default(),
            "contacts" => back.contacts = data.cast_into().unwrap_or_default(),
            "radius" => back.radius = f64s()?,
            "diameter" => back.diameter = f64s()?,
            "velocity" => back.vel = unflatten(&f64s()?),
            "spin" => back.spin = unflatten(&f64s()?),
            _ => {}
        }
    }
    Ok(back)
}

fn unflatten(v: &[f64]) -> Vec<DVec3> {
    v.chunks_exact(3)
        .map(|c| DVec3::new(c[0], c[1], c[2]))
        .collect()
}

/// Reads a `.pvd` collection: each data set's time and file, the file joined to the
/// collection's folder (so it can be opened directly), in the order listed.
///
/// # Errors
/// [`OutputError::Io`] when the file cannot be read; [`OutputError::Malformed`] naming it when
/// it is not well-formed XML or a data set lacks a numeric `timestep` or a `file`.
pub fn read_pvd(path: &Path) -> Result<Vec<(f64, PathBuf)>, OutputError> {
    use quick_xml::Reader;
    use quick_xml::events::Event;
    let text = fs::read_to_string(path).map_err(|e| OutputError::io(path, "read", e))?;
    let base = path.parent().unwrap_or(Path::new(""));
    let mut reader = Reader::from_str(&text);
    reader.trim_text(true);
    let mut buf = Vec::new();
    let mut out = Vec::new();
    let mut collection = false;
    loop {
        let ev = reader.read_event(&mut buf).map_err(|e| {
            OutputError::malformed(
                path,
                format!("XML at byte {}: {e}", reader.buffer_position()),
            )
        })?;
        match ev {
            Event::Start(e) | Event::Empty(e) => match e.name() {
                b"Collection" => collection = true,
                b"DataSet" => {
                    let (mut time, mut file) = (None, None);
                    for a in e.attributes() {
                        let a = a.map_err(|e| OutputError::malformed(path, e.to_string()))?;
                        let value = a
                            .unescape_and_decode_value(&reader)
                            .map_err(|e| OutputError::malformed(path, e.to_string()))?;
                        match a.key {
                            b"timestep" => time = Some(value),
                            b"file" => file = Some(value),
                            _ => {}
                        }
                    }
                    let time = time
                        .ok_or_else(|| OutputError::malformed(path, "a DataSet has no timestep"))?;
                    let t: f64 = time.parse().map_err(|_| {
                        OutputError::malformed(path, format!("timestep {time:?} is not a number"))
                    })?;
                    let file =
                        file.ok_or_else(|| OutputError::malformed(path, "a DataSet has no file"))?;
                    out.push((t, base.join(file)));
                }
                _ => {}
            },
            Event::Eof => break,
            _ => {}
        }
        buf.clear();
    }
    if !collection {
        return Err(OutputError::malformed(path, "no <Collection> element"));
    }
    Ok(out)
}
