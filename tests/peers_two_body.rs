//! The soft engine against LIGGGHTS 3.8 on the two-body cases of `tamis::peers::two_body`,
//! from the LIGGGHTS results kept in `docs/peers/two_body/liggghts.json` (regenerate them with
//! `cargo xtask peers --physics --only two-body`, which needs `apt-get install liggghts`).

use std::collections::BTreeMap;
use std::path::PathBuf;

use tamis::contact::Conventions;
use tamis::peers::two_body::{self, Deviation, Outcome};

fn dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("docs/peers/two_body")
}

fn liggghts() -> BTreeMap<String, Outcome> {
    #[derive(serde::Deserialize)]
    struct Results {
        outcomes: BTreeMap<String, Outcome>,
    }
    let text = std::fs::read_to_string(dir().join("liggghts.json")).unwrap();
    serde_json::from_str::<Results>(&text).unwrap().outcomes
}

#[test]
fn the_committed_decks_are_the_ones_the_cases_write() {
    for c in two_body::cases() {
        let (deck, data) = c.liggghts_deck().unwrap();
        let read = |ext: &str| std::fs::read_to_string(dir().join(format!("{}.{ext}", c.name)));
        assert_eq!(read("in").unwrap(), deck, "{}.in is stale", c.name);
        assert_eq!(read("data").unwrap(), data, "{}.data is stale", c.name);
    }
}

#[test]
fn with_liggghts_conventions_every_case_agrees_with_liggghts_to_1e_6() {
    let peer = liggghts();
    let cases = two_body::cases();
    assert!(cases.len() >= 15);
    for c in &cases {
        let p = &peer[&c.name];
        // Something happened: the bodies touched, and for the run-in cases they separated.
        assert!(p.contact_steps > 0, "{}: no contact in LIGGGHTS", c.name);
        let t = two_body::run_tamis(c, Conventions::LIGGGHTS).unwrap();
        let d = Deviation::between(c, &t, p);
        assert_eq!(d.contact_steps, 0, "{}: {d:?}", c.name);
        assert!(d.worst() < 1e-6, "{}: {d:?}", c.name);
    }
}

#[test]
fn the_thesis_conventions_differ_only_where_friction_turns_a_contact() {
    let peer = liggghts();
    let mut differing = Vec::new();
    for c in &two_body::cases() {
        let t = two_body::run_tamis(c, Conventions::THESIS).unwrap();
        let d = Deviation::between(c, &t, &peer[&c.name]);
        // The normal force and its damping are the same in both codes whatever the
        // conventions: contact durations never move.
        assert_eq!(d.contact_steps, 0, "{}: {d:?}", c.name);
        let head_on = c.name.contains("head_on") || c.name.contains("frictionless");
        if head_on || c.name.contains("preloaded") {
            assert!(d.worst() < 1e-6, "{}: {d:?}", c.name);
        } else if d.worst() > 1e-6 {
            differing.push(c.name.clone());
        }
    }
    // The lever arm (R against R − δ/2) and the spring rotation move every frictional impact,
    // oblique or spinning, by more than the agreement bound: this check can fail. (Resting and
    // rolling contacts under gravity alone overlap by m g / k_n ≈ 1e-9 m, so R − δ/2 differs
    // from R by 5e-7 of R only.)
    for name in [
        "pp_oblique_stick",
        "pp_oblique_slide",
        "pg_oblique_stick",
        "pg_oblique_slide",
        "pg_spin",
        "pp_spin",
    ] {
        assert!(
            differing.iter().any(|d| d == name),
            "{name} in {differing:?}"
        );
    }
}

#[test]
fn a_wrong_peer_result_is_caught() {
    let peer = liggghts();
    let c = &two_body::cases()[0];
    let mut wrong = peer[&c.name];
    // pp_head_on_0.1: body 2 leaves at nearly the impact speed.
    wrong.vel[1].x *= 1.0 + 1e-5;
    let t = two_body::run_tamis(c, Conventions::LIGGGHTS).unwrap();
    assert!(Deviation::between(c, &t, &wrong).worst() > 1e-6);
}
