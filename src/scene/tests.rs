//! Unit tests of the scene schema and its resolution.

use super::*;

fn small() -> Scene {
    Scene::small(3.0, 5.0, 50)
}

#[test]
fn default_scene_builds_with_thesis_values() {
    let b = small().build().unwrap();
    assert!(b.warnings.is_empty(), "{:?}", b.warnings);
    assert_eq!(b.system.particles.len(), 50);
    assert!((b.bed_diameter / b.particle_diameter - 10.0).abs() < 0.2);
    // dt = t_c/100 of the stiffest (particle–particle, k = 5e5) pair.
    assert!((b.config.dt - b.t_c / 100.0).abs() < 1e-20);
    assert!(b.t_c > 1.2e-5 && b.t_c < 1.35e-5, "{}", b.t_c);
    let lowest = b
        .system
        .particles
        .pos
        .iter()
        .map(|p| p.z)
        .fold(f64::INFINITY, f64::min);
    assert!(lowest - 0.0008 >= b.bed_top + 0.9 * b.bed_diameter);
}

#[test]
fn toml_round_trip() {
    let s = Scene::thesis_default();
    let t = s.to_toml().unwrap();
    assert_eq!(Scene::from_toml(&t).unwrap(), s);
}

#[test]
fn the_peer_conventions_are_a_scene_key_that_reaches_the_engine() {
    let t = small().to_toml().unwrap();
    // A scene written before the key existed still loads, with the thesis's conventions.
    let old: String = t
        .lines()
        .filter(|l| !l.contains("lever_arm") && !l.contains("spring ="))
        .filter(|l| !l.contains("[contact.conventions]"))
        .map(|l| format!("{l}\n"))
        .collect();
    let s = Scene::from_toml(&old).unwrap();
    assert_eq!(s.contact.conventions, tamis_contact::Conventions::THESIS);
    let t = t.replace("lever_arm = \"radius\"", "lever_arm = \"contact_point\"");
    let t = t.replace("spring = \"rotate\"", "spring = \"project\"");
    let s = Scene::from_toml(&t).unwrap();
    assert_eq!(s.contact.conventions, tamis_contact::Conventions::LIGGGHTS);
    assert_eq!(
        s.build().unwrap().choice.conventions,
        tamis_contact::Conventions::LIGGGHTS
    );
    let mut nan_floor = small();
    nan_floor.observers.exit_floor_z = Some(f64::NAN);
    let e = nan_floor.build().unwrap_err().to_string();
    assert!(e.contains("exit_floor_z") && e.contains("finite"), "{e}");
    let bad = t.replace("lever_arm = \"contact_point\"", "lever_arm = \"centre\"");
    let e = Scene::from_toml(&bad).unwrap_err().to_string();
    assert!(e.contains("radius") && e.contains("contact_point"), "{e}");
}

#[test]
fn bad_values_name_value_and_bound() {
    let mut s = small();
    s.blobs[0].count = -5;
    let e = s.build().unwrap_err().to_string();
    assert!(
        e.contains("count") && e.contains("-5") && e.contains(">= 1"),
        "{e}"
    );
    let mut s = small();
    s.contact.e_pg = 1.2;
    let e = s.build().unwrap_err().to_string();
    assert!(
        e.contains("e_pg") && e.contains("1.2") && e.contains("(0, 1]"),
        "{e}"
    );
    let mut s = small();
    s.contact.e_pp = 0.0;
    assert!(s.build().unwrap_err().to_string().contains("e_pp"));
    let mut s = small();
    s.dt = Some(5e-6);
    let e = s.build().unwrap_err().to_string();
    assert!(e.contains("dt = 5e-6") && e.contains("t_c/10"), "{e}");
    let mut s = small();
    s.blobs[0].gap = Some(-0.01);
    let e = s.build().unwrap_err().to_string();
    assert!(e.contains("overlaps the bed"), "{e}");
}

