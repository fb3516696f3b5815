//! Bad inputs through the real binary: command-line flags, scene keys and values, data files,
//! checkpoints and run folders. Each case says the exit status it must get (1 for an error, 2
//! for a command-line mistake, 0 for a warning) and what its message must name (the key, the
//! line and column, the value, the bound or the suggestion); none may panic, and a refused
//! command must leave nothing run (no `summary.json` in its folder, no converted file).
//!
//! `docs/cli.md` has one row per case; `the_doc_lists_every_case` keeps the two in step. To
//! print the rows with the binary's actual messages:
//! `TAMIS_CLI_TABLE=/tmp/rows.md cargo test -p tamis-cli --test cli_bad_inputs`.

mod common;

use std::fs;
use std::path::{Path, PathBuf};

use common::{small_scene, tamis, write_scene};

/// One bad input.
struct Case {
    /// Short label, unique; the row of `docs/cli.md`.
    id: &'static str,
    /// Arguments of `tamis`, run in the fixture folder; `@MANY` is the machine's core count
    /// plus one.
    args: &'static [&'static str],
    /// Files written into the fixture folder first: (name, content).
    files: Vec<(&'static str, &'static str)>,
    /// Expected exit status.
    status: i32,
    /// Substrings stderr must contain.
    stderr: &'static [&'static str],
    /// Substrings stdout must contain (`tamis scene check` prints its warnings there).
    stdout: &'static [&'static str],
}

fn case(
    id: &'static str,
    args: &'static [&'static str],
    status: i32,
    stderr: &'static [&'static str],
) -> Case {
    Case {
        id,
        args,
        files: vec![],
        status,
        stderr,
        stdout: &[],
    }
}

/// `tamis scene check bad.toml`, bad.toml holding `text`: a scene mistake, found without
/// running anything.
fn scene(id: &'static str, text: &'static str, stderr: &'static [&'static str]) -> Case {
    Case {
        id,
        args: &["scene", "check", "bad.toml"],
        files: vec![("bad.toml", text)],
        status: 1,
        stderr,
        stdout: &[],
    }
}

/// A scene whose bed is the data file `path`, with the particles of the file.
macro_rules! bed_file {
    ($path:literal) => {
        concat!(
            "blobs = []\n[bed]\nkind = \"file\"\npath = \"",
            $path,
            "\"\nfrozen_type = 2\n"
        )
    };
}

/// A valid data file: two bed spheres (type 2) and one particle (type 1), with velocities.
const DATA_OK: &str = "\
tiny data
3 atoms
2 atom types
0 0.1 xlo xhi
0 0.1 ylo yhi
0 0.1 zlo zhi

Atoms # granular

1 2 0.016 2500 0.02 0.05 0.008
2 2 0.016 2500 0.06 0.05 0.008
3 1 0.0016 7800 0.05 0.05 0.05

Velocities

1 0 0 0 0 0 0
2 0 0 0 0 0 0
3 0 0 -0.1 0 0 0
";

/// Damaged copies of [`DATA_OK`]: (file, line replaced, by this; `None` = line removed).
const DATA_VARIANTS: &[(&str, &str, Option<&str>)] = &[
    ("velocities_cut.data", "3 0 0 -0.1 0 0 0", None),
    ("atoms_cut.data", "3 atoms", Some("4 atoms")),
    (
        "overlap.data",
        "2 2 0.016 2500 0.06 0.05 0.008",
        Some("2 2 0.016 2500 0.025 0.05 0.008"),
    ),
    (
        "outside.data",
        "3 1 0.0016 7800 0.05 0.05 0.05",
        Some("3 1 0.0016 7800 0.05 0.05 0.2"),
    ),
    (
        "not_a_number.data",
        "3 1 0.0016 7800 0.05 0.05 0.05",
        Some("3 1 0.0016 78O0 0.05 0.05 0.05"),
    ),
    (
        "duplicate_id.data",
        "2 2 0.016 2500 0.06 0.05 0.008",
        Some("1 2 0.016 2500 0.06 0.05 0.008"),
    ),
    (
        "velocity_id.data",
        "3 0 0 -0.1 0 0 0",
        Some("9 0 0 -0.1 0 0 0"),
    ),
    (
        "velocity_short.data",
        "3 0 0 -0.1 0 0 0",
        Some("3 0 0 -0.1 0 0"),
    ),
    (
        "zero_diameter.data",
        "3 1 0.0016 7800 0.05 0.05 0.05",
        Some("3 1 0 7800 0.05 0.05 0.05"),
    ),
    (
        "type_zero.data",
        "3 1 0.0016 7800 0.05 0.05 0.05",
        Some("3 0 0.0016 7800 0.05 0.05 0.05"),
    ),
    ("no_box.data", "0 0.1 zlo zhi", None),
];

