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

/// ⟨t_init⟩ with its standard error over particles, s; an error if fewer than 99 % of the
/// released particles crossed H_init.
pub fn mean_t_init(r: &RunRecord) -> Result<Estimate, String> {
    let v = t_init_values(r);
    if v.len() * 100 < r.obs.released * 99 {
        return Err(format!(
            "only {} of {} particles crossed H_init",
            v.len(),
            r.obs.released
        ));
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
