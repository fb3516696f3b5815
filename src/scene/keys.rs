//! The scene file's keys: one documentation entry per leaf key (meaning, unit, allowed values,
//! the thesis section the default comes from), the schema the loader checks a file against,
//! and the writer of a fully commented scene file ([`Scene::default_toml`],
//! [`Scene::to_toml_resolved`]). The writer takes the values from the serialised scene and the
//! comments from [`key_docs`], so the template cannot drift from the code: the tests check that
//! every serialised key has an entry and every entry is a key.

use toml::{Table, Value};

use super::{Scene, SceneError};

/// Documentation of one leaf key of the scene file.
#[derive(Debug, Clone, PartialEq)]
pub struct KeyDoc {
    /// The key path; `[]` marks an element of an array of tables (`blobs[].count`).
    pub path: &'static str,
    /// Meaning, unit, allowed values and source of the default.
    pub doc: String,
    /// For a key of the `[bed]` table: the bed kind it belongs to (`"powell"`, `"file"`).
    pub bed_kind: Option<&'static str>,
    /// For an optional key (absent by default): what leaving it out means, and an example
    /// value for the commented-out line the writer emits.
    pub unset: Option<(&'static str, &'static str)>,
}

/// One comment line per section (`""` is the top level).
const SECTIONS: &[(&str, &str)] = &[
    (
        "",
        "tamis scene file. Every key is optional: a key left out takes the value shown (the \
         thesis default, Lominé 2007). Units SI.",
    ),
    (
        "bed",
        "The fixed bed: kind = \"powell\" (a generated packing, §3.3) or \"file\" (a \
         LAMMPS/LIGGGHTS data file). A partial table keeps the defaults of its kind.",
    ),
    ("bed_material", "Material of the bed spheres."),
    (
        "particle_materials[]",
        "Particle materials, indexed from 0 by blobs[].material; a partial entry keeps the \
         values of steel.",
    ),
    (
        "blobs[]",
        "One or two blobs of identical particles released above the bed (§3.3); `blobs = []` \
         takes the mobile particles from the bed's data file. A partial entry keeps the \
         defaults of the first blob (its seed is 2 + its index).",
    ),
    (
        "contact",
        "Contact laws and their parameters per contact class (Lominé 2007 §3.5.3).",
    ),
    (
        "contact.conventions",
        "Conventions on which DEM codes differ (the thesis's by default).",
    ),
    ("effects", "Effects switched on or off."),
    ("observers", "What is recorded (Lominé 2007 §4.2.2)."),
    ("stop", "When the run stops."),
    (
        "outputs",
        "What `tamis run` writes into its output folder; an interval of 0 switches an output off.",
    ),
    (
        "event",
        "Settings of the event-driven engine (engine = \"event\"; Lominé 2007 §3.4).",
    ),
    (
        "limits",
        "Bounds that refuse a scene before anything is allocated; raise them for a bigger run.",
    ),
];

fn k(path: &'static str, doc: impl Into<String>) -> KeyDoc {
    KeyDoc {
        path,
        doc: doc.into(),
        bed_kind: None,
        unset: None,
    }
}

fn opt(
    path: &'static str,
    doc: impl Into<String>,
    unset: &'static str,
    example: &'static str,
) -> KeyDoc {
    KeyDoc {
        unset: Some((unset, example)),
        ..k(path, doc)
    }
}

fn bed(kind: &'static str, path: &'static str, doc: impl Into<String>) -> KeyDoc {
    KeyDoc {
        bed_kind: Some(kind),
        ..k(path, doc)
    }
}