/// Every bad input, by family.
fn cases() -> Vec<Case> {
    vec![
        // --- The command line (clap: status 2) ---
        case(
            "flag-unknown",
            &["run", "tiny.toml", "--bogus", "--out", "o_flag"],
            2,
            &["unexpected argument '--bogus'", "Usage: tamis run"],
        ),
        case(
            "flag-missing-value",
            &["run", "tiny.toml", "--out"],
            2,
            &["a value is required for '--out <OUT>'"],
        ),
        case(
            "threads-not-a-number",
            &["run", "tiny.toml", "--threads", "abc", "--out", "o_abc"],
            2,
            &["invalid value 'abc' for '--threads <THREADS>'"],
        ),
        case(
            "progress-unknown",
            &["run", "tiny.toml", "--progress", "loud", "--out", "o_loud"],
            2,
            &[
                "invalid value 'loud'",
                "[possible values: auto, lines, off]",
            ],
        ),
        case(
            "subcommand-unknown",
            &["frobnicate"],
            2,
            &["unrecognized subcommand 'frobnicate'"],
        ),
        case(
            "scene-subcommand-unknown",
            &["scene", "verify", "tiny.toml"],
            2,
            &["unrecognized subcommand 'verify'", "Usage: tamis scene"],
        ),
        case(
            "resume-without-folder",
            &["resume"],
            2,
            &["required arguments were not provided", "<DIR>"],
        ),
        case(
            "convert-one-argument",
            &["convert", "good.data"],
            2,
            &["required arguments were not provided", "<OUTPUT>"],
        ),
        // --- Values given on the command line (status 1) ---
        case(
            "threads-zero",
            &["run", "tiny.toml", "--threads", "0", "--out", "o_threads0"],
            2,
            &["--threads 0", "at least one thread"],
        ),
        case(
            "threads-above-max",
            &["scene", "check", "tiny.toml", "--set", "threads=2000"],
            1,
            &["threads", "must be <= 1024"],
        ),
        case(
            "threads-negative",
            &["scene", "check", "tiny.toml", "--set", "threads=-1"],
            1,
            &[
                "--set threads=-1",
                "threads = -1 is invalid",
                "expected usize",
            ],
        ),
        case(
            "set-without-equals",
            &["run", "tiny.toml", "--set", "foo", "--out", "o_foo"],
            1,
            &["--set foo: malformed override", "is not `key=value`"],
        ),
        case(
            "set-without-key",
            &["scene", "check", "tiny.toml", "--set", "=3"],
            1,
            &["`=3` has no key before `=`"],
        ),
        case(
            "set-unknown-key",
            &[
                "run",
                "tiny.toml",
                "--set",
                "contact.e_gp=0.5",
                "--out",
                "o_e_gp",
            ],
            1,
            &["unknown key `contact.e_gp`", "did you mean `e_pg`?"],
        ),
        case(
            "set-out-of-range",
            &[
                "run",
                "tiny.toml",
                "--set",
                "contact.e_pg=1.5",
                "--out",
                "o_e_pg",
            ],
            1,
            &["--set contact.e_pg=1.5", "contact.e_pg = 1.5", "(0, 1]"],
        ),
        case(
            "set-wrong-type",
            &["scene", "check", "tiny.toml", "--set", "contact.e_pg=abc"],
            1,
            &["contact.e_pg = \"abc\" is invalid", "expected f64"],
        ),
        case(
            "set-index-past-end",
            &["scene", "check", "tiny.toml", "--set", "blobs[3].count=3"],
            1,
            &["--set blobs[3].count=3", "`blobs[3]`", "appends one"],
        ),
        case(
            "set-table-as-value",
            &["scene", "check", "tiny.toml", "--set", "bed=3"],
            1,
            &["bed = 3 is invalid", "write [bed]"],
        ),
        case(
            "set-velocity-length",
            &[
                "scene",
                "check",
                "tiny.toml",
                "--set",
                "blobs[0].velocity=[1,2]",
            ],
            1,
            &["blobs[0].velocity", "expected an array of length 3"],
        ),
        case(
            "set-gravity-infinite",
            &["scene", "check", "tiny.toml", "--set", "gravity=inf"],
            1,
            &["gravity = inf is invalid", "finite and > 0"],
        ),
        // --- Scene files (status 1, located at line:column) ---
        scene(
            "key-unknown",
            "[contact]\ne_gp = 0.5\n",
            &[
                "bad.toml:2:1:",
                "unknown key `contact.e_gp`",
                "did you mean `e_pg`?",
            ],
        ),
        scene(
            "key-unknown-top-level",
            "enginee = \"soft\"\n",
            &["bad.toml:1:1:", "did you mean `engine`?"],
        ),
        scene(
            "section-unknown",
            "[contacts]\ne_pg = 0.5\n",
            &[
                "bad.toml:1:2:",
                "unknown key `contacts`",
                "did you mean `contact`?",
            ],
        ),
        scene(
            "key-of-the-other-bed-kind",
            "[bed]\npath = \"good.data\"\n",
            &["bad.toml:2:1:", "unknown key `bed.path`", "kind = \"file\""],
        ),
        scene(
            "type-string-for-number",
            "[contact]\ne_pg = \"high\"\n",
            &["bad.toml:2:8:", "contact.e_pg = \"high\"", "expected f64"],
        ),
        scene(
            "type-float-for-integer",
            "[[blobs]]\ncount = 2.5\n",
            &["bad.toml:2:9:", "blobs[0].count = 2.5", "expected i64"],
        ),
        scene(
            "type-value-for-table",
            "contact = 3\n",
            &["bad.toml:1:11:", "`contact` is a table: write [contact]"],
        ),
        scene(
            "type-table-for-value",
            "[gravity]\nx = 1\n",
            &["bad.toml:1:2:", "`gravity` is a value, not a table"],
        ),
        scene(
            "range-restitution",
            "[contact]\ne_pg = 1.3\n",
            &["bad.toml:2:8:", "contact.e_pg = 1.3", "must lie in (0, 1]"],
        ),
        scene(
            "range-stiffness",
            "[contact]\nk_npg = -1.0\n",
            &["bad.toml:2:9:", "contact.k_npg = -1", "> 0, N/m"],
        ),
        scene(
            "range-dispersion",
            "[bed]\ndispersion = 1.5\n",
            &["bad.toml:2:14:", "bed.dispersion = 1.5", "[0, 1)"],
        ),
        scene(
            "range-nan",
            "[contact]\nmu = nan\n",
            &["bad.toml:2:6:", "contact.mu = NaN", "finite and >= 0"],
        ),
        scene(
            "range-time-cap",
            "[stop]\ntime_cap = 0.0\n",
            &["bad.toml:2:12:", "stop.time_cap = 0", "> 0, s"],
        ),
        scene(
            "range-blob-count",
            "[[blobs]]\ncount = 0\n",
            &["bad.toml:2:9:", "blobs[0].count = 0", ">= 1"],
        ),
        scene(
            "range-material-index",
            "[[blobs]]\nmaterial = 3\n",
            &["bad.toml:2:12:", "blobs[0].material = 3", "must be < 1"],
        ),
        scene(
            "range-checkpoints-kept",
            "[outputs]\ncheckpoints_kept = 0\n",
            &["bad.toml:2:20:", "outputs.checkpoints_kept = 0", ">= 1"],
        ),
        scene(
            "search-unknown",
            "search = \"octree\"\n",
            &["bad.toml:1:10:", "search = \"octree\"", "valid: brute,"],
        ),
        scene(
            "integrator-unknown",
            "integrator = \"RK4\"\n",
            &[
                "bad.toml:1:14:",
                "unknown variant `RK4`",
                "`VelocityVerletHalf`",
            ],
        ),
        scene(
            "engine-unknown",
            "engine = \"quantum\"\n",
            &["bad.toml:1:10:", "expected `soft` or `event`"],
        ),
        scene(
            "bed-kind-unknown",
            "[bed]\nkind = \"voronoi\"\n",
            &[
                "bad.toml:2:8:",
                "bed.kind = \"voronoi\"",
                "`powell` or `file`",
            ],
        ),
        scene(
            "rotation-without-friction",
            "[effects]\nfriction = false\nrotation = true\n",
            &["bad.toml:3:12:", "effects.rotation = true without friction"],
        ),
        scene(
            "toml-syntax",
            "[contact]\ne_pg = = 0.5\n",
            &["bad.toml:2:8:", "TOML syntax"],
        ),
        scene(
            "toml-unclosed-table",
            "[contact\ne_pg = 0.5\n",
            &["bad.toml:1:9:", "TOML syntax: unclosed table"],
        ),
        case(
            "scene-file-missing",
            &["scene", "check", "nothere.toml"],
            1,
            &["nothere.toml: No such file or directory"],
        ),
        case(
            "run-scene-file-missing",
            &["run", "nothere.toml", "--out", "o_nothere"],
            1,
            &["nothere.toml: No such file or directory"],
        ),
        scene(
            "particles-over-limit",
            "[[blobs]]\ncount = 1000000000\n",
            &[
                "bad.toml:2:9:",
                "blobs[0].count = 1000000000",
                "limits.max_particles = 100000000",
            ],
        ),
        scene(
            "bed-over-limit",
            "[bed]\nheight_over_d = 1e6\n",
            &[
                "bad.toml:2:17:",
                "bed.height_over_d",
                "limits.max_bed_spheres",
            ],
        ),
        scene(
            "dt-above-t_c-over-10",
            "dt = 1e-3\n",
            &["bad.toml:1:6:", "dt = 1e-3 s exceeds t_c/10", "t_c ="],
        ),
        scene(
            "dt-divisor-below-10",
            "dt_divisor = 5.0\n",
            &["bad.toml:1:14:", "dt_divisor = 5", "must be >= 10"],
        ),
        scene(
            "two-blobs-without-separation",
            "[[blobs]]\ncount = 5\n[[blobs]]\ncount = 5\n",
            &["bad.toml:3:1:", "two blobs without blob_separation"],
        ),
        scene(
            "no-blobs-with-powell-bed",
            "blobs = []\n",
            &["bad.toml:1:9:", "blobs = [] with a Powell bed"],
        ),
        Case {
            id: "run-refuses-a-bad-scene",
            args: &["run", "bad.toml", "--out", "o_bad_dt"],
            files: vec![("bad.toml", "dt = 1e-3\n")],
            status: 1,
            stderr: &["bad.toml:1:6:", "exceeds t_c/10"],
            stdout: &[],
        },
        // --- Data files: a scene's `[bed] kind = "file"` (status 1) ---
        scene(
            "bed-file-without-path",
            "[bed]\nkind = \"file\"\n",
            &["bed.path is missing", "give path = "],
        ),
        scene(
            "bed-file-missing",
            bed_file!("nothere.data"),
            &["bad.toml:4:8: bed.path:", "nothere.data: No such file"],
        ),
        scene(
            "bed-file-is-a-folder",
            bed_file!("."),
            &["bad.toml:4:8: bed.path:", "not a regular file"],
        ),
        scene(
            "bed-file-velocities-cut",
            bed_file!("velocities_cut.data"),
            &[
                "bad.toml:4:8: bed.path:",
                "the Velocities section has 2 (the file is cut short?)",
            ],
        ),
        scene(
            "bed-file-overlap",
            bed_file!("overlap.data"),
            &["bad.toml:4:8: bed.path:", "atom 1: overlaps atom 2"],
        ),
        scene(
            "bed-file-frozen-type-zero",
            "blobs = []\n[bed]\nkind = \"file\"\npath = \"good.data\"\nfrozen_type = 0\n",
            &[
                "bad.toml:5:15:",
                "bed.frozen_type = 0",
                ">= 1 (an atom type)",
            ],
        ),
        scene(
            "bed-file-frozen-type-absent",
            "blobs = []\n[bed]\nkind = \"file\"\npath = \"good.data\"\nfrozen_type = 5\n",
            &["the bed has no spheres"],
        ),
        // --- Data files: `tamis convert` (status 1) ---
        case(
            "data-velocities-cut",
            &["convert", "velocities_cut.data", "c_vel.csv"],
            1,
            &["declares 3 atoms (line 2)", "Velocities section has 2"],
        ),
        case(
            "data-atoms-cut",
            &["convert", "atoms_cut.data", "c_atoms.csv"],
            1,
            &["declares 4 atoms (line 2)", "Atoms section has 3"],
        ),
        case(
            "data-overlap",
            &["convert", "overlap.data", "c_overlap.csv"],
            1,
            &["line 10: atom 1: overlaps atom 2 (line 11)", "1 %"],
        ),
        case(
            "data-outside-box",
            &["convert", "outside.data", "c_outside.csv"],
            1,
            &["line 12: atom 3: z = 0.2 is outside the box [0, 0.1]"],
        ),
        case(
            "data-not-a-number",
            &["convert", "not_a_number.data", "c_nan.csv"],
            1,
            &["line 12: density = \"78O0\" is not a number"],
        ),
        case(
            "data-duplicate-id",
            &["convert", "duplicate_id.data", "c_dup.csv"],
            1,
            &["line 11: atom 1: the id appears twice (first on line 10)"],
        ),
        case(
            "data-velocity-of-no-atom",
            &["convert", "velocity_id.data", "c_velid.csv"],
            1,
            &["line 18: atom 9: a velocity for an atom id"],
        ),
        case(
            "data-velocity-short",
            &["convert", "velocity_short.data", "c_velshort.csv"],
            1,
            &["line 18: missing wz"],
        ),
        case(
            "data-zero-diameter",
            &["convert", "zero_diameter.data", "c_diam.csv"],
            1,
            &["line 12: atom 3: diameter = 0 must be finite and > 0"],
        ),
        case(
            "data-type-zero",
            &["convert", "type_zero.data", "c_type0.csv"],
            1,
            &["line 12: atom 3: atom type 0: types start at 1"],
        ),
        case(
            "data-no-box",
            &["convert", "no_box.data", "c_nobox.csv"],
            1,
            &["lacks one of the xlo xhi / ylo yhi / zlo zhi lines"],
        ),
        case(
            "data-file-missing",
            &["convert", "nothere.data", "c_missing.csv"],
            1,
            &["nothere.data: No such file or directory"],
        ),
        // --- `tamis convert` of a conversion that does not exist (status 2) ---
        case(
            "convert-unknown-extension",
            &["convert", "good.data", "c_out.xyz"],
            2,
            &["c_out.xyz: unknown file kind", ".toml (scene), .data"],
        ),
        case(
            "convert-from-csv",
            &["convert", "good.csv", "c_from_csv.data"],
            2,
            &["good.csv: CSV and VTK files are outputs only"],
        ),
        case(
            "convert-scene-to-scene",
            &["convert", "tiny.toml", "c_scene.toml"],
            2,
            &["a scene file is written from a data file only"],
        ),
        case(
            "convert-set-on-data",
            &["convert", "good.data", "c_set.csv", "--set", "threads=2"],
            2,
            &["--set applies to a scene input (.toml) only"],
        ),
        // --- Checkpoints and run folders ---
        case(
            "resume-empty-folder",
            &["resume", "empty"],
            1,
            &["empty: not a run folder (it has no scene.toml)"],
        ),
        case(
            "resume-complete-run",
            &["resume", "done"],
            1,
            &["done: the run is complete (it stopped: TimeCap)", "--force"],
        ),
        case(
            "resume-event-run",
            &["resume", "event_run"],
            1,
            &["event-engine runs have no checkpoints", "tamis run"],
        ),
        case(
            "resume-truncated-checkpoints",
            &["resume", "ck_truncated", "--progress", "off"],
            1,
            &[
                "warning: skipped",
                "truncated or damaged checkpoint",
                "no checkpoint to resume from",
            ],
        ),
        case(
            "resume-bit-flipped-checkpoints",
            &["resume", "ck_flipped", "--progress", "off"],
            1,
            &[
                "checksum does not match its content",
                "no checkpoint to resume from",
            ],
        ),
        case(
            "run-into-a-run",
            &["run", "tiny.toml", "--out", "done", "--progress", "off"],
            1,
            &["done: the folder already holds a run"],
        ),
        case(
            "out-under-a-file",
            &[
                "run",
                "tiny.toml",
                "--out",
                "a_file/run",
                "--progress",
                "off",
            ],
            1,
            &[
                "a_file/run: cannot create the output folder",
                "Not a directory",
            ],
        ),
        case(
            "out-is-a-file",
            &["run", "tiny.toml", "--out", "a_file", "--progress", "off"],
            1,
            &["a_file: cannot use as the output folder: it is not a folder"],
        ),
        case(
            "plot-empty-folder",
            &["plot", "empty"],
            1,
            &[
                "empty/run.json: missing",
                "is this a `tamis run` output folder?",
            ],
        ),
        // --- Warnings: the command proceeds (status 0) ---
        case(
            "warn-threads-above-cores",
            &[
                "run",
                "tiny.toml",
                "--threads",
                "@MANY",
                "--out",
                "o_many",
                "--progress",
                "off",
            ],
            0,
            &[
                "warning: threads = ",
                "cores",
                "results do not depend on it",
            ],
        ),
        case(
            "warn-event-drops-friction",
            &[
                "run",
                "tiny.toml",
                "--set",
                "engine=event",
                "--out",
                "o_event",
                "--progress",
                "off",
            ],
            0,
            &[
                "warning: the event engine runs smooth hard spheres",
                "friction (mu = 0.3) and rotation are dropped",
            ],
        ),
        Case {
            id: "warn-check-event-outputs",
            args: &["scene", "check", "tiny.toml", "--set", "engine=event"],
            files: vec![],
            status: 0,
            stderr: &[],
            stdout: &[
                "friction (mu = 0.3) and rotation are dropped",
                "energy.csv are written by the soft engine only",
            ],
        },
        Case {
            id: "warn-check-trapping",
            args: &[
                "scene",
                "check",
                "tiny.toml",
                "--set",
                "blobs[0].diameter=0.01",
            ],
            files: vec![],
            status: 0,
            stderr: &[],
            stdout: &["warning: D/d = ", "below the trapping threshold"],
        },
        case(
            "warn-resume-skips-damaged-newest",
            &["resume", "ck_newest_cut", "--progress", "off"],
            0,
            &["warning: skipped", "checkpoint_000001.ckpt", "truncated"],
        ),
    ]
}

