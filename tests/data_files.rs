//! Data files are checked as they are read: a cut section, a duplicate or unknown id, a bad
//! number, an atom outside the box or overlapping another is an error naming the atom and its
//! line; every peer scene of the shared directory loads.

use std::path::PathBuf;

use tamis::io::lammps::{LammpsData, LammpsError};

/// Three atoms: two 1.6 mm particles and a 16 mm bed grain (lines 11–13; velocities 17–19).
const GOOD: &str = "tiny\n\n3 atoms\n2 atom types\n\n0 0.16 xlo xhi\n0 0.16 ylo yhi\n0 0.3 zlo zhi\n\nAtoms\n\
1 1 0.0016 7800 0.07 0.07 0.2253\n2 1 0.0016 7800 0.072 0.07 0.2253\n3 2 0.016 2500 0.08 0.08 0.008\n\n\
Velocities\n\n1 0 0 -1 0 0 0\n2 0.5 0 -1 0 0 3\n3 0 0 0 0 0 0\n";

fn fails(text: &str, want: &[&str]) -> LammpsError {
    let e = LammpsData::parse(text).expect_err(text);
    let msg = e.to_string();
    eprintln!("→ {msg}");
    for w in want {
        assert!(msg.contains(w), "{msg:?} lacks {w:?}");
    }
    e
}

#[test]
fn the_good_file_loads() {
    let d = LammpsData::parse(GOOD).unwrap();
    assert_eq!(d.atoms.len(), 3);
    // A file without velocities starts at rest.
    let cut = GOOD.split("Velocities").next().unwrap();
    assert!(LammpsData::parse(cut).is_ok());
}

#[test]
fn bad_files_name_the_atom_and_the_line() {
    let cut_velocities = GOOD.trim_end().rsplit_once('\n').unwrap().0.to_string();
    let e = fails(
        &cut_velocities,
        &[
            "declares 3 atoms (line 3)",
            "Velocities section has 2",
            "cut short",
        ],
    );
    assert!(matches!(
        e,
        LammpsError::Count {
            section: "Velocities",
            found: 2,
            ..
        }
    ));
    let cut_atoms = GOOD.replace("3 2 0.016 2500 0.08 0.08 0.008\n", "");
    fails(&cut_atoms, &["declares 3 atoms", "Atoms section has 2"]);
    let table: &[(String, &[&str])] = &[
        (
            GOOD.replace("3 0 0 0 0 0 0", "2 0 0 0 0 0 0"),
            &["line 19: atom 2: a second velocity (the first is on line 18)"],
        ),
        (
            GOOD.replace("3 0 0 0 0 0 0", "7 0 0 0 0 0 0"),
            &["line 19: atom 7: a velocity for an atom id the Atoms section does not have"],
        ),
        (
            GOOD.replace("2 1 0.0016 7800 0.072", "1 1 0.0016 7800 0.072"),
            &["line 12: atom 1: the id appears twice (first on line 11)"],
        ),
        (
            GOOD.replace("0.072 0.07 0.2253", "0.0705 0.07 0.2253"),
            &[
                "line 11: atom 1: overlaps atom 2 (line 12)",
                "1 % of the smaller diameter",
            ],
        ),
        (
            GOOD.replace("0.072 0.07 0.2253", "0.07 0.07 0.2253"),
            &["atom 1: overlaps atom 2"],
        ),
        (
            GOOD.replace("0.08 0.08 0.008", "0.08 0.08 0.5"),
            &["line 13: atom 3: z = 0.5 is outside the box [0, 0.3]"],
        ),
        (
            GOOD.replace("0.07 0.07 0.2253", "0.07 nan 0.2253"),
            &["line 11: atom 1: position", "not finite"],
        ),
        (
            GOOD.replace("0.0016 7800 0.072", "0 7800 0.072"),
            &["line 12: atom 2: diameter = 0 must be finite and > 0"],
        ),
        (
            GOOD.replace("0.0016 7800 0.072", "0.0016 -7800 0.072"),
            &["line 12: atom 2: density = -7800 must be finite and > 0"],
        ),
        (
            GOOD.replace("3 2 0.016", "3 0 0.016"),
            &["line 13: atom 3: atom type 0"],
        ),
        (
            GOOD.replace("2 0.5 0 -1 0 0 3", "2 0.5 0 inf 0 0 3"),
            &["line 18: atom 2: velocity component inf is not finite"],
        ),
        (
            GOOD.replace("0 0.16 xlo xhi", "0.2 0.16 xlo xhi"),
            &["xlo < xhi"],
        ),
        (
            GOOD.replace("0 0.3 zlo zhi\n", ""),
            &["lacks one of the xlo xhi"],
        ),
        (
            GOOD.replace("0.072 0.07 0.2253", "0.072 abc 0.2253"),
            &["line 12", "\"abc\" is not a number"],
        ),
    ];
    for (text, want) in table {
        fails(text, want);
    }
}

#[test]
fn periodic_images_overlap_too_and_touching_spheres_are_fine() {
    // Two particles across the periodic x boundary, 1 mm apart through it.
    let wrap = GOOD
        .replace("0.07 0.07 0.2253", "0.0002 0.07 0.2253")
        .replace("0.072 0.07 0.2253", "0.1598 0.07 0.2253");
    fails(&wrap, &["atom 1: overlaps atom 2"]);
    // Exactly touching, and overlapping by 0.5 % of d (a soft contact): accepted.
    for x in ["0.0716", "0.071592"] {
        LammpsData::parse(&GOOD.replace("0.072 0.07 0.2253", &format!("{x} 0.07 0.2253"))).unwrap();
    }
}

/// The shared directory (see `tests/lammps_files.rs`).
fn shared_scenes() -> Option<PathBuf> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let shared = std::env::var_os("TAMIS_SHARED").map(PathBuf::from);
    shared
        .into_iter()
        .chain([root.join("../shared"), root.join("shared")])
        .map(|d| d.join("peers/scenes"))
        .find(|d| d.is_dir())
}

#[test]
fn every_peer_scene_loads() {
    let Some(dir) = shared_scenes() else {
        eprintln!("no shared directory: skipped");
        return;
    };
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let p = entry.unwrap().path();
        if p.extension().is_some_and(|e| e == "data") {
            let d = LammpsData::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            assert!(!d.atoms.is_empty());
            n += 1;
        }
    }
    assert!(n > 0);
    // A device is refused rather than read for ever.
    if std::path::Path::new("/dev/zero").exists() {
        assert!(
            LammpsData::read("/dev/zero")
                .unwrap_err()
                .to_string()
                .contains("not a regular file")
        );
    }
}
