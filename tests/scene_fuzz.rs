//! The scene reader on arbitrary and mutated input: `Scene::load` and `build` return, never
//! panic or hang. Every build runs on a tiny bed with small limits set by overrides (which win
//! over the file), so a mutation asking for 10¹² particles or a giant bed is refused by a
//! bound, not attempted.

use proptest::prelude::*;
use tamis::scene::{Scene, SceneFile};

/// The bounds and the tiny bed every mutated scene is built with.
fn overrides() -> Vec<String> {
    [
        "limits.max_particles=200",
        "limits.max_bed_spheres=200",
        "stop.time_cap=0.01",
    ]
    .map(String::from)
    .to_vec()
}

fn base() -> String {
    Scene::small(2.0, 5.0, 10).to_toml_resolved().unwrap()
}

fn exercise(bytes: &[u8]) {
    let text = String::from_utf8_lossy(bytes);
    if let Ok(f) = SceneFile::parse(&text, "fuzz.toml", &overrides()) {
        // A data-file bed would read the disk: the mutations aim at the parser and the checks.
        if matches!(f.scene.bed, tamis::scene::BedSpec::File { .. }) {
            return;
        }
        // Blob placement is bounded by the particle limit, the bed by its estimate; a
        // huge gap or box height only moves the blob, it does not add work.
        let _ = f.build().map(|b| b.warnings.len());
    }
}

#[test]
fn the_base_scene_builds_and_every_line_edit_is_handled() {
    let b = base();
    SceneFile::parse(&b, "base", &overrides())
        .unwrap()
        .build()
        .unwrap();
    let lines: Vec<&str> = b.lines().collect();
    for k in 0..lines.len() {
        let mut del = lines.clone();
        del.remove(k);
        exercise(del.join("\n").as_bytes());
        let mut dup = lines.clone();
        dup.insert(k, lines[k]);
        exercise(dup.join("\n").as_bytes());
    }
}

#[test]
fn every_truncation_parses_or_fails_cleanly() {
    let b = base();
    // Parsing only (a build per cut point would be slow and adds nothing over the line edits).
    for cut in (0..=b.len()).filter(|&c| b.is_char_boundary(c)) {
        let _ = SceneFile::parse(&b[..cut], "cut.toml", &overrides());
    }
}

#[test]
fn huge_requests_are_refused_by_a_bound() {
    for bad in [
        "blobs[0].count=1000000000000",
        "bed.height_over_d=1e12",
        "bed.lateral_over_d=1e9",
        "blobs[0].count=9223372036854775807",
    ] {
        let mut o = overrides();
        o.push(bad.into());
        let t = std::time::Instant::now();
        let e = SceneFile::parse(&base(), "s", &o)
            .unwrap()
            .build()
            .unwrap_err()
            .to_string();
        assert!(e.contains("limits."), "{bad}: {e}");
        assert!(t.elapsed().as_secs_f64() < 1.0);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 150, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..300)) {
        exercise(&bytes);
    }

    #[test]
    fn byte_flips(edits in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..5)) {
        let mut b = base().into_bytes();
        for (i, v) in edits {
            let i = i.index(b.len());
            b[i] = v;
        }
        exercise(&b);
    }

    #[test]
    fn values_replaced(k in any::<prop::sample::Index>(), v in prop_oneof![
        Just("nan"), Just("-inf"), Just("1e308"), Just("-1"), Just("0"), Just("\"x\""), Just("[]"), Just("{}"),
        Just("9223372036854775807"), Just("true"), Just("1e-300"),
    ]) {
        let b = base();
        let lines: Vec<&str> = b.lines().collect();
        let assignments: Vec<usize> = (0..lines.len()).filter(|&i| lines[i].contains(" = ") && !lines[i].starts_with('#')).collect();
        let i = assignments[k.index(assignments.len())];
        let key = lines[i].split(" = ").next().unwrap();
        let mut l: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
        l[i] = format!("{key} = {v}");
        exercise(l.join("\n").as_bytes());
    }
}