#[test]
fn large_particles_warn_about_trapping() {
    let mut s = small();
    s.blobs[0].diameter = 0.016 / 5.0;
    s.blobs[0].count = 20;
    let b = s.build().unwrap();
    assert!(
        b.warnings
            .iter()
            .any(|w| w.contains("Phi_a = 6.464") && w.contains("D/d = 4.9")),
        "{:?}",
        b.warnings
    );
}

/// A scene whose bed cannot be built: a check that fires on it ran before the bed.
fn with_missing_bed_file(mut s: Scene) -> Scene {
    s.bed = BedSpec::File {
        path: "no/such/file.data".into(),
        frozen_type: 2,
    };
    s
}

#[test]
fn an_unknown_search_method_is_refused_before_the_bed_with_the_valid_keys() {
    let mut s = with_missing_bed_file(small());
    s.search = "nope".into();
    let e = s.build().unwrap_err();
    assert!(matches!(e, SceneError::UnknownName { .. }), "{e}");
    let e = e.to_string();
    assert!(e.contains("search") && e.contains("\"nope\""), "{e}");
    for m in tamis_broadphase::Method::ALL {
        assert!(e.contains(m.key()), "{e} lacks {}", m.key());
    }
}

#[test]
fn an_integrator_outside_the_soft_registry_is_refused_with_the_valid_ones() {
    let mut s = with_missing_bed_file(small());
    s.integrator = Scheme::Gear6;
    let e = s.build().unwrap_err().to_string();
    assert!(e.contains("integrator") && e.contains("Gear6"), "{e}");
    for k in tamis_soft::registry::SCHEMES {
        assert!(e.contains(&format!("{k:?}")), "{e} lacks {k:?}");
    }
    // A name that is no scheme at all fails in the TOML, which lists every scheme.
    let t = small()
        .to_toml()
        .unwrap()
        .replace("\"VelocityVerletHalf\"", "\"Leapfrog\"");
    let e = Scene::from_toml(&t).unwrap_err();
    assert!(matches!(e, SceneError::File(_)), "{e}");
    let e = e.to_string();
    assert!(e.contains("Leapfrog") && e.contains("Gear4"), "{e}");
}

#[test]
fn rotation_without_friction_and_friction_without_a_friction_law_are_refused() {
    let mut s = with_missing_bed_file(small());
    s.effects.friction = false;
    s.effects.rotation = Some(true);
    let e = s.build().unwrap_err();
    assert!(matches!(e, SceneError::Conflict { .. }), "{e}");
    assert!(e.to_string().contains("rotation"), "{e}");
    let mut s = with_missing_bed_file(small());
    s.contact.tangential = TangentialChoice::Frictionless;
    let e = s.build().unwrap_err().to_string();
    assert!(e.contains("friction") && e.contains("CundallStrack"), "{e}");
    // Each accepted combination builds (friction forces without spin included).
    for (friction, rotation) in [(true, None), (true, Some(false)), (true, Some(true))] {
        let mut s = small();
        s.effects.friction = friction;
        s.effects.rotation = rotation;
        s.build().unwrap();
    }
    let mut s = small();
    s.effects.friction = false;
    s.contact.tangential = TangentialChoice::Frictionless;
    assert_eq!(
        s.build().unwrap().choice.laws.tangential,
        TangentialChoice::Frictionless
    );
}

#[test]
fn bad_law_parameters_fail_at_build_time() {
    let mut s = with_missing_bed_file(small());
    s.contact.k_t_over_k_n = Some(-0.5);
    let e = s.build().unwrap_err().to_string();
    assert!(e.contains("k_t_over_k_n") && e.contains("-0.5"), "{e}");
    let mut s = with_missing_bed_file(small());
    s.skin = Some(0.0);
    assert!(s.build().unwrap_err().to_string().contains("skin"));
    let mut s = with_missing_bed_file(small());
    s.blobs[0].velocity = [0.0, f64::NAN, 0.0];
    assert!(s.build().unwrap_err().to_string().contains("velocity"));
}