/// The fixture folder: a tiny scene, data files, finished, event and killed runs, an empty
/// folder and a regular file.
fn fixtures() -> tempfile::TempDir {
    let tmp = tempfile::tempdir().expect("temp dir");
    let d = tmp.path();
    write_scene(d, "tiny.toml", &small_scene(5, 0.05));
    let mut ck = small_scene(5, 0.05);
    ck.outputs.checkpoint_interval = 0.02;
    write_scene(d, "ckpt.toml", &ck);
    fs::write(d.join("good.data"), DATA_OK).expect("data file");
    for (name, line, by) in DATA_VARIANTS {
        assert!(DATA_OK.contains(line), "{name}: `{line}` not in DATA_OK");
        let text: String = DATA_OK
            .lines()
            .filter_map(|l| if l == *line { *by } else { Some(l) })
            .map(|l| format!("{l}\n"))
            .collect();
        fs::write(d.join(name), text).expect("data file");
    }
    fs::write(d.join("good.csv"), "id,type\n1,2\n").expect("csv");
    fs::create_dir(d.join("empty")).expect("empty folder");
    fs::write(d.join("a_file"), "not a folder\n").expect("regular file");
    run_ok(d, &["run", "tiny.toml", "--out", "done"]);
    run_ok(
        d,
        &[
            "run",
            "tiny.toml",
            "--set",
            "engine=event",
            "--out",
            "event_run",
        ],
    );
    // A run killed after its checkpoints: the finished run without its summary.
    run_ok(d, &["run", "ckpt.toml", "--out", "killed"]);
    fs::remove_file(d.join("killed/summary.json")).expect("summary removed");
    let ckpts = |dir: &Path| -> Vec<PathBuf> {
        let mut v: Vec<PathBuf> = fs::read_dir(dir.join("checkpoints"))
            .expect("checkpoints folder")
            .map(|e| e.expect("entry").path())
            .filter(|p| p.extension().is_some_and(|e| e == "ckpt"))
            .collect();
        v.sort();
        v
    };
    assert_eq!(ckpts(&d.join("killed")).len(), 2, "two checkpoints kept");
    for name in ["ck_truncated", "ck_flipped", "ck_newest_cut", "ck_ok"] {
        copy_dir(&d.join("killed"), &d.join(name));
    }
    for p in ckpts(&d.join("ck_truncated")) {
        truncate(&p, 100);
    }
    for p in ckpts(&d.join("ck_flipped")) {
        let mut b = fs::read(&p).expect("checkpoint");
        let k = b.len() / 2;
        b[k] ^= 0x10;
        fs::write(&p, b).expect("checkpoint");
    }
    truncate(ckpts(&d.join("ck_newest_cut")).last().expect("newest"), 100);
    tmp
}

