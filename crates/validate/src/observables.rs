//! Observables of stored runs, and their mean over seeds with an error bar.
//!
//! Seeds are independent replicas (a new bed and blob each), so a point's error bar is the
//! seed-to-seed standard error sd/√k, or the runs' own (particle-level) errors combined when
//! those are larger; with a single seed, the run's own error ×1.5 (a particle bootstrap
//! underestimates the replica scatter).

use tamis_analysis::Estimate;

use crate::campaign::{Results, RunRecord};
use crate::criteria::Point;
use crate::registry::PlanPoint;

/// Mean of per-seed estimates: value = mean; error = max(√(Σ seᵢ²)/k, sd/√k), ×1.5 when
/// k = 1. `None` if `v` is empty.
pub fn combine(v: &[Estimate]) -> Option<Estimate> {
    if v.is_empty() {
        return None;
    }
    let k = v.len() as f64;
    let mean = v.iter().map(|e| e.value).sum::<f64>() / k;
    let within = v.iter().map(|e| e.std_error.powi(2)).sum::<f64>().sqrt() / k;
    if v.len() == 1 {
        return Some(Estimate::new(mean, 1.5 * within));
    }
    let between =
        (v.iter().map(|e| (e.value - mean).powi(2)).sum::<f64>() / (k - 1.0)).sqrt() / k.sqrt();
    Some(Estimate::new(mean, within.max(between)))
}

/// A point of a series: the observable `f` of each of the point's runs, combined over seeds.
/// Any failed run, or any run where `f` has no value (with its reason), makes the point a
/// failure: a point never rests on a subset of its seeds.
pub fn point(
    p: &PlanPoint,
    results: &Results,
    f: impl Fn(&RunRecord) -> Result<Estimate, String>,
) -> Point {
    let mut v = Vec::new();
    for (k, spec) in p.runs.iter().enumerate() {
        match results.get(spec).and_then(&f) {
            Ok(e) if e.value.is_finite() => v.push(e),
            Ok(_) => return Point::failed(p.x, format!("seed {k}: not finite")),
            Err(e) => return Point::failed(p.x, format!("seed {k}: {e}")),
        }
    }
    match combine(&v) {
        Some(e) => Point::ok(p.x, e),
        None => Point::failed(p.x, "no runs"),
    }
}

fn need<T>(v: Option<T>, what: &str, r: &RunRecord) -> Result<T, String> {
    v.ok_or_else(|| {
        r.summary
            .notes
            .iter()
            .find(|n| n.to_lowercase().contains(&what.to_lowercase()))
            .cloned()
            .unwrap_or_else(|| format!("{what}: not estimated"))
    })
}

/// ⟨t⟩: mean net transit time t_exit − t_init (§4.2.2), s.
pub fn mean_transit(r: &RunRecord) -> Result<Estimate, String> {
    need(r.summary.net_transit.map(|s| s.mean), "net transit", r)
}

/// Mean transit time from release, s.
pub fn mean_exit_time(r: &RunRecord) -> Result<Estimate, String> {
    need(r.summary.transit.map(|s| s.mean), "transit", r)
}

/// V_stat: stationary velocity of the mean altitude (§4.2.1), m/s (positive downwards).
pub fn v_stat(r: &RunRecord) -> Result<Estimate, String> {
    need(r.summary.stationary_velocity, "stationary velocity", r)
        .map(|v| Estimate::new(v.value.abs(), v.std_error))
}

/// D_⊥ from the planar ⟨ΔR²⟩ (4.5), m²/s.
pub fn d_perp(r: &RunRecord) -> Result<Estimate, String> {
    need(r.summary.d_perp, "dispersion", r)
}

/// D_∥ from ⟨Δz²⟩ (4.6), m²/s.
pub fn d_par(r: &RunRecord) -> Result<Estimate, String> {
    need(r.summary.d_par, "dispersion", r)
}

/// D*_∥ from the (1.28) fit of the exit curve, m²/s.
pub fn fit_d_par(r: &RunRecord) -> Result<Estimate, String> {
    need(r.summary.fit_d_par, "elution fit", r)
}

/// First-passage times t_init of the run's particles (release to H_init), s.
pub fn t_init_values(r: &RunRecord) -> Vec<f64> {
    let t0 = r.obs.samples.first().map_or(0.0, |s| s.time);
    r.obs.first_passage.iter().map(|p| p.time - t0).collect()
}

