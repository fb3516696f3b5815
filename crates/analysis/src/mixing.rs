//! Mixing of two species by the bed (thesis chapter 5): concentrations (5.9)–(5.10), equal-mass
//! samples along half-circles (5.11)–(5.14), the Lacey bounds σ₀² (5.2)–(5.6) and σ_R² (5.7),
//! the Rose(–Robinson) index M (5.15) and the plateau M_∞ of M(t) (Figs 5.7–5.11).
//!
//! **Half-circles (Lominé 2007 §5.2.1 does not define the half-planes; see docs/thesis.md,
//! "Half-planes").** Particles are ordered by the signed radius `l = sgn(x′)·√(x′² + y′²)`,
//! with `(x′, y′)` the horizontal position relative to the bed axis and `x′` along the line
//! joining the two blob centres (the `direction` option; `sgn(0) = +`).
//! Consecutive particles in this order fill half-annuli on either side of the symmetry plane,
//! so particles on opposite sides are never pooled into one sample (the reason the thesis gives
//! for half-circles).
//!
//! **Discrete particles (rounding; see docs/thesis.md, "Sample mass m₀").** Exact equal
//! masses m₀ are impossible with whole particles. The number of samples is
//! `K = round(M_tot/m₀)` (≥ 2) and the nominal sample mass `m₀′ = M_tot/K`; each particle goes,
//! whole, to the sample containing the midpoint of its mass interval in the cumulative mass
//! along `l`. Every sample then holds m₀′ to
//! within one particle mass. Concentrations use the sample's actual mass,
//! `c_a = m_a/(m_a + m_b)`, so they stay within [0, 1] ((5.13) divides by m₀).

use std::ops::Bound::Excluded;

use serde::{Deserialize, Serialize};
use tamis_core::{check_count, check_finite, check_interval, check_non_negative, check_positive};

use crate::error::{AnalysisError, check_all_finite, check_same_len};
use crate::stats::{Estimate, mean_m2};

/// One species: horizontal positions (m) and the mass of each of its particles (kg; the
/// species is monodisperse, as in chapter 5).
#[derive(Debug, Clone, Copy)]
pub struct Species<'a> {
    /// x positions, m.
    pub x: &'a [f64],
    /// y positions, m.
    pub y: &'a [f64],
    /// Mass of one particle, kg (any consistent unit: only ratios matter).
    pub particle_mass: f64,
}

impl<'a> Species<'a> {
    /// A species from its positions (m) and the mass of one particle (kg); checked when used.
    pub const fn new(x: &'a [f64], y: &'a [f64], particle_mass: f64) -> Self {
        Self {
            x,
            y,
            particle_mass,
        }
    }
}

/// How many equal-mass samples.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Sampling {
    /// `K = max(2, round(√N))` samples for N particles in all (about √N particles each; the
    /// thesis gives no m₀).
    Auto,
    /// Target sample mass m₀ (same unit as the particle masses), `m_min < m₀ < M_a` (5.11).
    SampleMass(f64),
    /// Exactly this many samples (≥ 2).
    Samples(usize),
}

/// Options of [`rose_index`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MixingOptions {
    /// Horizontal position of the bed axis, m.
    pub axis: (f64, f64),
    /// Angle (rad, from +x) of the line joining the blob centres, which defines the two
    /// half-planes.
    pub direction: f64,
    /// Sample size.
    pub sampling: Sampling,
}

impl Default for MixingOptions {
    fn default() -> Self {
        Self {
            axis: (0.0, 0.0),
            direction: 0.0,
            sampling: Sampling::Auto,
        }
    }
}

/// The state of mixing at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MixingState {
    /// Rose index `M = 1 − σ_m²/σ₀²` (5.15): 0 for fully segregated, → 1 for a random mixture.
    pub index: f64,
    /// Sample variance `σ_m² = (1/K) Σ (c_a(l_k) − f_A)²` (5.14) (f_A = 1/2 for equal masses).
    pub sigma_m2: f64,
    /// Fully segregated bound `σ₀² = f_A(1 − f_A)` (5.6).
    pub sigma0_2: f64,
    /// Random-mixture bound `σ_R² = f_A(1 − f_A)/n` (5.7), n = mean particles per sample.
    pub sigma_r2: f64,
    /// Mass fraction of species a, `f_A = M_a/(M_a + M_b)`.
    pub f_a: f64,
    /// Number of samples K.
    pub samples: usize,
    /// Mean number of particles per sample.
    pub particles_per_sample: f64,
}