/// What the registry (`tamis_soft::with_engine`) accepts is what `build` accepts: every search
/// method and every soft integrator of a built scene starts and takes a step.
#[test]
fn every_choice_that_builds_also_starts() {
    let mut s = small();
    s.blobs[0].count = 8;
    for m in tamis_broadphase::Method::ALL {
        for scheme in tamis_soft::registry::SCHEMES {
            s.search = m.key().into();
            s.integrator = scheme;
            let b = s.build().unwrap();
            let (out, _) = crate::percolation::run_soft_steps(&b, 1)
                .unwrap_or_else(|e| panic!("{} + {scheme:?}: {e}", m.key()));
            assert_eq!(out.stats.steps, 1);
        }
    }
}

/// The scene's TOML without the lines of `keys` and without the `[section]` tables of
/// `sections`: a scene file written before those keys existed.
fn without(toml: &str, keys: &[&str], sections: &[&str]) -> String {
    let mut out = String::new();
    let mut skipping = false;
    for line in toml.lines() {
        if line.starts_with('[') {
            skipping = sections.iter().any(|s| line.trim() == format!("[{s}]"));
        }
        if skipping || keys.iter().any(|k| line.starts_with(&format!("{k} ="))) {
            continue;
        }
        out.push_str(line);
        out.push('\n');
    }
    out
}

#[test]
fn scene_files_without_the_engine_gravity_and_event_keys_still_load() {
    let t = Scene::thesis_default().to_toml().unwrap();
    assert!(
        t.contains("engine = \"soft\"") && t.contains("[event]"),
        "{t}"
    );
    let old = without(&t, &["engine", "gravity"], &["event"]);
    assert!(!old.contains("engine") && !old.contains("[event]") && !old.contains("gravity"));
    let s = Scene::from_toml(&old).unwrap();
    assert_eq!(s, Scene::thesis_default());
    assert_eq!(s.engine, EngineKind::Soft);
    assert_eq!(s.gravity, tamis_core::G);
    // A partial [event] section keeps the other defaults; a typo in it is an error.
    let partial = format!("{old}\n[event]\nmax_events_per_particle = 500\n");
    let s = Scene::from_toml(&partial).unwrap();
    assert_eq!(
        s.event,
        EventSpec {
            max_events_per_particle: Some(500),
            ..EventSpec::default()
        }
    );
    let typo = format!("{old}\n[event]\nt_cc = 1e-6\n");
    let e = Scene::from_toml(&typo).unwrap_err().to_string();
    assert!(e.contains("t_cc"), "{e}");
}

#[test]
fn the_engine_is_a_scene_key() {
    let t = small().to_toml().unwrap();
    let s = Scene::from_toml(&t.replace("engine = \"soft\"", "engine = \"event\"")).unwrap();
    assert_eq!(s.engine, EngineKind::Event);
    assert_eq!(s.build().unwrap().engine, EngineKind::Event);
    let e = Scene::from_toml(&t.replace("engine = \"soft\"", "engine = \"md\""))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("md") && e.contains("soft") && e.contains("event"),
        "{e}"
    );
    let e = EngineKind::from_key("md").unwrap_err().to_string();
    assert!(e.contains("\"md\"") && e.contains("soft, event"), "{e}");
    for k in EngineKind::ALL {
        assert_eq!(EngineKind::from_key(k.key()).unwrap(), k);
    }
}