fn truncate(p: &Path, len: usize) {
    let b = fs::read(p).expect("checkpoint");
    fs::write(p, &b[..len.min(b.len())]).expect("checkpoint");
}

fn copy_dir(from: &Path, to: &Path) {
    fs::create_dir_all(to).expect("folder");
    for e in fs::read_dir(from).expect("folder") {
        let e = e.expect("entry");
        let p = e.path();
        if p.is_dir() {
            copy_dir(&p, &to.join(e.file_name()));
        } else {
            fs::copy(&p, to.join(e.file_name())).expect("copy");
        }
    }
}

fn run_ok(dir: &Path, args: &[&str]) {
    let out = tamis()
        .current_dir(dir)
        .args(args)
        .args(["--progress", "off"])
        .output()
        .expect("tamis runs");
    assert!(
        out.status.success(),
        "fixture `tamis {}` failed: {}",
        args.join(" "),
        String::from_utf8_lossy(&out.stderr)
    );
}

fn many_threads() -> String {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    (cores + 1).to_string()
}

/// What a refused command must leave as it was: `(path, content before)` of each run
/// folder's `summary.json` (after `--out`, or the folder of `resume`) and each `convert`
/// output.
fn guarded(dir: &Path, args: &[String]) -> Vec<(PathBuf, Option<Vec<u8>>)> {
    let mut paths = Vec::new();
    for (i, a) in args.iter().enumerate() {
        if (a == "--out" || a == "-o") && i + 1 < args.len() {
            paths.push(dir.join(&args[i + 1]).join("summary.json"));
        }
    }
    match args.first().map(String::as_str) {
        Some("resume") if args.len() > 1 => paths.push(dir.join(&args[1]).join("summary.json")),
        Some("convert") if args.len() > 2 => paths.push(dir.join(&args[2])),
        _ => {}
    }
    paths
        .into_iter()
        .map(|p| {
            let before = fs::read(&p).ok();
            (p, before)
        })
        .collect()
}