fn check_species(what: &'static str, s: &Species<'_>) -> Result<(), AnalysisError> {
    check_same_len(what, s.x.len(), s.y.len())?;
    check_all_finite(what, s.x)?;
    check_all_finite(what, s.y)?;
    check_positive("particle mass", s.particle_mass)?;
    Ok(())
}

/// Maps f64 to u64 preserving order (IEEE total order for non-NaN values).
#[inline]
fn order_bits(v: f64) -> u64 {
    let b = v.to_bits();
    if b >> 63 == 1 { !b } else { b | (1 << 63) }
}

/// Signed half-circle coordinate `l = sgn(x′)·r` (module docs).
#[inline]
fn signed_radius(x: f64, y: f64, o: &MixingOptions, (c, s): (f64, f64)) -> f64 {
    let (dx, dy) = (x - o.axis.0, y - o.axis.1);
    let xp = dx * c + dy * s;
    let r = dx.hypot(dy);
    if xp >= 0.0 { r } else { -r }
}

/// Rose mixing index of two species from their current horizontal positions (5.11)–(5.15).
///
/// Assumes, as the thesis, that both species are still in the bed and that mixing is judged
/// in the horizontal plane only. Works for unequal species masses (`f_A ≠ ½`), in which case
/// deviations are taken from f_A rather than ½.
///
/// # Errors
/// An empty species, NaN/∞ positions, a non-positive particle mass, or a sample mass outside
/// (5.11) `m_min < m₀ < M_a` (or fewer than 2 samples).
pub fn rose_index(
    a: Species<'_>,
    b: Species<'_>,
    opts: &MixingOptions,
) -> Result<MixingState, AnalysisError> {
    check_species("species a positions", &a)?;
    check_species("species b positions", &b)?;
    check_finite("mixing axis x (m)", opts.axis.0)?;
    check_finite("mixing axis y (m)", opts.axis.1)?;
    check_finite("mixing direction (rad)", opts.direction)?;
    let (na, nb) = (a.x.len(), b.x.len());
    let (ma, mb) = (na as f64 * a.particle_mass, nb as f64 * b.particle_mass);
    let total = ma + mb;
    check_finite("total mass of both species (kg)", total)?;
    let n = na + nb;
    let m_min = a.particle_mass.min(b.particle_mass);
    let k = match opts.sampling {
        Sampling::Auto => ((n as f64).sqrt().round() as usize).max(2),
        Sampling::SampleMass(m0) => {
            check_interval(
                "sample mass m0 (kg, m_min < m0 < M_a, Lominé 2007 eq. (5.11))",
                m0,
                Excluded(m_min),
                Excluded(ma.max(mb)),
            )?;
            // Finite and >= 0: m0 > m_min > 0. The cast saturates, so a huge K stays huge.
            let k = (total / m0).round() as usize;
            check_count(
                "number of samples K = round(M/m0) (at most one per particle: raise m0)",
                k,
                0,
                n,
            )?;
            k.max(2)
        }
        Sampling::Samples(k) => check_count(
            "number of samples K (at most the number of particles)",
            k,
            2,
            n,
        )?,
    };
    let cs = (opts.direction.cos(), opts.direction.sin());
    // Sort keys: order bits of l with the species in the lowest bit (a tie-break only).
    let mut keys: Vec<u64> = Vec::with_capacity(n);
    for (sp, s) in [(0u64, &a), (1u64, &b)] {
        for (&x, &y) in s.x.iter().zip(s.y) {
            keys.push((order_bits(signed_radius(x, y, opts, cs)) & !1) | sp);
        }
    }
    keys.sort_unstable();
    let m0 = total / k as f64;
    let mut mass_a = vec![0.0; k];
    let mut mass_b = vec![0.0; k];
    let mut cum = 0.0;
    for key in keys {
        let (m, bin) = if key & 1 == 0 {
            (a.particle_mass, &mut mass_a)
        } else {
            (b.particle_mass, &mut mass_b)
        };
        let idx = (((cum + 0.5 * m) / m0) as usize).min(k - 1);
        bin[idx] += m;
        cum += m;
    }
    let f_a = ma / total;
    let mut used = 0usize;
    let mut s2 = 0.0;
    for i in 0..k {
        let m = mass_a[i] + mass_b[i];
        if m > 0.0 {
            used += 1;
            s2 += (mass_a[i] / m - f_a).powi(2);
        }
    }
    let sigma_m2 = s2 / used as f64;
    let sigma0_2 = f_a * (1.0 - f_a);
    let per = n as f64 / used as f64;
    Ok(MixingState {
        index: 1.0 - sigma_m2 / sigma0_2,
        sigma_m2,
        sigma0_2,
        sigma_r2: sigma0_2 / per,
        f_a,
        samples: used,
        particles_per_sample: per,
    })
}

