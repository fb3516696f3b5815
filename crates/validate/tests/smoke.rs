//! The smoke campaign (CI): every registered figure plans, runs and judges on tiny scenes; the
//! registry covers every numerical figure of the thesis; no scene of any figure fails to
//! build; the run store resumes without re-running; results do not depend on the workers.

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use tamis_validate::figures::THESIS_FIGURES;
use tamis_validate::{Campaign, Mode, Results, Size, Store, Verdict, evaluate};

fn counting(store: Option<Store>, jobs: usize, n: Arc<AtomicUsize>) -> Campaign {
    Campaign {
        store,
        jobs,
        commit: "smoke".into(),
        on_run: Some(Box::new(move |_| {
            n.fetch_add(1, Ordering::Relaxed);
        })),
        reuse_commit: Some("smoke".into()),
        store_only: false,
    }
}

#[test]
fn the_registry_covers_every_numerical_figure_once() {
    let all = tamis_validate::all();
    let missing: Vec<&str> = THESIS_FIGURES
        .iter()
        .copied()
        .filter(|id| !all.iter().any(|f| f.id == *id))
        .collect();
    assert!(missing.is_empty(), "not registered: {missing:?}");
    let mut ids: Vec<&str> = all.iter().map(|f| f.id).collect();
    ids.sort();
    let n = ids.len();
    ids.dedup();
    assert_eq!(ids.len(), n, "a figure id is registered twice");
    for f in &all {
        assert!(
            !f.claim.is_empty() && !f.source.is_empty() && !f.criteria.is_empty(),
            "{}",
            f.id
        );
        assert!(
            f.source.contains("l. "),
            "Fig {}: cite the thesis line ({})",
            f.id,
            f.source
        );
    }
}

#[test]
fn every_figure_runs_and_judges_in_smoke_mode() {
    let dir = std::env::temp_dir().join(format!("tamis-validate-smoke-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let store = Store::open(&dir).expect("temp store");
    let figs = tamis_validate::all();
    let mode = Mode::of(Size::Smoke);
    let ran = Arc::new(AtomicUsize::new(0));
    let mut results = Results::default();
    let judged = evaluate(
        &figs,
        &mode,
        &counting(Some(store.clone()), 2, ran.clone()),
        &mut results,
    )
    .expect("store writes");
    assert_eq!(judged.len(), figs.len());
    let broken: Vec<String> = results
        .records()
        .filter_map(|r| {
            r.error
                .as_ref()
                .filter(|e| e.starts_with("scene:"))
                .cloned()
        })
        .collect();
    assert!(broken.is_empty(), "scenes that do not build: {broken:?}");
    for f in &judged {
        assert_ne!(
            f.verdict,
            Verdict::NotAttempted,
            "Fig {} not attempted in smoke: {:?}",
            f.id,
            f.not_attempted
        );
        assert!(!f.judgement.checks.is_empty(), "Fig {} has no check", f.id);
        for c in &f.judgement.checks {
            assert!(
                !c.outcome.measured.is_empty(),
                "Fig {}: a check measured nothing",
                f.id
            );
        }
    }
    let executed = ran.load(Ordering::Relaxed);
    assert!(
        executed > 0 && executed == results.len(),
        "{executed} runs, {} results",
        results.len()
    );

    // Resume: the same campaign again runs nothing and judges the same.
    let again = Arc::new(AtomicUsize::new(0));
    let mut r2 = Results::default();
    let judged2 = evaluate(
        &figs,
        &mode,
        &counting(Some(store), 1, again.clone()),
        &mut r2,
    )
    .expect("store");
    assert_eq!(
        again.load(Ordering::Relaxed),
        0,
        "a resumed campaign re-ran runs"
    );
    for (a, b) in judged.iter().zip(&judged2) {
        assert_eq!(a.judgement.checks, b.judgement.checks, "Fig {}", a.id);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn results_do_not_depend_on_the_number_of_workers() {
    let figs: Vec<_> = tamis_validate::all()
        .into_iter()
        .filter(|f| ["4.14", "4.12"].contains(&f.id))
        .collect();
    assert!(!figs.is_empty());
    let mode = Mode::of(Size::Smoke);
    let run = |jobs| {
        let mut r = Results::default();
        let n = Arc::new(AtomicUsize::new(0));
        evaluate(&figs, &mode, &counting(None, jobs, n), &mut r).expect("in memory")
    };
    let (a, b) = (run(1), run(2));
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.judgement.checks, y.judgement.checks, "Fig {}", x.id);
    }
}