/// Every leaf key of the scene file, in the order the writer emits them.
pub fn key_docs() -> Vec<KeyDoc> {
    let searches = tamis_broadphase::Method::ALL
        .iter()
        .map(|m| format!("\"{}\"", m.key()))
        .collect::<Vec<_>>()
        .join(", ");
    let schemes = tamis_soft::registry::SCHEMES
        .map(|s| format!("\"{s:?}\""))
        .join(", ");
    let material = |paths: [&'static str; 4], what: &str| -> [KeyDoc; 4] {
        [
            k(paths[0], format!("{what} material name (free text)")),
            k(
                paths[1],
                format!("{what} density, kg/m^3, > 0 (glass 2500, steel 7800; Lominé 2007 ch. 2)"),
            ),
            k(
                paths[2],
                format!("{what} Young's modulus E, Pa, > 0 (Hertz laws only, eq. (3.21))"),
            ),
            k(
                paths[3],
                format!("{what} Poisson ratio, in (-1, 0.5) (Hertz laws only, eq. (3.21))"),
            ),
        ]
    };
    let mut v = vec![
        k(
            "engine",
            "engine: \"soft\" (soft spheres, time-driven, Lominé 2007 §3.5) or \"event\" (hard spheres, event-driven, §3.4)",
        ),
        k(
            "integrator",
            format!("soft engine's integrator: {schemes} (Lominé 2007 §3.5.3)"),
        ),
        k(
            "stepping",
            "soft engine's stepping: \"plain\" (every particle at every step) or \"multirate\" (particles in free flight held as their exact parabola, stepped again one step before they can touch anything; same results to round-off)",
        ),
        k(
            "search",
            format!("neighbour search: {searches} (Lominé 2007 §3.6)"),
        ),
        opt(
            "dt",
            "time step, s, in (0, t_c/10] (Lominé 2007 §3.5.3: t_c/100)",
            "t_c/dt_divisor of the stiffest contact class",
            "1e-7",
        ),
        k(
            "dt_divisor",
            "divisor of the shortest contact time for the default dt, > 0 and >= 10 (Lominé 2007 §3.5.3: 100)",
        ),
        opt(
            "skin",
            "Verlet skin, m, > 0",
            "d/4 of the smallest particle",
            "0.0004",
        ),
        k(
            "gravity",
            "gravitational acceleration along -z, m/s^2, > 0 (9.81)",
        ),
        opt(
            "blob_separation",
            "face-to-face gap l_sep between two blobs along x, m, required with two blobs (Lominé 2007 ch. 5)",
            "one blob only",
            "0.008",
        ),
        k(
            "rest_radius_over_d",
            "soft engine's trapping rule: confined within this many D for stop.rest_time = trapped, > 0 (0.5: one grain radius)",
        ),
        k(
            "threads",
            "force-loop threads, >= 1 (results do not depend on it; more than the cores only costs)",
        ),
        k(
            "bed.kind",
            "\"powell\" (generated, §3.3) or \"file\" (a data file)",
        ),
        bed(
            "powell",
            "bed.diameter",
            "mean bed-sphere diameter D, m, > 0 (Lominé 2007 ch. 2: 16 mm)",
        ),
        bed(
            "powell",
            "bed.height_over_d",
            "bed height H/D, > 0 (Lominé 2007 ch. 4: 14)",
        ),
        bed(
            "powell",
            "bed.lateral_over_d",
            "side of the square periodic base, in D, > 0 (10)",
        ),
        bed(
            "powell",
            "bed.dispersion",
            "relative size dispersion, uniform, in [0, 1) (0.05, the JSTAT value; thesis §3.3: 0.20)",
        ),
        bed("powell", "bed.seed", "packing seed, integer >= 0"),
        bed(
            "file",
            "bed.path",
            "path of the LAMMPS/LIGGGHTS atom_style granular data file (required with kind = \"file\")",
        ),
        bed(
            "file",
            "bed.frozen_type",
            "atom type of the frozen bed, >= 1 (2 in the peer scenes)",
        ),
    ];
    v.extend(material(
        [
            "bed_material.name",
            "bed_material.density",
            "bed_material.young_modulus",
            "bed_material.poisson_ratio",
        ],
        "bed",
    ));
    v.extend(material(
        [
            "particle_materials[].name",
            "particle_materials[].density",
            "particle_materials[].young_modulus",
            "particle_materials[].poisson_ratio",
        ],
        "particle",
    ));
    v.extend([
        k(
            "blobs[].count",
            "number of particles N, >= 1 (Lominé 2007 ch. 4: 1000)",
        ),
        k(
            "blobs[].diameter",
            "particle diameter d, m, > 0 (1.6 mm: D/d = 10, Lominé 2007 ch. 4)",
        ),
        k(
            "blobs[].material",
            "index into particle_materials, >= 0 and < their count",
        ),
        opt(
            "blobs[].centre_xy",
            "lateral centre [x, y], m",
            "the centre of the box",
            "[0.08, 0.08]",
        ),
        opt(
            "blobs[].gap",
            "gap between the bed top and the blob bottom, m",
            "one mean bed diameter D (Lominé 2007 §3.3)",
            "0.016",
        ),
        k("blobs[].velocity", "initial velocity [vx, vy, vz], m/s"),
        k("blobs[].seed", "blob packing seed, integer >= 0"),
        k(
            "contact.normal",
            "normal law: \"LsdNoAttraction\" (eq. (3.33)) or \"Lsd\" (eq. (3.27))",
        ),
        k(
            "contact.tangential",
            "tangential law: \"CundallStrack\" (eqs. (3.39)-(3.40)) or \"Frictionless\"",
        ),
        k(
            "contact.k_npg",
            "particle-grain normal stiffness k_npg, N/m, > 0 (Lominé 2007 §3.5.3: 2e5)",
        ),
        k(
            "contact.k_npp",
            "particle-particle normal stiffness k_npp, N/m, > 0 (Lominé 2007 §3.5.3: 5e5)",
        ),
        k(
            "contact.e_pg",
            "particle-grain restitution e_pg, (0, 1] (Lominé 2007 ch. 4: 0.84)",
        ),
        k(
            "contact.e_pp",
            "particle-particle restitution e_pp, (0, 1] (Lominé 2007 ch. 4: 0.99)",
        ),
        k(
            "contact.mu",
            "Coulomb friction coefficient mu, >= 0 (unstated in the thesis; docs/soft.md: 0.3)",
        ),
        opt(
            "contact.k_t_over_k_n",
            "tangential stiffness over k_n, > 0",
            "eq. (3.47) with e_t = e_n, i.e. 2/7",
            "0.2857",
        ),
        k(
            "contact.conventions.lever_arm",
            "\"radius\" (thesis eq. (3.2)) or \"contact_point\" (LIGGGHTS 3.8)",
        ),
        k(
            "contact.conventions.spring",
            "tangential spring: \"rotate\" (thesis) or \"project\" (LIGGGHTS 3.8)",
        ),
        k(
            "effects.friction",
            "tangential forces, true/false (needs contact.tangential = \"CundallStrack\")",
        ),
        opt(
            "effects.rotation",
            "integrate angular velocities, true/false (true needs friction)",
            "exactly when friction is on",
            "true",
        ),
        k(
            "effects.particle_contacts",
            "particle-particle contacts, true/false (false = tracer mode)",
        ),
        k(
            "observers.sample_interval",
            "interval between moment samples, s, > 0",
        ),
        k(
            "observers.passage_depth_over_d",
            "depth of the first-passage plane H_init below the bed top, in D (Lominé 2007 §4.2.2: 2)",
        ),
        k(
            "observers.receptacle_cell",
            "receptacle cell side, m, > 0 (experiment: 10 mm, Lominé 2007 ch. 2)",
        ),
        k(
            "observers.receptacle_cells",
            "receptacle cells per side, >= 1 (experiment: 20, Lominé 2007 ch. 2)",
        ),
        opt(
            "observers.exit_floor_z",
            "height of the exit floor, m (a particle exits when z - r reaches it, Lominé 2007 §3.4.3)",
            "the floor of the box",
            "0.0008",
        ),
        k("stop.time_cap", "hard limit on simulated time, s, > 0"),
        k(
            "stop.rest_speed",
            "mean speed below which a particle is at rest, m/s, > 0 (also the event engine's rest threshold)",
        ),
        k(
            "stop.rest_time",
            "time a particle must stay at rest to be trapped, s, > 0",
        ),
        k(
            "outputs.records",
            "exits.csv, passages.csv, trapped.csv, true/false",
        ),
        k("outputs.moments", "moments.csv, true/false"),
        k(
            "outputs.energy_interval",
            "energy.csv cadence, simulated s, >= 0 (0 = off; soft engine only)",
        ),
        k(
            "outputs.vtk_interval",
            "ParaView snapshot cadence, simulated s, >= 0 (0 = off)",
        ),
        k(
            "outputs.checkpoint_interval",
            "checkpoint cadence, simulated s, >= 0 (0 = off; soft engine only)",
        ),
        k(
            "outputs.checkpoint_wall_interval",
            "checkpoint cadence, wall-clock s, >= 0 (0 = off; soft engine only)",
        ),
        k(
            "outputs.checkpoints_kept",
            "checkpoints kept, >= 1 (the newest)",
        ),
        k(
            "outputs.final_data",
            "final.data, the final state as a LAMMPS data file, true/false",
        ),
        k(
            "event.t_c",
            "TC model duration t_c, s, >= 0 (0 disables it; eq. (3.17): 1e-6)",
        ),
        k(
            "event.rest_collisions",
            "consecutive low-speed collisions before a particle is put to rest, >= 1 (64)",
        ),
        k(
            "event.root_method",
            "quartic roots: \"Isolate\", \"Ferrari\", \"Descartes\", \"Neumark\", \"Factored\" (eq. (3.13))",
        ),
        k(
            "event.tc_pair_rule",
            "TC rule of a pair: \"Either\" or \"Both\" (Lominé 2007 §3.4.4)",
        ),
        k(
            "event.periodic_pairs",
            "particle-particle collisions through the periodic boundary, true/false (Lominé 2007 §3.4.3: false)",
        ),
        opt(
            "event.max_events_per_particle",
            "event budget per particle, >= 1",
            "unlimited",
            "30000",
        ),
        k(
            "limits.max_particles",
            "largest particle count a scene may ask for, >= 1",
        ),
        k(
            "limits.max_bed_spheres",
            "largest bed (spheres, estimated before generation), >= 1",
        ),
    ]);
    v
}

