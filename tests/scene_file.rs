//! Scene files as a user writes them: every key optional, unknown keys refused with a
//! suggestion, `--set` overrides, and every error — from parsing or from the build — located
//! at the line and column of its key. Each bad input is listed with the message it must give
//! (the list behind the table of `docs/cli.md`).

use tamis::scene::{
    BedSpec, EngineKind, Location, Scene, SceneFile, SceneFileError, SceneFileErrorKind,
};

/// A small scene's overrides (a 3 D × 5 D bed): builds in milliseconds.
fn small() -> Vec<String> {
    ["bed.height_over_d=3", "bed.lateral_over_d=5"]
        .map(String::from)
        .to_vec()
}

fn load(text: &str) -> Result<SceneFile, SceneFileError> {
    SceneFile::parse(text, "scene.toml", &small())
}

/// The error's text, which must contain every one of `want`.
fn fails(text: &str, overrides: &[&str], want: &[&str]) -> SceneFileError {
    // The small bed's overrides, but for a key the text sets itself.
    let mut o: Vec<String> = small()
        .into_iter()
        .filter(|o| {
            let leaf = o.split('=').next().unwrap().rsplit('.').next().unwrap();
            !text.contains(&format!("{leaf} =")) && !text.contains("kind = \"file\"")
        })
        .collect();
    o.extend(overrides.iter().map(|s| s.to_string()));
    let e = match SceneFile::parse(text, "scene.toml", &o) {
        Ok(f) => match f.build() {
            Ok(_) => panic!("{text:?} {overrides:?} was accepted"),
            Err(e) => e,
        },
        Err(e) => e,
    };
    let msg = e.to_string();
    // The `input → message` list of docs/cli.md: `cargo test --test scene_file -- --nocapture`.
    eprintln!("{text:?} {overrides:?} → {msg}");
    for w in want {
        assert!(
            msg.contains(w),
            "{text:?} {overrides:?}: {msg:?} lacks {w:?}"
        );
    }
    e
}

#[test]
fn an_empty_file_is_the_thesis_default() {
    assert_eq!(
        Scene::load("", "scene.toml", &[]).unwrap(),
        Scene::thesis_default()
    );
    assert_eq!(
        Scene::from_toml("# nothing\n").unwrap(),
        Scene::thesis_default()
    );
}

#[test]
fn a_partial_bed_keeps_the_defaults_of_its_kind() {
    let s = Scene::load("[bed]\nkind = \"powell\"\nheight_over_d = 7\n", "s", &[]).unwrap();
    let mut want = Scene::thesis_default();
    if let BedSpec::Powell { height_over_d, .. } = &mut want.bed {
        *height_over_d = 7.0;
    }
    assert_eq!(s, want);
    let s = Scene::load("[bed]\nkind = \"file\"\npath = \"x.data\"\n", "s", &[]).unwrap();
    assert_eq!(
        s.bed,
        BedSpec::File {
            path: "x.data".into(),
            frozen_type: 2
        }
    );
    // A partial section elsewhere keeps the other defaults too.
    let s = Scene::load("[contact]\ne_pg = 0.5\n[[blobs]]\ncount = 7\n", "s", &[]).unwrap();
    let mut want = Scene::thesis_default();
    want.contact.e_pg = 0.5;
    want.blobs[0].count = 7;
    assert_eq!(s, want);
}

#[test]
fn unknown_keys_are_located_with_a_suggestion() {
    let e = fails(
        "engine = \"soft\"\n[contact]\nk_npg = 2e5\ne_pgg = 0.8\n",
        &[],
        &[
            "scene.toml:4:1: unknown key `contact.e_pgg`",
            "did you mean `e_pg`?",
            "valid keys in [contact]: normal, tangential",
        ],
    );
    assert_eq!(e.line_column(), Some((4, 1)));
    assert!(matches!(*e.kind, SceneFileErrorKind::UnknownKey { .. }));
    fails(
        "[contacts]\ne_pg = 0.8\n",
        &[],
        &["1:2: unknown key `contacts`", "did you mean `contact`?"],
    );
    fails(
        "time_cap = 3\n",
        &[],
        &["unknown key `time_cap`", "valid keys at the top level"],
    );
    fails(
        "[bed]\npath = \"a.data\"\n",
        &[],
        &["unknown key `bed.path`", "did you mean `kind = \"file\"`?"],
    );
    fails(
        "[[blobs]]\ncount = 5\ncolour = 1\n",
        &[],
        &[
            "3:1: unknown key `blobs[0].colour`",
            "valid keys in [[blobs]]: count",
        ],
    );
    fails(
        "[contact.conventions]\nlever = \"radius\"\n",
        &[],
        &["did you mean `lever_arm`?"],
    );
}

