//! The whole peers' scene: tamis's and LIGGGHTS's floor-arrival ensembles kept in
//! `docs/peers/scene/` (`cargo xtask peers --physics --only scene` regenerates them) agree
//! within each code's chaotic scatter.

use std::path::PathBuf;

use tamis::peers::scene::{self, Arrivals};

fn read(code: &str, name: &str) -> Option<Arrivals> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("docs/peers/scene")
        .join(format!("{code}_{name}.csv"));
    std::fs::read_to_string(p)
        .ok()
        .map(|t| Arrivals::from_csv(&t).unwrap())
}

/// The frictional ensembles, cut at their common horizon.
fn frictional() -> (Vec<Arrivals>, Vec<Arrivals>) {
    let names: Vec<&str> = scene::VARIANTS
        .iter()
        .filter(|v| v.friction)
        .map(|v| v.name)
        .collect();
    let t: Vec<Arrivals> = names.iter().filter_map(|n| read("tamis", n)).collect();
    let l: Vec<Arrivals> = names.iter().filter_map(|n| read("liggghts", n)).collect();
    assert_eq!((t.len(), l.len()), (5, 5), "five runs per code");
    let h = t
        .iter()
        .chain(&l)
        .filter(|a| a.not_arrived > 0)
        .map(|a| a.end_time)
        .fold(f64::INFINITY, f64::min);
    let cut = |v: Vec<Arrivals>| v.into_iter().map(|a| a.until(h)).collect::<Vec<_>>();
    (cut(t), cut(l))
}

#[test]
fn tamis_and_liggghts_agree_within_their_own_scatter() {
    let (t, l) = frictional();
    for a in t.iter().chain(&l) {
        // Most spheres arrive in every run: the comparison rests on the whole distribution.
        assert!(a.times.len() >= 950, "{} arrivals", a.times.len());
    }
    let c = scene::Comparison::new(&t, &l);
    let (cross, within, dmean) = (c.cross_mean(), c.within_max(), c.relative_mean_difference());
    assert!(
        within > 0.0,
        "members differ: the ensembles carry chaotic scatter"
    );
    assert!(
        cross <= within,
        "cross-code KS {cross} beyond the scatter {within}"
    );
    assert!(dmean.abs() < 0.02, "means differ by {dmean}");
    assert_eq!(c.verdict(), scene::Verdict::Agree);
    // Two members per code are too few to call it.
    assert_eq!(
        scene::Comparison::new(&t[..2], &l[..2]).verdict(),
        scene::Verdict::Inconclusive
    );
}

#[test]
fn arrivals_three_percent_later_are_told_apart() {
    let (t, l) = frictional();
    let late: Vec<Arrivals> = l
        .iter()
        .map(|a| Arrivals {
            times: a.times.iter().map(|&(id, s)| (id, 1.03 * s)).collect(),
            ..a.clone()
        })
        .collect();
    let c = scene::Comparison::new(&t, &late);
    let (cross, within, dmean) = (c.cross_mean(), c.within_max(), c.relative_mean_difference());
    assert!(
        cross > within,
        "a 3 % shift leaves the scatter: {cross} against {within} ({dmean})"
    );
    assert_eq!(c.verdict(), scene::Verdict::Disagree);
}