/// The keys directly under table `prefix` (normalised, `""` = top level) for a bed of
/// `bed_kind`: (name, is_table, is_array_of_tables).
pub(crate) fn children(docs: &[KeyDoc], prefix: &str, bed_kind: &str) -> Vec<(String, bool, bool)> {
    let mut out: Vec<(String, bool, bool)> = Vec::new();
    for d in docs {
        if d.bed_kind.is_some_and(|k| k != bed_kind) {
            continue;
        }
        let rest = if prefix.is_empty() {
            d.path
        } else if let Some(r) = d
            .path
            .strip_prefix(prefix)
            .and_then(|r| r.strip_prefix('.'))
        {
            r
        } else {
            continue;
        };
        let (head, table) = match rest.split_once('.') {
            Some((h, _)) => (h, true),
            None => (rest, false),
        };
        let (name, array) = match head.strip_suffix("[]") {
            Some(n) => (n, true),
            None => (head, false),
        };
        if !out.iter().any(|(n, ..)| n == name) {
            out.push((name.to_string(), table, array));
        }
    }
    out
}

fn section_of(path: &str) -> &str {
    path.rsplit_once('.').map_or("", |(s, _)| s)
}

fn leaf_of(path: &str) -> &str {
    path.rsplit_once('.').map_or(path, |(_, l)| l)
}

