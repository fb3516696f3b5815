//! Replica ensembles: two codes (or two settings of one code) told apart on one scene only
//! where they differ by more than the scene's own chaotic scatter.
//!
//! A percolation run is chaotic: moving the blob by 10⁻¹² of a particle diameter changes
//! every trajectory after a few collisions, so that two runs of the same scene and seed agree
//! in distribution only. Replicas perturbed that way ([`replicas`]) measure the resolution at
//! which any change can be seen; a change is shown ([`compare`]) only where it stands out of
//! that scatter. This is design note E5 of multi-rate stepping: its exit-time distribution,
//! ⟨t⟩, D_⊥ and D_∥ against plain stepping's, each judged against plain-versus-plain replicas.
//!
//! - Scalars (⟨t⟩ (§4.2.2), D_⊥ (4.5), D_∥ (4.6)): Welch's two-sample t test on the
//!   per-replica values.
//! - Exit-time distributions: the Kolmogorov–Smirnov distance between every two replicas; the
//!   statistic is the mean distance across the two ensembles minus the mean within them, and
//!   its p-value is exact over every split of the pooled replicas into two groups of the
//!   original sizes (a permutation test: replicas share a bed and a blob, so the particles of
//!   one run are not independent samples and the asymptotic KS p-value would not hold).
//!
//! Each of the four tests rejects "the same" at p < [`ALPHA`]/4 (Bonferroni), so the whole
//! comparison of two equal codes fails by chance at most 5 % of the time.

use statrs::distribution::{ContinuousCDF, StudentsT};
use tamis::scene::Scene;
use tamis_analysis::Estimate;
use tamis_analysis::stats::ks_distance;

use crate::campaign::{RunRecord, RunSpec};
use crate::observables;

/// Family-wise significance of a comparison (split evenly over its four tests).
pub const ALPHA: f64 = 0.05;

/// The fewest replicas per side for a verdict (Welch's test needs a spread on each side).
pub const MIN_REPLICAS: usize = 3;

/// The relative perturbation of the replicas: the blob is lifted by `k × PERTURBATION × d`
/// in replica k (d the first blob's particle diameter).
pub const PERTURBATION: f64 = 1e-12;

/// `r` replicas of `scene`: replica 0 is the scene; replica k has every blob lifted by
/// k × [`PERTURBATION`] × d above its gap (one mean bed diameter unless the scene sets it,
/// Lominé 2007 §3.3), the same bed, the same blob seeds.
///
/// # Errors
/// A message when the scene cannot be built or has no blob.
pub fn replicas(scene: &Scene, r: usize) -> Result<Vec<RunSpec>, String> {
    let built = scene.build().map_err(|e| format!("scene: {e}"))?;
    let d = scene
        .blobs
        .first()
        .map(|b| b.diameter)
        .ok_or("the scene has no blob to perturb")?;
    let mut out = Vec::with_capacity(r);
    for k in 0..r {
        let mut s = scene.clone();
        if k > 0 {
            for b in &mut s.blobs {
                let gap = b.gap.unwrap_or(built.bed_diameter);
                b.gap = Some(gap + k as f64 * PERTURBATION * d);
            }
        }
        out.push(RunSpec::new(s));
    }
    Ok(out)
}

/// One scalar observable compared between two ensembles.
#[derive(Debug, Clone, PartialEq)]
pub struct ScalarTest {
    /// Short name ("t", "dperp", "dpar").
    pub name: &'static str,
    /// Per-replica values of the first (reference) ensemble.
    pub a: Vec<f64>,
    /// Per-replica values of the second ensemble.
    pub b: Vec<f64>,
    /// Replicas where the observable has no value, with the reason (never dropped silently:
    /// they are counted here, and fewer than [`MIN_REPLICAS`] values leave no verdict).
    pub missing: Vec<String>,
    /// (mean(b) − mean(a)) / mean(a), with its standard error.
    pub difference: Option<Estimate>,
    /// Welch's two-sided p-value.
    pub p: Option<f64>,
}

/// The exit-time distributions compared between two ensembles.
#[derive(Debug, Clone, PartialEq)]
pub struct KsTest {
    /// Mean KS distance between two replicas of the first ensemble.
    pub within_a: f64,
    /// Mean KS distance between a replica of the first and one of the second.
    pub across: f64,
    /// Permutation p-value of `across − mean within` (see the module).
    pub p: f64,
}

/// Two ensembles compared.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// Replicas on each side.
    pub replicas: (usize, usize),
    /// ⟨t⟩, D_⊥, D_∥.
    pub scalars: Vec<ScalarTest>,
    /// Exit-time distributions.
    pub ks: KsTest,
}

/// Per-test significance.
pub fn per_test_alpha() -> f64 {
    ALPHA / 4.0
}

