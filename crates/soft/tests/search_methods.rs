//! Every neighbour-search method of the registry, inside the engine, behaves as documented: the
//! engine applies the search's own rebuild rule (`RebuildPolicy`); exact methods and strict
//! Verlet lists follow the brute-force trajectory, the fastest-particle rule re-files less
//! often and, as documented, may miss contacts.

use tamis_broadphase::{Method, RebuildPolicy};
use tamis_core::DVec3;
use tamis_integrate::{HalfStep, VelocityVerlet};
use tamis_soft::{Engine, RunStats, SoftConfig};

mod common;
use common::{Lattice, R, friction_laws, lattice_scene};

const STEPS: u64 = 12_000;
/// Steps before any contact can have been missed: the rebuild rules are compared here.
const EARLY: u64 = 2_000;
const SKIN: f64 = 0.25 * 2.0 * R;

struct Run {
    policy: RebuildPolicy,
    stats: RunStats,
    /// Re-filings in the first [`EARLY`] steps.
    early_rebuilds: u64,
    /// (id, position), sorted by id.
    state: Vec<(u32, DVec3)>,
    exits: Vec<u32>,
}

fn run(method: Method) -> Run {
    let lat = Lattice {
        spacing_over_r: 2.2,
        clearance: 0.1e-3,
        velocity: |k| DVec3::new(0.02 * (k % 5) as f64, -0.01 * (k % 3) as f64, -1.0),
        spin: |_| DVec3::ZERO,
    };
    let mut cfg = SoftConfig::new(1.5e-7, SKIN);
    cfg.observers.sample_interval = f64::INFINITY;
    let mut e: Engine<_, _, _, true> = Engine::new(
        lattice_scene(60, true, &lat),
        friction_laws(),
        VelocityVerlet::<HalfStep, true>::new(),
        method,
        cfg,
    )
    .unwrap();
    e.run_steps(EARLY).unwrap();
    let early_rebuilds = e.stats().rebuilds;
    e.run_steps(STEPS - EARLY).unwrap();
    let mut state: Vec<(u32, DVec3)> = e
        .ids()
        .iter()
        .copied()
        .zip(e.positions().iter().copied())
        .collect();
    state.sort_by_key(|s| s.0);
    Run {
        policy: e.rebuild_policy(),
        stats: *e.stats(),
        early_rebuilds,
        state,
        exits: e.observations().exits.iter().map(|x| x.id).collect(),
    }
}

#[test]
fn every_search_method_follows_the_brute_force_trajectory_under_its_own_rebuild_rule() {
    let oracle = run(Method::BruteForce);
    assert_eq!(oracle.policy, RebuildPolicy::EveryStep);
    // The scene exercises the lists: many touching contacts of both classes.
    assert!(
        oracle.stats.pg_contacts > 2_000 && oracle.stats.pp_contacts > 2_000,
        "{:?}",
        oracle.stats
    );
    let mut rebuilds = std::collections::HashMap::new();
    for &m in Method::ALL {
        let r = run(m);
        rebuilds.insert(m.key(), r.early_rebuilds);
        match r.policy {
            RebuildPolicy::EveryStep => {
                assert!(m.is_exact(), "{}", m.key());
                assert_eq!(
                    r.stats.rebuilds,
                    STEPS,
                    "{}: one re-filing per step",
                    m.key()
                );
            }
            RebuildPolicy::Displacement { threshold } => {
                assert!(!m.is_exact(), "{}", m.key());
                let expected = if m.key().ends_with("fastest") {
                    R + 0.5 * SKIN
                } else {
                    0.5 * SKIN
                };
                assert_eq!(threshold, expected, "{}", m.key());
                assert!(r.stats.rebuilds < STEPS / 100, "{}: {:?}", m.key(), r.stats);
            }
        }
        let worst = r
            .state
            .iter()
            .zip(&oracle.state)
            .map(|(a, b)| (a.1 - b.1).length())
            .fold(0.0, f64::max);
        if m.key().ends_with("fastest") {
            // Not guaranteed (docs/broadphase.md): on this scene the looser rule lets pairs
            // approach unlisted, contacts are missed and the run departs from brute force —
            // proof that the engine applies the search's rule, not a rule of its own.
            assert!(worst > 1e-6, "{}: departs by only {worst:e} m", m.key());
            continue;
        }
        assert_eq!(r.exits, oracle.exits, "{}", m.key());
        let ids = |s: &[(u32, DVec3)]| s.iter().map(|x| x.0).collect::<Vec<_>>();
        assert_eq!(ids(&r.state), ids(&oracle.state), "{}", m.key());
        // The same pairs touch at every step; only the summation order of the forces can
        // differ (the particles are re-sorted on another schedule), which leaves round-off.
        assert!(worst < 1e-9, "{}: positions differ by {worst:e} m", m.key());
        assert_eq!(
            (r.stats.pg_contacts, r.stats.pp_contacts),
            (oracle.stats.pg_contacts, oracle.stats.pp_contacts),
            "{}",
            m.key()
        );
    }
    // The fastest-particle rule is looser than the strict one, so it re-files less often (over
    // the first steps, before missed contacts change the run); an engine that applied one
    // threshold to every Verlet list would re-file both alike.
    for (fastest, strict) in [
        ("verlet-fastest", "verlet-strict"),
        ("cell-verlet-fastest", "cell-verlet-strict"),
    ] {
        assert!(
            rebuilds[fastest] < rebuilds[strict],
            "{fastest} {} vs {strict} {}",
            rebuilds[fastest],
            rebuilds[strict]
        );
    }
}