/// The message a user reads, abbreviated: the first warning and the error (with clap's next
/// line when the error line ends in `:`), or the first two warnings when there is no error.
fn message(stderr: &str, stdout: &str) -> String {
    let lines: Vec<&str> = stderr.lines().collect();
    let warnings = lines
        .iter()
        .chain(&stdout.lines().collect::<Vec<_>>())
        .filter(|l| l.starts_with("warning:"))
        .map(|l| l.to_string())
        .collect::<Vec<_>>();
    let error = lines.iter().position(|l| l.starts_with("error:")).map(|i| {
        let mut e = lines[i].to_string();
        if e.ends_with(':')
            && let Some(next) = lines.get(i + 1)
        {
            e = format!("{e} {}", next.trim());
        }
        e
    });
    let picked: Vec<String> = match error {
        Some(e) => warnings.into_iter().take(1).chain(Some(e)).collect(),
        None => warnings.into_iter().take(2).collect(),
    };
    picked
        .iter()
        .map(|l| {
            if l.chars().count() > 170 {
                format!("{}…", l.chars().take(170).collect::<String>())
            } else {
                l.clone()
            }
        })
        .collect::<Vec<_>>()
        .join(" / ")
}

#[test]
fn every_bad_input_gets_its_status_and_message() {
    let tmp = fixtures();
    let d = tmp.path();
    let many = many_threads();
    let mut failures = Vec::new();
    let mut rows = Vec::new();
    for c in cases() {
        for (name, text) in &c.files {
            fs::write(d.join(name), text).expect("case file");
        }
        let args: Vec<String> = c.args.iter().map(|a| a.replace("@MANY", &many)).collect();
        let before = guarded(d, &args);
        let out = tamis()
            .current_dir(d)
            .args(&args)
            .output()
            .expect("tamis runs");
        let stderr = String::from_utf8_lossy(&out.stderr).to_string();
        let stdout = String::from_utf8_lossy(&out.stdout).to_string();
        let mut why = Vec::new();
        if out.status.code() != Some(c.status) {
            why.push(format!("status {:?}, expected {}", out.status, c.status));
        }
        if stderr.contains("panicked") || stderr.contains("RUST_BACKTRACE") {
            why.push("it panicked".into());
        }
        for s in c.stderr {
            if !stderr.contains(s) {
                why.push(format!("stderr lacks `{s}`"));
            }
        }
        for s in c.stdout {
            if !stdout.contains(s) {
                why.push(format!("stdout lacks `{s}`"));
            }
        }
        if c.status != 0 {
            for (p, was) in &before {
                if fs::read(p).ok() != *was {
                    why.push(format!("refused, yet {} was written", p.display()));
                }
            }
        }
        if !why.is_empty() {
            failures.push(format!(
                "{}: tamis {}\n  {}\n  stderr: {stderr}",
                c.id,
                args.join(" "),
                why.join("; ")
            ));
        }
        let shown = c.args.join(" ").replace("@MANY", "CORES+1");
        let input = match c.files.as_slice() {
            [(name, text), ..] => format!(
                "`tamis {shown}` with {name}: `{}`",
                text.trim_end().replace('\n', "; ")
            ),
            [] => format!("`tamis {shown}`"),
        };
        rows.push(format!(
            "| `{}` | {input} | {} | `` {} `` |",
            c.id,
            out.status.code().map_or("signal".into(), |s| s.to_string()),
            message(&stderr, &stdout).replace('|', "\\|")
        ));
    }
    if let Some(path) = std::env::var_os("TAMIS_CLI_TABLE") {
        fs::write(path, rows.join("\n") + "\n").expect("table written");
    }
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n{}",
        failures.len(),
        cases().len(),
        failures.join("\n")
    );
}