impl ScalarTest {
    /// Whether the two ensembles differ significantly (`None`: too few values to tell).
    pub fn differs(&self) -> Option<bool> {
        self.p.map(|p| p < per_test_alpha())
    }
}

impl KsTest {
    /// Whether the exit-time distributions differ significantly.
    pub fn differs(&self) -> bool {
        self.p < per_test_alpha()
    }
}

impl Comparison {
    /// `Some(true)`: some test shows a difference; `Some(false)`: every test ran and none
    /// does; `None`: none shows one but some scalar could not be tested.
    pub fn differs(&self) -> Option<bool> {
        if self.ks.differs() || self.scalars.iter().any(|s| s.differs() == Some(true)) {
            return Some(true);
        }
        if self.scalars.iter().all(|s| s.differs().is_some()) {
            Some(false)
        } else {
            None
        }
    }
}

type Read = fn(&RunRecord) -> Result<Estimate, String>;

const SCALARS: [(&str, Read); 3] = [
    ("t", observables::mean_transit),
    ("dperp", observables::d_perp),
    ("dpar", observables::d_par),
];

/// Compares ensemble `b` with the reference ensemble `a` (runs of [`replicas`]); a failed run
/// counts as a missing value of every scalar, and its exits as none.
pub fn compare(a: &[RunRecord], b: &[RunRecord]) -> Comparison {
    let scalars = SCALARS
        .iter()
        .map(|&(name, f)| scalar(name, f, a, b))
        .collect();
    Comparison {
        replicas: (a.len(), b.len()),
        scalars,
        ks: ks_test(a, b),
    }
}

fn scalar(name: &'static str, f: Read, a: &[RunRecord], b: &[RunRecord]) -> ScalarTest {
    let mut missing = Vec::new();
    let mut values = |runs: &[RunRecord], side: &str| -> Vec<f64> {
        let mut v = Vec::new();
        for (k, r) in runs.iter().enumerate() {
            match r.ok().and_then(f) {
                Ok(e) if e.value.is_finite() => v.push(e.value),
                Ok(_) => missing.push(format!("{side} replica {k}: not finite")),
                Err(e) => missing.push(format!("{side} replica {k}: {e}")),
            }
        }
        v
    };
    let (va, vb) = (values(a, "a"), values(b, "b"));
    let (difference, p) = match welch(&va, &vb) {
        Some((d, p)) => (Some(d), Some(p)),
        None => (None, None),
    };
    ScalarTest {
        name,
        a: va,
        b: vb,
        missing,
        difference,
        p,
    }
}

fn mean_var(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    (
        m,
        v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0),
    )
}

/// Welch's test of mean(b) = mean(a): the relative difference with its standard error, and
/// the two-sided p-value (Welch–Satterthwaite degrees of freedom). `None` with fewer than
/// [`MIN_REPLICAS`] values on a side.
fn welch(a: &[f64], b: &[f64]) -> Option<(Estimate, f64)> {
    if a.len() < MIN_REPLICAS || b.len() < MIN_REPLICAS {
        return None;
    }
    let ((ma, va), (mb, vb)) = (mean_var(a), mean_var(b));
    let (sa, sb) = (va / a.len() as f64, vb / b.len() as f64);
    let se = (sa + sb).sqrt();
    let diff = Estimate::new((mb - ma) / ma, se / ma.abs());
    if se == 0.0 {
        return Some((diff, if mb == ma { 1.0 } else { 0.0 }));
    }
    let df = (sa + sb).powi(2)
        / (sa * sa / (a.len() - 1) as f64 + sb * sb / (b.len() - 1) as f64).max(f64::MIN_POSITIVE);
    let t = ((mb - ma) / se).abs();
    let p = StudentsT::new(0.0, 1.0, df)
        .map(|d| 2.0 * (1.0 - d.cdf(t)))
        .unwrap_or(f64::NAN);
    Some((diff, p))
}

fn exit_times(r: &RunRecord) -> Vec<f64> {
    if r.ok().is_err() {
        return Vec::new();
    }
    r.obs.exits.iter().map(|x| x.time).collect()
}

/// The permutation KS test of the module: exact over every split when there are at most
/// 2^16 of them, else over a fixed pseudo-random sample of 2^16 splits.
fn ks_test(a: &[RunRecord], b: &[RunRecord]) -> KsTest {
    let runs: Vec<Vec<f64>> = a.iter().chain(b).map(exit_times).collect();
    ks_permutation(&runs, a.len())
}

