//! `tamis convert`: a scene's initial state (its Powell bed and blobs, or its data file) or a
//! LAMMPS/LIGGGHTS data file, out to a data file, CSV or ParaView, so that a generated bed can
//! be reused by the peers and looked at; and a data file in as a scene file.

use std::path::Path;

use tamis::io::lammps::LammpsData;
use tamis::scene::BedSpec;

use crate::{CliError, output, scene_cmd};

/// The kinds of file `convert` knows, by extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Scene,
    Data,
    Csv,
    Vtu,
}

fn kind(path: &Path) -> Result<Kind, CliError> {
    match path.extension().and_then(|e| e.to_str()) {
        Some("toml") => Ok(Kind::Scene),
        Some("data") | Some("lmp") => Ok(Kind::Data),
        Some("csv") => Ok(Kind::Csv),
        Some("vtu") => Ok(Kind::Vtu),
        _ => Err(CliError::Usage(format!(
            "{}: unknown file kind; use .toml (scene), .data (LAMMPS/LIGGGHTS data file), \
             .csv or .vtu",
            path.display()
        ))),
    }
}

/// Converts `input` to `output`; returns a line saying what was written.
///
/// # Errors
/// [`CliError::Usage`] for a conversion that does not exist (e.g. CSV in); the scene's,
/// data file's or writer's error otherwise.
pub fn convert(
    input: &Path,
    output: &Path,
    frozen_type: u32,
    set: &[String],
) -> Result<String, CliError> {
    let (src, dst) = (kind(input)?, kind(output)?);
    if frozen_type == 0 {
        return Err(CliError::Usage(
            "--frozen-type 0: atom types start at 1 (the peer scenes' bed is type 2)".into(),
        ));
    }
    if !set.is_empty() && src != Kind::Scene {
        return Err(CliError::Usage(
            "--set applies to a scene input (.toml) only".into(),
        ));
    }
    let data = match src {
        Kind::Scene => {
            let built = scene_cmd::build(&scene_cmd::load(Some(input), set)?)?;
            LammpsData::from_system(&built.system, frozen_type)
        }
        Kind::Data => LammpsData::read(input)
            .map_err(|e| CliError::Refused(format!("{}: {e}", input.display())))?,
        Kind::Csv | Kind::Vtu => {
            return Err(CliError::Usage(format!(
                "{}: CSV and VTK files are outputs only; convert from a scene (.toml) or a \
                 data file (.data)",
                input.display()
            )));
        }
    };
    let (frozen, mobile) = data
        .atoms
        .iter()
        .partition::<Vec<&tamis::io::lammps::Atom>, _>(|a| a.kind == frozen_type);
    match dst {
        Kind::Data => data.write(output)?,
        Kind::Csv => write_csv(output, &data, frozen_type)?,
        Kind::Vtu => output::vtk::write_atoms(output, &data.atoms, frozen_type)?,
        Kind::Scene => {
            if src != Kind::Data {
                return Err(CliError::Usage(format!(
                    "{} → {}: a scene file is written from a data file only; a scene is \
                     already a scene (`tamis scene show` prints it resolved)",
                    input.display(),
                    output.display()
                )));
            }
            write_scene(input, output, frozen_type)?;
        }
    }
    Ok(format!(
        "{} → {}: {} bed spheres (type {frozen_type}), {} mobile particles",
        input.display(),
        output.display(),
        frozen.len(),
        mobile.len()
    ))
}

/// One row per atom: `id,type,frozen,x_m,y_m,z_m,diameter_m,density_kg_m3,vx_m_s,vy_m_s,vz_m_s`.
fn write_csv(path: &Path, data: &LammpsData, frozen_type: u32) -> Result<(), CliError> {
    let io = |e: csv::Error| CliError::Refused(format!("{}: {e}", path.display()));
    let mut w = csv::Writer::from_path(path).map_err(io)?;
    w.write_record([
        "id",
        "type",
        "frozen",
        "x_m",
        "y_m",
        "z_m",
        "diameter_m",
        "density_kg_m3",
        "vx_m_s",
        "vy_m_s",
        "vz_m_s",
    ])
    .map_err(io)?;
    for a in &data.atoms {
        let frozen = u8::from(a.kind == frozen_type);
        w.serialize((
            a.id, a.kind, frozen, a.pos.x, a.pos.y, a.pos.z, a.diameter, a.density, a.vel.x,
            a.vel.y, a.vel.z,
        ))
        .map_err(io)?;
    }
    w.flush().map_err(|e| CliError::io(path, e))
}

/// A scene whose bed (and particles, since it has no blobs) is the data file, with the thesis
/// defaults for everything else; the path is written as given, relative to where `tamis run`
/// is started.
fn write_scene(data: &Path, out: &Path, frozen_type: u32) -> Result<(), CliError> {
    let mut scene = tamis::scene::Scene::thesis_default();
    scene.bed = BedSpec::File {
        path: data.display().to_string(),
        frozen_type,
    };
    scene.blobs.clear();
    let text = scene
        .to_toml_resolved()
        .map_err(|e| CliError::Scene(e.to_string()))?;
    std::fs::write(out, text).map_err(|e| CliError::io(out, e))
}