/// Where the particles that never crossed H_init are: "only X of N particles crossed H_init;
/// of the other K, k trapped a–b D below the bed top, m still inside" (and how many exited
/// without a recorded passage, if any). A figure that
/// cannot use a run says why, with this account (for instance grains held in friction wedges
/// above H_init, docs/thesis.md).
pub fn passage_account(r: &RunRecord) -> String {
    let crossed: std::collections::HashSet<u32> =
        r.obs.first_passage.iter().map(|p| p.id).collect();
    let n = r.obs.released;
    let others = n.saturating_sub(crossed.len());
    if others == 0 {
        return format!("all {n} particles crossed H_init");
    }
    let mut s = format!("only {} of {n} particles crossed H_init", crossed.len());
    let depths: Vec<f64> = r
        .obs
        .trapped
        .iter()
        .filter(|t| !crossed.contains(&t.id))
        .map(|t| (r.bed_top - t.position.z) / r.bed_diameter)
        .collect();
    let exited = r
        .obs
        .exits
        .iter()
        .filter(|e| !crossed.contains(&e.id))
        .count();
    let inside = others.saturating_sub(depths.len() + exited);
    s += &format!("; of the other {others}, {} trapped", depths.len());
    if !depths.is_empty() {
        let lo = depths.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = depths.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        s += &if depths.iter().all(|d| d.is_finite()) {
            format!(" {lo:.1}–{hi:.1} D below the bed top")
        } else {
            " (depth unknown: no bed top in the record)".to_string()
        };
    }
    if exited > 0 {
        s += &format!(", {exited} exited without a recorded passage");
    }
    s += &format!(", {inside} still inside");
    s
}

/// ⟨t_init⟩ with its standard error over particles, s; an error if fewer than 99 % of the
/// released particles crossed H_init, with the account of [`passage_account`].
pub fn mean_t_init(r: &RunRecord) -> Result<Estimate, String> {
    let v = t_init_values(r);
    if v.len() * 100 < r.obs.released * 99 {
        return Err(passage_account(r));
    }
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let sd = (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0).max(1.0)).sqrt();
    Ok(Estimate::new(m, sd / n.sqrt()))
}

/// Dimensionless velocity V* = V/√(2 g D) (JSTAT (1.42)).
pub fn v_star(v: Estimate, bed_d: f64) -> Estimate {
    let s = (2.0 * 9.81 * bed_d).sqrt();
    Estimate::new(v.value / s, v.std_error / s)
}

/// Dimensionless time t* = t/√(2D/g) (JSTAT).
pub fn t_star(t: Estimate, bed_d: f64) -> Estimate {
    let s = (2.0 * bed_d / 9.81).sqrt();
    Estimate::new(t.value / s, t.std_error / s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::campaign::RunKey;
    use crate::probe::ProbeData;
    use tamis_analysis::RunSummary;
    use tamis_core::{DVec3, ExitRecord, Observations, PassageRecord, TrappedRecord};

    /// A record of 10 particles: ids 0–6 crossed H_init and exited, 7–8 were trapped 1.0 D and
    /// 1.5 D below the bed top (z = 0.20 m, D = 0.016 m), 9 is still inside.
    fn record() -> RunRecord {
        let mut obs = Observations::new(10);
        for id in 0..7 {
            let time = 0.1 + 0.01 * id as f64;
            obs.first_passage.push(PassageRecord { id, time });
            obs.exits.push(ExitRecord {
                id,
                time: time + 0.5,
                x: 0.0,
                y: 0.0,
            });
        }
        for (id, depth) in [(7, 1.0), (8, 1.5)] {
            obs.trapped.push(TrappedRecord {
                id,
                position: DVec3::new(0.0, 0.0, 0.20 - depth * 0.016),
                since: 0.3,
            });
        }
        RunRecord {
            key: RunKey("k".into()),
            scene_toml: String::new(),
            commit: String::new(),
            engine: "soft".into(),
            error: None,
            wall_s: 0.0,
            work: 0,
            simulated_s: 2.0,
            still_inside: 1,
            stop: "TimeCap".into(),
            h_init: 0.20 - 2.0 * 0.016,
            bed_top: 0.20,
            bed_diameter: 0.016,
            particle_diameter: 0.0016,
            blob_ids: vec![(0, 10)],
            summary: RunSummary::from_observations(&obs, 0.20 - 2.0 * 0.016),
            obs,
            probes: ProbeData::default(),
        }
    }

    #[test]
    fn a_run_short_of_passages_says_where_the_others_are() {
        let r = record();
        let e = mean_t_init(&r).unwrap_err();
        assert_eq!(
            e,
            "only 7 of 10 particles crossed H_init; of the other 3, 2 trapped 1.0–1.5 D below \
             the bed top, 1 still inside"
        );
        // Once every particle has crossed, there is an estimate and nothing to account for.
        let mut all = record();
        for id in 7..10 {
            all.obs.first_passage.push(PassageRecord { id, time: 0.2 });
        }
        assert!(mean_t_init(&all).is_ok());
        assert_eq!(passage_account(&all), "all 10 particles crossed H_init");
    }

    #[test]
    fn combine_uses_the_larger_error_and_inflates_one_seed() {
        let e = combine(&[Estimate::new(1.0, 0.01), Estimate::new(3.0, 0.01)]).unwrap();
        assert_eq!(e.value, 2.0);
        assert!((e.std_error - 1.0).abs() < 1e-12, "{e:?}");
        let one = combine(&[Estimate::new(1.0, 0.2)]).unwrap();
        assert!((one.std_error - 0.3).abs() < 1e-12);
        assert!(combine(&[]).is_none());
    }
}