/// [`ks_test`] on samples, the first `na` of them the first ensemble.
fn ks_permutation(runs: &[Vec<f64>], na: usize) -> KsTest {
    let n = runs.len();
    let mut dist = vec![0.0; n * n];
    for i in 0..n {
        for j in i + 1..n {
            let d = ks_distance(&runs[i], &runs[j]);
            dist[i * n + j] = d;
            dist[j * n + i] = d;
        }
    }
    // T(split) = mean across − mean within, for a membership mask of group a.
    let stat = |in_a: &[bool]| -> f64 {
        let (mut across, mut na_, mut within, mut nw) = (0.0, 0usize, 0.0, 0usize);
        for i in 0..n {
            for j in i + 1..n {
                if in_a[i] == in_a[j] {
                    within += dist[i * n + j];
                    nw += 1;
                } else {
                    across += dist[i * n + j];
                    na_ += 1;
                }
            }
        }
        across / na_.max(1) as f64 - within / nw.max(1) as f64
    };
    let observed: Vec<bool> = (0..n).map(|i| i < na).collect();
    let t_obs = stat(&observed);
    let within_a = {
        let (mut s, mut c) = (0.0, 0usize);
        for i in 0..na {
            for j in i + 1..na {
                s += dist[i * n + j];
                c += 1;
            }
        }
        s / c.max(1) as f64
    };
    let across = {
        let (mut s, mut c) = (0.0, 0usize);
        for i in 0..na {
            for j in na..n {
                s += dist[i * n + j];
                c += 1;
            }
        }
        s / c.max(1) as f64
    };
    let (mut hits, mut total) = (0u64, 0u64);
    let mut count = |mask: &[bool]| {
        total += 1;
        // A relative tolerance: ties of the observed split with its mirror images count.
        if stat(mask) >= t_obs - 1e-12 * t_obs.abs() {
            hits += 1;
        }
    };
    if n <= 16 && na > 0 && na < n {
        for bits in 0u32..(1 << n) {
            if bits.count_ones() as usize != na {
                continue;
            }
            let mask: Vec<bool> = (0..n).map(|i| bits >> i & 1 == 1).collect();
            count(&mask);
        }
    } else if na > 0 && na < n {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..(1 << 16) {
            let mut idx: Vec<usize> = (0..n).collect();
            for i in (1..n).rev() {
                state = state
                    .wrapping_mul(6_364_136_223_846_793_005)
                    .wrapping_add(1_442_695_040_888_963_407);
                idx.swap(i, (state >> 33) as usize % (i + 1));
            }
            let mut mask = vec![false; n];
            for &i in &idx[..na] {
                mask[i] = true;
            }
            count(&mask);
        }
    }
    KsTest {
        within_a,
        across,
        p: if total == 0 {
            1.0
        } else {
            hits as f64 / total as f64
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn welch_finds_a_shift_and_not_noise() {
        let a = [1.0, 1.1, 0.9, 1.05, 0.95];
        let same = [1.02, 0.93, 1.08, 0.97, 1.0];
        let shifted: Vec<f64> = a.iter().map(|x| x + 0.5).collect();
        let (_, p_same) = welch(&a, &same).unwrap();
        let (d, p_shift) = welch(&a, &shifted).unwrap();
        assert!(p_same > 0.5, "{p_same}");
        assert!(p_shift < 1e-4, "{p_shift}");
        assert!((d.value - 0.5).abs() < 1e-12);
        assert!(
            welch(&a[..2], &same).is_none(),
            "two values leave no verdict"
        );
    }

    /// Samples of a uniform law on [lo, lo + 1), deterministic.
    fn uniform(seed: u64, lo: f64, n: usize) -> Vec<f64> {
        let mut s = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1;
        (0..n)
            .map(|_| {
                s ^= s << 13;
                s ^= s >> 7;
                s ^= s << 17;
                lo + (s >> 11) as f64 / (1u64 << 53) as f64
            })
            .collect()
    }

    #[test]
    fn permutation_ks_sees_a_shifted_ensemble_and_not_a_replica() {
        let a: Vec<Vec<f64>> = (0..5).map(|k| uniform(k + 1, 0.0, 200)).collect();
        let same: Vec<Vec<f64>> = (0..5).map(|k| uniform(k + 11, 0.0, 200)).collect();
        let shifted: Vec<Vec<f64>> = (0..5).map(|k| uniform(k + 21, 0.15, 200)).collect();
        let join = |x: &[Vec<f64>], y: &[Vec<f64>]| [x, y].concat();
        let t_same = ks_permutation(&join(&a, &same), 5);
        let t_shift = ks_permutation(&join(&a, &shifted), 5);
        assert!(!t_same.differs(), "{t_same:?}");
        assert!(t_shift.differs(), "{t_shift:?}");
        assert!(t_shift.across > t_shift.within_a);
        // 252 splits, each counted with its mirror image: the smallest p is 2/252.
        assert!((t_shift.p - 2.0 / 252.0).abs() < 1e-12, "{}", t_shift.p);
    }
}