#[test]
fn the_event_section_resolves_into_the_thesis_event_settings() {
    let b = small().build().unwrap();
    // The defaults are the event engine's own, i.e. the thesis's production ED.
    assert_eq!(b.event, tamis_event::EventConfig::default());
    assert_eq!(b.event.t_c, 1e-6);
    assert_eq!(b.event.rest, Some(tamis_event::RestRule { collisions: 64 }));
    assert!(!b.event.rotation && !b.event.periodic_pairs);
    let mut s = small();
    s.event.max_events_per_particle = Some(1000);
    s.event.rest_collisions = None;
    s.event.t_c = 0.0;
    let b = s.build().unwrap();
    assert_eq!(b.event.max_events, Some(1000 * 50 + EVENT_BUDGET_FLOOR));
    assert_eq!((b.event.rest, b.event.t_c), (None, 0.0));
    for (what, bad) in [
        ("event.t_c", {
            let mut s = small();
            s.event.t_c = -1e-6;
            s
        }),
        ("event.rest_collisions", {
            let mut s = small();
            s.event.rest_collisions = Some(0);
            s
        }),
        ("event.max_events_per_particle", {
            let mut s = small();
            s.event.max_events_per_particle = Some(0);
            s
        }),
    ] {
        let e = with_missing_bed_file(bad).build().unwrap_err().to_string();
        assert!(e.contains(what), "{e}");
    }
}

#[test]
fn gravity_is_a_checked_scene_parameter_for_both_engines() {
    let b = small().build().unwrap();
    assert_eq!(b.config.gravity, tamis_core::GRAVITY);
    assert_eq!(b.event.gravity, tamis_core::G);
    let mut s = small();
    s.gravity = 1.62;
    let b = s.build().unwrap();
    assert_eq!(b.config.gravity, tamis_core::DVec3::new(0.0, 0.0, -1.62));
    assert_eq!(b.event.gravity, 1.62);
    for g in [0.0, -9.81, f64::NAN, f64::INFINITY] {
        let mut s = with_missing_bed_file(small());
        s.gravity = g;
        let e = s.build().unwrap_err().to_string();
        assert!(e.contains("gravity") && e.contains("> 0"), "{g}: {e}");
    }
}

#[test]
fn one_seed_sets_the_bed_and_every_blob() {
    let mut s = small();
    let mut b = s.blobs[0].clone();
    b.seed = 99;
    s.blobs.push(b);
    s.reseed(5);
    assert!(matches!(s.bed, BedSpec::Powell { seed: 5, .. }));
    assert_eq!(s.blobs[0].seed, 5 * 1_000_003 + 1);
    assert_eq!(s.blobs[1].seed, 5 * 1_000_003 + 2);
}

#[test]
fn blob_ids_follow_the_blobs() {
    let mut s = small();
    let mut b = s.blobs[0].clone();
    b.count = 20;
    b.diameter = 0.0012;
    s.blobs.push(b);
    s.blob_separation = Some(0.008);
    let b = s.build().unwrap();
    assert_eq!(b.blob_ids, vec![0..50, 50..70]);
    let p = &b.system.particles;
    assert!((0..p.len()).all(|i| (p.radius[i] == 0.0006) == (p.id[i] >= 50)));
}

#[test]
fn a_built_scene_runs_on_its_own_engine() {
    let mut s = small();
    s.blobs[0].count = 10;
    s.stop.time_cap = 0.05;
    for engine in EngineKind::ALL {
        s.engine = engine;
        let b = s.build().unwrap();
        let (out, summary) = b.run().unwrap();
        assert_eq!(summary.engine, engine.key());
        assert_eq!(summary.released, 10);
        let event = matches!(out, crate::percolation::Outcome::Event(_));
        assert_eq!(event, engine == EngineKind::Event);
        assert!(out.sim_time() > 0.0 && out.work() > 0);
        assert_eq!(b.h_init(), b.config.observers.passage_z);
    }
}

#[test]
fn tracer_mode_on_the_event_engine_is_refused_not_ignored() {
    let mut s = small();
    s.engine = EngineKind::Event;
    s.effects.friction = false;
    assert!(s.build().is_ok(), "the event twin of the scene builds");
    s.effects.particle_contacts = false;
    let e = s.build().unwrap_err();
    assert!(matches!(e, SceneError::Conflict { .. }), "{e}");
    assert!(e.to_string().contains("effects.particle_contacts"), "{e}");
    s.engine = EngineKind::Soft;
    assert!(s.build().is_ok(), "tracer mode is the soft engine's");
}