#[test]
fn overrides_set_keys_and_name_themselves_in_errors() {
    let o: Vec<String> = [
        "contact.e_pg=0.6",
        "search=linked-cells",
        "blobs[0].count=50",
        "effects.rotation=false",
    ]
    .map(String::from)
    .to_vec();
    let s = Scene::load("[contact]\ne_pg = 0.9\n", "scene.toml", &o).unwrap();
    assert_eq!(s.contact.e_pg, 0.6);
    assert_eq!(s.search, "linked-cells");
    assert_eq!(s.blobs[0].count, 50);
    assert_eq!(s.effects.rotation, Some(false));
    let e = fails(
        "",
        &["contact.e_pgg=0.6"],
        &[
            "--set contact.e_pgg=0.6: unknown key `contact.e_pgg`",
            "did you mean `e_pg`?",
        ],
    );
    assert!(
        matches!(e.location, Location::Override { index: 2, .. }),
        "{:?}",
        e.location
    );
    fails(
        "",
        &["contact.e_pg"],
        &["--set contact.e_pg: malformed override", "key=value"],
    );
    fails("", &["=3"], &["malformed override", "no key"]);
    fails(
        "",
        &["blobs[5].count=3"],
        &["malformed override", "index 0 appends"],
    );
    fails(
        "",
        &["contact.e_pg=1.3"],
        &["--set contact.e_pg=1.3: contact.e_pg = 1.3 is invalid: must lie in (0, 1]"],
    );
    fails(
        "",
        &["engine=md"],
        &[
            "--set engine=md: engine = \"md\" is invalid",
            "soft",
            "event",
        ],
    );
}

#[test]
fn bad_values_are_located_at_the_value() {
    let e = fails(
        "[contact]\ne_pg = \"high\"\n",
        &[],
        &["scene.toml:2:8: contact.e_pg = \"high\" is invalid", "f64"],
    );
    assert_eq!(e.key(), Some("contact.e_pg"));
    fails(
        "integrator = \"Leapfrog\"\n",
        &[],
        &["1:14: integrator = \"Leapfrog\"", "Gear4"],
    );
    fails(
        "contact = 5\n",
        &[],
        &["1:11: contact = 5 is invalid", "write [contact]"],
    );
    fails("[engine]\nx = 1\n", &[], &["engine = {", "not a table"]);
    let e = SceneFile::parse("blobs = 3\n", "scene.toml", &[])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("1:9: blobs = 3 is invalid") && e.contains("[[blobs]]"),
        "{e}"
    );
    fails(
        "[bed]\nkind = \"file\"\n",
        &[],
        &["bed.path is missing", "data file"],
    );
    fails(
        "[bed]\nkind = \"sand\"\n",
        &[],
        &["2:8: bed.kind = \"sand\"", "powell", "file"],
    );
    fails(
        "[[blobs]]\ncount = 1.5\n",
        &[],
        &["2:9: blobs[0].count = 1.5"],
    );
    fails(
        "[contact.conventions]\nlever_arm = \"centre\"\n",
        &[],
        &["radius", "contact_point"],
    );
    fails("threads = -1\n", &[], &["1:11: threads = -1"]);
}

#[test]
fn syntax_errors_are_located() {
    fails(
        "[contact\ne_pg = 0.8\n",
        &[],
        &["scene.toml:1:", "TOML syntax"],
    );
    fails(
        "dt = 1e-7\ndt = 2e-7\n",
        &[],
        &["scene.toml:2:", "TOML syntax"],
    );
    fails("e_pg = \n", &[], &["TOML syntax"]);
}

