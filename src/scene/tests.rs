//! Unit tests of the scene schema and its resolution.

use super::*;

fn small() -> Scene {
    let mut s = Scene::thesis_default();
    s.bed = BedSpec::Powell {
        diameter: 0.016,
        height_over_d: 3.0,
        lateral_over_d: 5.0,
        dispersion: 0.05,
        seed: 1,
    };
    s.blobs[0].count = 50;
    s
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
    assert!(matches!(e, SceneError::Toml(_)), "{e}");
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