const COLUMN: usize = 30;

fn line(out: &mut String, assignment: &str, doc: &str) {
    let pad = COLUMN.saturating_sub(assignment.chars().count()).max(2);
    out.push_str(assignment);
    out.push_str(&" ".repeat(pad));
    out.push_str("# ");
    out.push_str(doc);
    out.push('\n');
}

fn comment(out: &mut String, text: &str) {
    out.push_str("# ");
    out.push_str(text);
    out.push('\n');
}

/// Writes the keys of `section` found in `table`, with their docs; optional keys absent from
/// `table` become commented-out lines.
fn write_keys(out: &mut String, docs: &[KeyDoc], section: &str, table: &Table, bed_kind: &str) {
    for d in docs.iter().filter(|d| section_of(d.path) == section) {
        let key = leaf_of(d.path);
        if d.bed_kind.is_some_and(|k| k != bed_kind) {
            comment(
                out,
                &format!(
                    "{key}: with kind = \"{}\" only: {}",
                    d.bed_kind.unwrap_or(""),
                    d.doc
                ),
            );
            continue;
        }
        match (table.get(key), d.unset) {
            (Some(v), _) => line(out, &format!("{key} = {v}"), &d.doc),
            (None, Some((unset, example))) => line(
                out,
                &format!("# {key} = {example}"),
                &format!("{}; unset: {unset}", d.doc),
            ),
            // A required key missing from the serialised scene: say so rather than hide it.
            (None, None) => comment(out, &format!("{key}: (not set) {}", d.doc)),
        }
    }
    // A value the table holds but no entry documents is still written, so the file keeps
    // every value of the scene (the tests require an entry for each key).
    for (key, v) in table {
        let sub = if section.is_empty() {
            key.to_string()
        } else {
            format!("{section}.{key}")
        };
        let documented = docs.iter().any(|d| {
            (section_of(d.path) == section && leaf_of(d.path) == key)
                || d.path.starts_with(&format!("{sub}."))
                || d.path.starts_with(&format!("{sub}[]"))
        });
        if !documented && !v.is_table() {
            line(out, &format!("{key} = {v}"), "(no documentation entry)");
        }
    }
}