#[test]
fn build_errors_are_located_at_their_key() {
    let e = fails(
        "[contact]\nk_npg = 2e5\ne_pg = 1.3\n",
        &[],
        &["scene.toml:3:8: contact.e_pg = 1.3 is invalid: must lie in (0, 1]"],
    );
    assert!(matches!(*e.kind, SceneFileErrorKind::Build(_)));
    // The same through from_build, for a caller that built the Scene itself.
    let text = "[contact]\nk_npg = 2e5\ne_pg = 1.3\n";
    let s = Scene::load(text, "scene.toml", &[]).unwrap();
    let e = SceneFileError::from_build(s.build().unwrap_err(), text, "scene.toml", &[]);
    assert_eq!(e.line_column(), Some((3, 8)), "{e}");
    let table: &[(&str, &[&str])] = &[
        (
            "search = \"nope\"\n",
            &[
                "1:10: search = \"nope\" is not known",
                "linked-cells",
                "cell-verlet-strict",
            ],
        ),
        (
            "integrator = \"Gear6\"\n",
            &[
                "1:14: integrator = \"Gear6\" is not known",
                "VelocityVerletHalf",
            ],
        ),
        (
            "[effects]\nfriction = false\nrotation = true\n",
            &[
                "3:12: effects.rotation = true without friction",
                "no torque",
            ],
        ),
        (
            "[contact]\ntangential = \"Frictionless\"\n",
            &["2:14: effects.friction = true with contact.tangential = Frictionless"],
        ),
        (
            "[[blobs]]\ncount = 1000000000000\n",
            &[
                "2:9: blobs[0].count = 1000000000000 is invalid",
                "limits.max_particles",
            ],
        ),
        (
            "[bed]\nheight_over_d = 1e9\n",
            &[
                "2:17: bed.height_over_d = 1000000000 is invalid",
                "limits.max_bed_spheres",
            ],
        ),
        (
            "dt_divisor = 5\n",
            &["1:14: dt_divisor = 5 is invalid: must be >= 10"],
        ),
        ("dt = 1e-5\n", &["1:6: dt: time step", "t_c/10"]),
        ("dt = -1e-7\n", &["1:6: dt = -0.0000001 is invalid", "> 0"]),
        (
            "gravity = 0\n",
            &["1:11: gravity = 0 is invalid: must be finite and > 0"],
        ),
        (
            "threads = 0\n",
            &["1:11: threads = 0 is invalid: must be >= 1"],
        ),
        (
            "[[blobs]]\ncount = -5\n",
            &["2:9: blobs[0].count = -5 is invalid: must be >= 1"],
        ),
        (
            "[[blobs]]\ndiameter = 0\n",
            &["blobs[0].diameter = 0 is invalid"],
        ),
        (
            "[[blobs]]\nmaterial = 3\n",
            &["2:12: blobs[0].material = 3 is invalid: must be < 1"],
        ),
        (
            "[[blobs]]\ngap = -0.01\n",
            &["2:7:", "overlaps the bed", "blobs[0].gap"],
        ),
        (
            "[[blobs]]\n[[blobs]]\n",
            &[
                "scene.toml:2:1: two blobs without blob_separation",
                "give blob_separation",
            ],
        ),
        (
            "blobs = []\n",
            &["1:9: blobs = [] with a Powell bed", "[[blobs]]"],
        ),
        (
            "[contact]\nk_npp = -5e5\n",
            &["2:9: contact.k_npp = -500000 is invalid", "N/m"],
        ),
        (
            "[contact]\nmu = -0.1\n",
            &["contact.mu = -0.1 is invalid", ">= 0"],
        ),
        (
            "[contact]\nk_t_over_k_n = 0\n",
            &["contact.k_t_over_k_n = 0 is invalid"],
        ),
        (
            "[bed]\ndispersion = 1.5\n",
            &["2:14: bed.dispersion = 1.5 is invalid: must lie in [0, 1)"],
        ),
        ("[bed]\ndiameter = 0\n", &["bed.diameter = 0 is invalid"]),
        (
            "[stop]\ntime_cap = 0\n",
            &["2:12: stop.time_cap = 0 is invalid"],
        ),
        (
            "[observers]\nsample_interval = -1\n",
            &["observers.sample_interval = -1 is invalid"],
        ),
        (
            "[observers]\nreceptacle_cells = 0\n",
            &["observers.receptacle_cells = 0 is invalid"],
        ),
        (
            "[outputs]\ncheckpoints_kept = 0\n",
            &["outputs.checkpoints_kept = 0 is invalid: must be >= 1"],
        ),
        (
            "[outputs]\nvtk_interval = -1\n",
            &["outputs.vtk_interval = -1 is invalid"],
        ),
        (
            "[event]\nt_c = -1e-6\n",
            &["2:7: event.t_c = -0.000001 is invalid"],
        ),
        (
            "[event]\nrest_collisions = 0\n",
            &["event.rest_collisions = 0 is invalid"],
        ),
        (
            "[bed_material]\ndensity = -2500\n",
            &["bed_material", "density"],
        ),
        (
            "[[particle_materials]]\npoisson_ratio = 0.7\n",
            &["particle_materials[0]", "Poisson ratio = 0.7"],
        ),
        (
            "[bed]\nkind = \"file\"\npath = \"no/such/file.data\"\n",
            &["3:8: bed.path: ", "no/such/file.data"],
        ),
        (
            "[bed]\nkind = \"file\"\npath = \"x\"\nfrozen_type = 0\n",
            &["4:15: bed.frozen_type = 0 is invalid"],
        ),
    ];
    for (text, want) in table {
        fails(text, &[], want);
    }
}