#[test]
fn a_valid_input_of_each_family_is_accepted() {
    let tmp = fixtures();
    let d = tmp.path();
    fs::write(d.join("bed_file.toml"), bed_file!("good.data")).expect("scene");
    for args in [
        // Flags and --set.
        vec![
            "run",
            "tiny.toml",
            "--threads",
            "1",
            "--set",
            "contact.e_pg=0.8",
            "--out",
            "v_run",
            "--progress",
            "off",
        ],
        // A scene file.
        vec!["scene", "check", "tiny.toml"],
        // A data file as a bed, and converted.
        vec!["scene", "check", "bed_file.toml"],
        vec!["convert", "good.data", "v_good.csv"],
        vec!["convert", "good.data", "v_good.toml"],
        // A killed run with its checkpoints.
        vec!["resume", "ck_ok", "--progress", "off"],
        // A run folder plotted; a finished run rerun with --force.
        vec!["plot", "done"],
        vec![
            "run",
            "tiny.toml",
            "--out",
            "done",
            "--force",
            "--progress",
            "off",
        ],
    ] {
        let out = tamis()
            .current_dir(d)
            .args(&args)
            .output()
            .expect("tamis runs");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            out.status.success() && !stderr.contains("error"),
            "tamis {}: {:?}\n{stderr}",
            args.join(" "),
            out.status
        );
    }
    assert!(d.join("v_run/summary.json").is_file());
    assert!(d.join("ck_ok/summary.json").is_file(), "resume finished");
    assert!(d.join("v_good.csv").is_file());
    assert!(d.join("done/plots").is_dir());
}

#[test]
fn case_ids_are_unique_and_enough() {
    let cs = cases();
    let mut ids: Vec<&str> = cs.iter().map(|c| c.id).collect();
    ids.sort_unstable();
    let n = ids.len();
    ids.dedup();
    assert_eq!(ids.len(), n, "duplicate case ids");
    assert!(n >= 35, "only {n} cases");
}

#[test]
fn the_doc_lists_every_case() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/cli.md");
    let doc = fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let missing: Vec<&str> = cases()
        .iter()
        .map(|c| c.id)
        .filter(|id| !doc.contains(&format!("| `{id}` |")))
        .collect();
    assert!(
        missing.is_empty(),
        "docs/cli.md has no row for: {}",
        missing.join(", ")
    );
}
