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

/// (mean cross-code KS, largest within-code KS, relative difference of the means).
fn compare(t: &[Arrivals], l: &[Arrivals]) -> (f64, f64, f64) {
    let x = scene::pairwise_ks(t, Some(l));
    let within = scene::pairwise_ks(t, None)
        .into_iter()
        .chain(scene::pairwise_ks(l, None))
        .fold(0.0, f64::max);
    let (mt, _) = scene::ensemble_mean(t).unwrap();
    let (ml, _) = scene::ensemble_mean(l).unwrap();
    (
        x.iter().sum::<f64>() / x.len() as f64,
        within,
        (mt - ml) / ml,
    )
}

#[test]
fn tamis_and_liggghts_agree_within_their_own_scatter() {
    let (t, l) = frictional();
    for a in t.iter().chain(&l) {
        // Most spheres arrive in every run: the comparison rests on the whole distribution.
        assert!(a.times.len() >= 950, "{} arrivals", a.times.len());
    }
    let (cross, within, dmean) = compare(&t, &l);
    assert!(
        within > 0.0,
        "members differ: the ensembles carry chaotic scatter"
    );
    assert!(
        cross <= within,
        "cross-code KS {cross} beyond the scatter {within}"
    );
    assert!(dmean.abs() < 0.02, "means differ by {dmean}");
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
    let (cross, within, dmean) = compare(&t, &late);
    assert!(
        cross > within || dmean.abs() >= 0.02,
        "{cross} {within} {dmean}"
    );
    assert!(
        cross > within,
        "a 3 % shift leaves the scatter: {cross} against {within}"
    );
}