/// Concentration of species a in bins of the signed half-circle coordinate l (module docs):
/// `c_a = f_a/(f_a + f_b)` (5.10), with `f = m(bin)/M` the normalised mass distributions, which
/// is (5.9) with its denominator corrected to `m_b/M_b` (Lominé 2007 §5.2.1 prints `m_b/M_a`;
/// see docs/thesis.md, "(5.9) denominator"). Returns
/// `(bin centre l, c_a)` for the non-empty bins among `bins` equal bins spanning the data.
///
/// # Errors
/// As [`rose_index`], or `bins == 0`.
pub fn concentration_profile(
    a: Species<'_>,
    b: Species<'_>,
    opts: &MixingOptions,
    bins: usize,
) -> Result<Vec<(f64, f64)>, AnalysisError> {
    check_species("species a positions", &a)?;
    check_species("species b positions", &b)?;
    check_count("concentration bins", bins, 1, 1_000_000)?;
    let cs = (opts.direction.cos(), opts.direction.sin());
    let la: Vec<f64> =
        a.x.iter()
            .zip(a.y)
            .map(|(&x, &y)| signed_radius(x, y, opts, cs))
            .collect();
    let lb: Vec<f64> =
        b.x.iter()
            .zip(b.y)
            .map(|(&x, &y)| signed_radius(x, y, opts, cs))
            .collect();
    let lo = la.iter().chain(&lb).copied().fold(f64::INFINITY, f64::min);
    let hi = la
        .iter()
        .chain(&lb)
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    let w = ((hi - lo) / bins as f64).max(f64::MIN_POSITIVE);
    let mut fa = vec![0.0; bins];
    let mut fb = vec![0.0; bins];
    let bin = |l: f64| (((l - lo) / w) as usize).min(bins - 1);
    for &l in &la {
        fa[bin(l)] += 1.0 / la.len() as f64;
    }
    for &l in &lb {
        fb[bin(l)] += 1.0 / lb.len() as f64;
    }
    Ok((0..bins)
        .filter(|&i| fa[i] + fb[i] > 0.0)
        .map(|i| (lo + (i as f64 + 0.5) * w, fa[i] / (fa[i] + fb[i])))
        .collect())
}

/// The plateau of a mixing index against time (or depth, Fig 5.8).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Plateau {
    /// M_∞: median over the plateau (robust to isolated outliers), with standard error
    /// `1.2533·s/√n` (the median's for Gaussian noise; samples assumed independent).
    pub value: Estimate,
    /// Time (or depth) where the plateau starts.
    pub start: f64,
    /// Index of the first plateau sample.
    pub first: usize,
}