#[test]
fn an_error_about_a_default_value_says_so() {
    // contact.tangential set in the file, effects.friction left at its default (true): the
    // conflict points at the key the file did set.
    let e = fails(
        "[contact]\ntangential = \"Frictionless\"\n",
        &[],
        &["2:14:"],
    );
    assert_eq!(e.key(), Some("contact.tangential"));
}

#[test]
fn mistakes_in_a_huge_scene_are_reported_before_any_bed_is_generated() {
    // A 50-million-sphere bed with a typo in the search key: refused at once.
    let t = std::time::Instant::now();
    let text = "search = \"nope\"\n[bed]\nheight_over_d = 500\nlateral_over_d = 400\n[limits]\nmax_bed_spheres = 1000000000\n";
    let f = SceneFile::parse(text, "scene.toml", &[]).unwrap();
    let e = f.build().unwrap_err().to_string();
    assert!(e.contains("search = \"nope\""), "{e}");
    for bad in [
        "[event]\nrest_collisions = 0\n",
        "[effects]\nfriction = false\nrotation = true\n",
        "integrator = \"Gear6\"\n",
    ] {
        let f = SceneFile::parse(
            &format!("{bad}{text}").replace("search = \"nope\"\n", ""),
            "s",
            &[],
        )
        .unwrap();
        assert!(f.build().is_err());
    }
    assert!(t.elapsed().as_secs_f64() < 1.0, "{:?}", t.elapsed());
}

#[test]
fn warnings_for_choices_the_engine_cannot_honour_and_costly_choices() {
    let f = load("engine = \"event\"\n").unwrap();
    let w = f.build().unwrap().warnings;
    assert!(
        w.iter().any(|w| w.contains("the event engine runs smooth hard spheres: friction (mu = 0.3) and rotation are dropped")),
        "{w:?}"
    );
    assert!(w.iter().any(|w| w.contains("outputs.energy_interval = 0.01") && w.contains("soft engine only")), "{w:?}");
    let quiet = load("engine = \"event\"\n[effects]\nfriction = false\n[outputs]\nenergy_interval = 0\ncheckpoint_wall_interval = 0\n").unwrap();
    assert!(quiet.build().unwrap().warnings.is_empty());
    // Beyond the engine's bound it is an error at the key, before anything is built.
    let e = load("threads = 5000\n")
        .unwrap()
        .build()
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("1:11: threads = 5000") && e.contains("<= 1024"),
        "{e}"
    );
    let w = load("threads = 512\n").unwrap().build().unwrap().warnings;
    assert!(
        w.iter()
            .any(|w| w.contains("threads = 512 exceeds the") && w.contains("slower")),
        "{w:?}"
    );
    let w = load("dt = 1e-9\n").unwrap().build().unwrap().warnings;
    assert!(
        w.iter()
            .any(|w| w.contains("dt = 1e-9 s is t_c/") && w.contains("steps")),
        "{w:?}"
    );
    // The default soft scene has none.
    assert!(load("").unwrap().build().unwrap().warnings.is_empty());
}

#[test]
fn the_check_report_resolves_and_estimates() {
    let r = load("").unwrap().check().unwrap();
    assert_eq!(r.engine, "soft");
    assert_eq!(r.particles, 1000);
    assert!((r.diameter_ratio - 10.0).abs() < 0.2);
    assert_eq!(r.contact_classes.len(), 2);
    assert!((r.dt_over_t_c.unwrap() - 0.01).abs() < 1e-12);
    assert!(r.expected_time > 0.0 && r.expected_time <= r.time_cap);
    assert!(r.expected_steps.unwrap() <= r.max_steps.unwrap());
    assert!(r.memory_bytes > 13e6 && r.wall_time.unwrap() > 0.0);
    let text = r.to_string();
    for want in [
        "engine              soft",
        "t_c particle-grain",
        "dt ",
        "memory",
        "wall time",
    ] {
        assert!(text.contains(want), "{text}");
    }
    let json = serde_json::to_value(&r).unwrap();
    assert!(json.get("expected_steps").is_some());
    // The default scene's estimate reproduces its calibration run: ~27 million steps, ~465 s.
    let r = Scene::thesis_default().check().unwrap();
    eprintln!("{r}");
    let steps = r.expected_steps.unwrap() as f64;
    assert!((steps / 27_077_057.0 - 1.0).abs() < 0.1, "{steps}");
    assert!(
        (r.wall_time.unwrap() / 465.0 - 1.0).abs() < 0.1,
        "{:?}",
        r.wall_time
    );
    let e = load("engine = \"event\"\n").unwrap().check().unwrap();
    assert_eq!((e.dt, e.wall_time), (None, None));
}

