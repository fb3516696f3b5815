//! The criteria can fail: a figure's plan runs twice on the same seeds, once as
//! planned and once with a deliberately wrong physics mapped over every run's scene, and both
//! are judged by the figure's own judge. The planned runs do not disagree; the wrong ones do.
//! So these figures' agreements are not foregone: their criteria fail on runs of the kind the
//! campaign makes when the physics behind them is wrong.
//!
//! - Figs 4.18 and 4.20 (ED, ⟨t⟩ rises with e_pg, at every D/d for 4.20): the restitution read
//!   as the fraction of the normal velocity lost, e_pg → 1 − e_pg. ⟨t⟩ then falls over the
//!   plotted e_pg, at every D/d.
//! - Fig 4.10 (MD, ⟨t_init⟩ flat in e_pp): the swept e_pp applied to the particle–grain pairs
//!   (e_pg = the swept value, e_pp = 0.99). ⟨t_init⟩ then rises well outside the 10 % band.
//!
//! The swept e_pg applied to the particle–particle pairs is not used on 4.18 and 4.20, because
//! those figures cannot catch it at smoke size: e_pp itself raises ⟨t⟩ (4.22: V falls with
//! e_pp). On 48 seeds 4.18 measures +5.1 ± 5.0 %, above its 3 % threshold, so the verdict is
//! inconclusive, not a disagreement. The swept e_pp applied to the particle–grain pairs is not
//! used on 4.22 either: V falls with e_pg too. Runs are deterministic by seed, so every verdict
//! below is fixed.

use std::time::Instant;

use tamis::scene::Scene;
use tamis_validate::registry::judge_one;
use tamis_validate::{
    Campaign, FigureResult, FigureSpec, Mode, Plan, Results, Size, Verdict, figure,
};

/// Smoke-size scenes with `seeds` seeds from `base_seed`, no growth.
fn smoke(seeds: usize, base_seed: u64) -> Mode {
    Mode {
        size: Size::Smoke,
        seeds,
        max_seeds: seeds,
        base_seed,
    }
}

/// `plan` with `wrong` applied to every run's scene (seeds and probes unchanged).
fn mapped(plan: &Plan, wrong: fn(&mut Scene)) -> Plan {
    let mut p = plan.clone();
    for r in p.points.iter_mut().flat_map(|pt| pt.runs.iter_mut()) {
        wrong(&mut r.scene);
    }
    p
}

/// Runs `plan` in memory on 2 workers (runs already in `results` are not run again) and
/// judges it with `f`'s judge, printing the verdict and what every check measured.
fn run_and_judge(
    f: &FigureSpec,
    mode: &Mode,
    plan: &Plan,
    what: &str,
    results: &mut Results,
) -> FigureResult {
    let t = Instant::now();
    let specs: Vec<_> = plan.runs().cloned().collect();
    Campaign::in_memory(2)
        .run(&specs, results)
        .expect("in memory");
    let r = judge_one(f, mode, plan, results);
    eprintln!(
        "Fig {} {what}: {} ({} runs, {} failed; engine time of its runs {:.1} s, wall {:.1} s)",
        f.id,
        r.verdict,
        r.runs,
        r.failed_runs,
        r.run_wall_s,
        t.elapsed().as_secs_f64()
    );
    for c in &r.judgement.checks {
        eprintln!(
            "  [{} {:?}] {}",
            c.outcome.verdict, c.weight, c.outcome.measured
        );
    }
    r
}

/// Figure `id` at `mode`: as planned it is `right` (or at least not a disagreement when
/// `right` is `None`); with `wrong` mapped over its scenes it disagrees. `changed` names the
/// runs the map must have changed (the others must be untouched). Runs already in `results`
/// (another figure's) are reused.
fn right_then_wrong(
    id: &str,
    mode: Mode,
    right: Option<Verdict>,
    wrong: fn(&mut Scene),
    changed: fn(&Scene) -> bool,
    results: &mut Results,
) {
    let f = figure(id).expect("registered");
    let plan = (f.plan)(&mode);
    assert!(
        plan.not_attempted.is_none(),
        "Fig {id}: {:?}",
        plan.not_attempted
    );
    let bad = mapped(&plan, wrong);

    // The wrong plan is the same runs on the same seeds with another physics: each run the
    // map changes is another run (another key), and at least two runs in three change.
    let mut n_changed = 0;
    for (a, b) in plan.runs().zip(bad.runs()) {
        assert_eq!(a.scene.blobs[0].seed, b.scene.blobs[0].seed);
        assert_eq!(a.scene.bed, b.scene.bed);
        let expect = changed(&a.scene);
        assert_eq!(a.key() != b.key(), expect, "Fig {id}: {}", a.key());
        assert_eq!(a.scene != b.scene, expect);
        n_changed += usize::from(expect);
    }
    let runs = plan.runs().count();
    assert!(
        n_changed * 3 >= runs * 2,
        "Fig {id}: the wrong physics changes only {n_changed} of {runs} runs"
    );

    let good = run_and_judge(f, &mode, &plan, "as planned", results);
    match right {
        Some(v) => assert_eq!(good.verdict, v, "Fig {id} as planned"),
        None => assert_ne!(good.verdict, Verdict::Disagrees, "Fig {id} as planned"),
    }
    let wrong_r = run_and_judge(f, &mode, &bad, "with the wrong physics", results);
    assert_eq!(good.runs, wrong_r.runs);
    assert_eq!(
        wrong_r.verdict,
        Verdict::Disagrees,
        "Fig {id}: the wrong physics was not caught"
    );
}

/// e_pg read as the fraction of the normal velocity lost: e_pg → 1 − e_pg.
fn restitution_as_loss(s: &mut Scene) {
    s.contact.e_pg = 1.0 - s.contact.e_pg;
}

/// The swept e_pp applied to the particle–grain pairs; particle–particle at the thesis's 0.99.
fn e_pp_on_particle_grain(s: &mut Scene) {
    s.contact.e_pg = s.contact.e_pp;
    s.contact.e_pp = 0.99;
}

#[test]
fn figs_4_18_and_4_20_disagree_when_restitution_is_read_as_loss() {
    // 4.20's D/d 10 curve is 4.18's runs (one Results, run once). Every run changes but those
    // at e_pg = 0.5, where 1 − e = e.
    let mut results = Results::default();
    for id in ["4.18", "4.20"] {
        right_then_wrong(
            id,
            smoke(6, 1),
            Some(Verdict::Agrees),
            restitution_as_loss,
            |s| (s.contact.e_pg - 0.5).abs() > 1e-12,
            &mut results,
        );
    }
}

#[test]
fn fig_4_10_disagrees_when_e_pp_acts_on_particle_grain_pairs() {
    // Seeds 6–9: at seeds 2 and 5 one particle of some point never crosses H_init, and the
    // ≥ 99 % rule of ⟨t_init⟩ then fails the point, leaving the figure inconclusive. Smoke
    // MD's scatter (the change over the sweep is +9 ± 21 % on 4 seeds) cannot show flatness
    // within 10 %, so the planned runs are inconclusive, not agreeing.
    right_then_wrong(
        "4.10",
        smoke(4, 6),
        None,
        e_pp_on_particle_grain,
        |_| true,
        &mut Results::default(),
    );
}
