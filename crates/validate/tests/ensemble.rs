//! Design note E5 of multi-rate stepping, on a small soft-sphere scene: replicas perturbed by
//! 10⁻¹² d measure the scene's chaotic scatter; multi-rate stepping stays inside it in exit
//! times, ⟨t⟩, D_⊥ and D_∥, and the same comparison does see a change of the physics (gravity
//! 30 % stronger), so it is not blind. `cargo xtask multirate --ensemble` runs it on the
//! default scene.

use tamis::soft::Stepping;
use tamis_validate::campaign::execute;
use tamis_validate::ensemble::{self, Comparison};
use tamis_validate::scenes::Percolation;
use tamis_validate::{RunRecord, RunSpec};

const REPLICAS: usize = 5;

fn scene() -> tamis::scene::Scene {
    Percolation {
        h_over_d: 3.0,
        lateral_over_d: 6.0,
        time_cap: 4.0,
        ..Percolation::md(40, 3)
    }
    .scene()
}

/// Runs the specs two at a time, in order.
fn run(specs: Vec<RunSpec>) -> Vec<RunRecord> {
    let mut out: Vec<Option<RunRecord>> = vec![None; specs.len()];
    std::thread::scope(|s| {
        let (even, odd): (Vec<_>, Vec<_>) = specs.iter().enumerate().partition(|(i, _)| i % 2 == 0);
        let h = s.spawn(move || {
            odd.into_iter()
                .map(|(i, sp)| (i, execute(sp, "test")))
                .collect::<Vec<_>>()
        });
        for (i, sp) in even {
            out[i] = Some(execute(sp, "test"));
        }
        for (i, r) in h.join().expect("worker") {
            out[i] = Some(r);
        }
    });
    out.into_iter().map(|r| r.expect("ran")).collect()
}

fn ensemble_of(stepping: Stepping, gravity_factor: f64) -> Vec<RunRecord> {
    let mut s = scene();
    s.stepping = stepping;
    s.gravity *= gravity_factor;
    let runs = run(ensemble::replicas(&s, REPLICAS).expect("replicas"));
    for r in &runs {
        assert!(r.error.is_none(), "{:?}", r.error);
        assert_eq!(r.still_inside, 0, "a run ended with particles inside");
    }
    runs
}

fn describe(c: &Comparison) -> String {
    let mut s = format!(
        "KS within {:.3}, across {:.3}, p {:.4};",
        c.ks.within_a, c.ks.across, c.ks.p
    );
    for t in &c.scalars {
        s += &format!(
            " {}: {:?} p {:?} (missing {});",
            t.name,
            t.difference,
            t.p,
            t.missing.len()
        );
    }
    s
}

#[test]
fn multirate_stays_inside_the_chaotic_scatter_and_a_wrong_gravity_does_not() {
    let plain = ensemble_of(Stepping::Plain, 1.0);
    // The replicas did decorrelate: otherwise there is no scatter to be inside of.
    let t: Vec<f64> = plain.iter().map(|r| r.obs.exits[0].time).collect();
    let ks = ensemble::compare(&plain, &plain).ks;
    assert!(ks.within_a > 0.0, "the perturbed replicas are identical");
    assert!(
        t.iter().any(|x| *x != t[0]) || ks.within_a > 0.05,
        "the perturbation changed nothing: {t:?}"
    );

    let multirate = ensemble_of(Stepping::Multirate, 1.0);
    let c = ensemble::compare(&plain, &multirate);
    eprintln!("multi-rate against plain: {}", describe(&c));
    assert!(
        c.scalars[0].p.is_some(),
        "⟨t⟩ was not tested: {}",
        describe(&c)
    );
    assert_ne!(
        c.differs(),
        Some(true),
        "multi-rate differs from plain stepping: {}",
        describe(&c)
    );
    assert!(
        multirate[0].scene_toml.contains("multirate"),
        "the scene did not ask for multi-rate stepping"
    );

    let wrong = ensemble_of(Stepping::Plain, 1.3);
    let c = ensemble::compare(&plain, &wrong);
    eprintln!("gravity × 1.3 against plain: {}", describe(&c));
    assert_eq!(
        c.differs(),
        Some(true),
        "a 30 % stronger gravity went unseen: {}",
        describe(&c)
    );
}