/// The scene as a commented TOML file with every key (see [`Scene::to_toml_resolved`]).
pub(crate) fn render(scene: &Scene) -> Result<String, SceneError> {
    let docs = key_docs();
    let table = Table::try_from(scene)?;
    let bed_kind = table
        .get("bed")
        .and_then(|b| b.get("kind"))
        .and_then(Value::as_str)
        .unwrap_or("powell")
        .to_string();
    let mut out = String::new();
    let mut sections: Vec<&str> = Vec::new();
    for d in &docs {
        let s = section_of(d.path);
        if !sections.contains(&s) {
            sections.push(s);
        }
    }
    let section_doc = |s: &str| SECTIONS.iter().find(|(n, _)| *n == s).map(|(_, d)| *d);
    // Top level first (TOML puts bare keys before any table), with an empty array of tables
    // written as `name = []` since it has no `[[name]]` header to stand under.
    if let Some(d) = section_doc("") {
        comment(&mut out, d);
    }
    write_keys(&mut out, &docs, "", &table, &bed_kind);
    for s in &sections {
        if let Some(name) = s.strip_suffix("[]")
            && table
                .get(name)
                .and_then(Value::as_array)
                .is_some_and(|a| a.is_empty())
        {
            line(
                &mut out,
                &format!("{name} = []"),
                section_doc(s).unwrap_or(""),
            );
        }
    }
    for s in sections.iter().filter(|s| !s.is_empty()) {
        let mut cursor: Option<&Value> = None;
        if let Some(name) = s.strip_suffix("[]") {
            let items = table.get(name).and_then(Value::as_array);
            for (i, item) in items.into_iter().flatten().enumerate() {
                out.push('\n');
                if i == 0
                    && let Some(d) = section_doc(s)
                {
                    comment(&mut out, d);
                }
                out.push_str(&format!("[[{name}]]\n"));
                let empty = Table::new();
                let t = item.as_table().unwrap_or(&empty);
                write_keys(&mut out, &docs, s, t, &bed_kind);
            }
            continue;
        }
        for part in s.split('.') {
            cursor = match cursor {
                None => table.get(part),
                Some(c) => c.get(part),
            };
        }
        let empty = Table::new();
        let t = cursor.and_then(Value::as_table).unwrap_or(&empty);
        out.push('\n');
        if let Some(d) = section_doc(s) {
            comment(&mut out, d);
        }
        out.push_str(&format!("[{s}]\n"));
        write_keys(&mut out, &docs, s, t, &bed_kind);
    }
    Ok(out)
}