/// Finds the plateau M_∞ of `m(t)`: the earliest start `s` (among ≤ 256 evenly spaced
/// candidates) such that the trailing samples
/// `[s, n)` (at least `min_points`, ≥ 4) show no trend — the Huber-robust slope `b` over them
/// (so isolated outliers neither hide nor fake a trend)
/// changes M by `|b|·(t_end − t_s) ≤ max(tolerance·|M̄|, 2σ_b·(t_end − t_s))` (the drift is below
/// the tolerance or not significant). M_∞ is their median.
///
/// Assumes M(t) rises (or falls) monotonically on average to a constant level.
///
/// # Errors
/// Fewer than `min_points` samples, NaN/∞, non-increasing times, or no trend-free tail.
pub fn mixing_plateau(
    t: &[f64],
    m: &[f64],
    min_points: usize,
    tolerance: f64,
) -> Result<Plateau, AnalysisError> {
    check_same_len("mixing index (t, M)", t.len(), m.len())?;
    let min = min_points.max(4);
    crate::error::check_len("mixing index series", t.len(), min)?;
    check_all_finite("mixing index times", t)?;
    check_all_finite("mixing index values", m)?;
    if let Some(i) = t.windows(2).position(|w| !(w[1] > w[0])) {
        return Err(AnalysisError::Degenerate {
            what: "mixing index series",
            detail: format!("times must increase (t[{}] = {})", i + 1, t[i + 1]),
        });
    }
    check_non_negative("plateau tolerance", tolerance)?;
    let n = t.len();
    // At most ~256 candidate starts, so long series cost O(256 n).
    let stride = ((n - min) / 256).max(1);
    for s in (0..=n - min).step_by(stride) {
        let fit = match crate::stats::fit_line_robust(&t[s..], &m[s..]) {
            Ok(f) => f,
            Err(_) => continue,
        };
        let span = t[n - 1] - t[s];
        let (mean, m2) = mean_m2(&m[s..]);
        let drift = fit.slope.value.abs() * span;
        let allowed = (tolerance * mean.abs()).max(2.0 * fit.slope.std_error * span);
        if drift <= allowed {
            let k = (n - s) as f64;
            let mut tail = m[s..].to_vec();
            tail.sort_unstable_by(f64::total_cmp);
            let h = tail.len() / 2;
            let median = if tail.len() % 2 == 1 {
                tail[h]
            } else {
                0.5 * (tail[h - 1] + tail[h])
            };
            return Ok(Plateau {
                value: Estimate::new(median, 1.2533 * (m2 / (k - 1.0) / k).sqrt()),
                start: t[s],
                first: s,
            });
        }
    }
    Err(AnalysisError::Degenerate {
        what: "mixing plateau",
        detail: format!(
            "M still drifts over the last {min} samples (from t = {})",
            t[n - min]
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn order_bits_sorts_like_floats() {
        let mut v = [3.5, -0.0, 0.0, -7.25, 1e-300, -1e300, 2.0];
        let mut k: Vec<u64> = v.iter().map(|&x| order_bits(x)).collect();
        k.sort_unstable();
        v.sort_by(f64::total_cmp);
        let back: Vec<u64> = v.iter().map(|&x| order_bits(x)).collect();
        assert_eq!(k, back);
    }

    #[test]
    fn plateau_of_a_saturating_curve() {
        let t: Vec<f64> = (0..200).map(|i| i as f64 * 0.025).collect();
        let m: Vec<f64> = t
            .iter()
            .enumerate()
            .map(|(i, &t)| {
                0.8 * (1.0 - (-t / 0.5).exp()) + 0.01 * ((i * 37 % 17) as f64 / 8.0 - 1.0)
            })
            .collect();
        let p = mixing_plateau(&t, &m, 10, 0.01).unwrap();
        assert!((p.value.value - 0.8).abs() < 0.01, "{p:?}");
        assert!(p.start > 1.0 && p.start < 3.5, "{p:?}");
        // Outliers on the plateau change neither its level nor its start much.
        let mut spiky = m.clone();
        spiky[150] = 0.1;
        spiky[180] = 1.0;
        let q = mixing_plateau(&t, &spiky, 10, 0.01).unwrap();
        assert!((q.value.value - p.value.value).abs() < 0.005, "{q:?}");
        assert!((q.start - p.start).abs() < 0.5, "{q:?} vs {p:?}");
        // A curve still rising has no plateau.
        let rising: Vec<f64> = t.iter().map(|t| 0.1 * t).collect();
        assert!(mixing_plateau(&t, &rising, 10, 0.01).is_err());
    }
}