#[test]
fn the_default_toml_documents_every_key_and_parses_back() {
    let t = Scene::default_toml();
    eprintln!("{t}");
    assert_eq!(Scene::from_toml(&t).unwrap(), Scene::thesis_default());
    assert!(t.contains("e_pg = 0.84"), "{t}");
    assert!(t.contains("# dt = 1e-7"), "{t}");
    assert!(t.contains("Lominé 2007 §3.5.3"), "{t}");
    // Every line that sets a key carries a comment.
    for line in t
        .lines()
        .filter(|l| l.contains(" = ") && !l.starts_with('#'))
    {
        assert!(line.contains("  # "), "undocumented: {line}");
    }
}

#[test]
fn a_resolved_scene_with_every_option_set_round_trips() {
    let mut s = Scene::thesis_default();
    s.engine = EngineKind::Event;
    s.dt = Some(1e-7);
    s.skin = Some(3e-4);
    s.blob_separation = Some(0.008);
    let mut b = s.blobs[0].clone();
    b.centre_xy = Some([0.05, 0.06]);
    b.gap = Some(0.02);
    b.velocity = [0.0, 0.0, -1.0];
    s.blobs.push(b);
    s.contact.k_t_over_k_n = Some(0.25);
    s.effects.rotation = Some(false);
    s.observers.exit_floor_z = Some(0.0008);
    s.event.max_events_per_particle = Some(10);
    let t = s.to_toml_resolved().unwrap();
    assert_eq!(Scene::from_toml(&t).unwrap(), s, "{t}");
    s.bed = BedSpec::File {
        path: "peers/scenes/scene_blob_1000.data".into(),
        frozen_type: 2,
    };
    s.blobs.clear();
    let t = s.to_toml_resolved().unwrap();
    assert!(t.contains("blobs = []"), "{t}");
    assert_eq!(Scene::from_toml(&t).unwrap(), s, "{t}");
}

/// The leaf key paths of a serialised scene, array indices as `[]`.
fn leaves(v: &toml::Value, prefix: &str, out: &mut Vec<String>) {
    match v {
        toml::Value::Table(t) => {
            for (k, v) in t {
                let p = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                leaves(v, &p, out);
            }
        }
        toml::Value::Array(a) if a.iter().any(|x| x.is_table()) => {
            for x in a {
                leaves(x, &format!("{prefix}[]"), out);
            }
        }
        _ => out.push(prefix.to_string()),
    }
}

/// Scenes that between them set every key: the default, one with every optional key set, and
/// one with a data-file bed.
fn full_scenes() -> Vec<Scene> {
    let mut all = Scene::thesis_default();
    all.dt = Some(1e-7);
    all.skin = Some(3e-4);
    all.blob_separation = Some(0.008);
    all.blobs[0].centre_xy = Some([0.05, 0.06]);
    all.blobs[0].gap = Some(0.02);
    all.contact.k_t_over_k_n = Some(0.25);
    all.effects.rotation = Some(true);
    all.observers.exit_floor_z = Some(0.0);
    all.event.max_events_per_particle = Some(10);
    let mut file = Scene::thesis_default();
    file.bed = BedSpec::File {
        path: "x.data".into(),
        frozen_type: 2,
    };
    vec![Scene::thesis_default(), all, file]
}

#[test]
fn every_key_has_a_doc_entry_and_every_entry_is_a_key() {
    let docs: Vec<&str> = tamis::scene::key_docs()
        .iter()
        .map(|d| d.path)
        .collect::<Vec<_>>()
        .leak()
        .to_vec();
    let mut all_leaves = Vec::new();
    for s in full_scenes() {
        let mut l = Vec::new();
        leaves(&toml::Value::try_from(&s).unwrap(), "", &mut l);
        for leaf in &l {
            assert!(
                docs.contains(&leaf.as_str()),
                "`{leaf}` has no entry in key_docs()"
            );
        }
        all_leaves.extend(l);
    }
    for d in &docs {
        assert!(
            all_leaves.iter().any(|l| l == d),
            "key_docs() documents `{d}`, which no scene has"
        );
    }
    // Each optional key of the docs is absent from the default (it is written commented out).
    let mut default = Vec::new();
    leaves(
        &toml::Value::try_from(Scene::thesis_default()).unwrap(),
        "",
        &mut default,
    );
    for d in tamis::scene::key_docs() {
        assert_eq!(
            d.unset.is_some(),
            !default.iter().any(|l| l == d.path) && d.bed_kind != Some("file"),
            "{}",
            d.path
        );
    }
}
