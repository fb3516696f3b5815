//! Dispersion coefficients (thesis §2.3.3, §4.3): D_⊥ and D_∥ from the growth of the planar and
//! vertical variances (4.3)–(4.6), D_⊥ from exit positions (2.3)–(2.5), Bridgwater's radial
//! relation (1.38), dispersivities α = D/V and the Péclet number (1.22).

use serde::{Deserialize, Serialize};
use tamis_core::{ExitRecord, MomentSample};

use tamis_core::{check_finite, check_positive};

use crate::error::{AnalysisError, check_all_finite, check_len, check_same_len};
use crate::stats::{Estimate, fit_line, mean_m2};
use crate::transit::{count_drop_time, end_index};
use crate::window::{LinearWindow, WindowOptions, find_linear_window};

/// ⟨ΔR²⟩(t) (4.3, planar) and ⟨Δz²⟩(t) (4.4) as plain columns, for plots such as
/// Figs 4.27–4.28.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct VarianceSeries {
    /// Sample times, s.
    pub t: Vec<f64>,
    /// Planar variance ⟨ΔR²⟩, m².
    pub var_r: Vec<f64>,
    /// Vertical variance ⟨Δz²⟩, m².
    pub var_z: Vec<f64>,
    /// Particles included in each sample.
    pub count: Vec<usize>,
}

impl VarianceSeries {
    /// The columns of engine samples.
    pub fn from_samples(samples: &[MomentSample]) -> Self {
        Self {
            t: samples.iter().map(|s| s.time).collect(),
            var_r: samples.iter().map(|s| s.var_r).collect(),
            var_z: samples.iter().map(|s| s.var_z).collect(),
            count: samples.iter().map(|s| s.count).collect(),
        }
    }
}

/// D_⊥ and D_∥ from the variance growth, with the windows used.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Dispersion {
    /// D_⊥ = (1/4) d⟨ΔR²⟩/dt (4.5), m²/s.
    pub d_perp: Estimate,
    /// D_∥ = (1/2) d⟨Δz²⟩/dt (4.6), m²/s.
    pub d_par: Estimate,
    /// Diffusive window of ⟨ΔR²⟩.
    pub perp_window: LinearWindow,
    /// Diffusive window of ⟨Δz²⟩.
    pub par_window: LinearWindow,
}

/// D_⊥ and D_∥ from sampled variances: `⟨ΔR²⟩ = 4 D_⊥ t` (4.5) and `⟨Δz²⟩ = 2 D_∥ t` (4.6),
/// each slope taken over its own diffusive window (see [`crate::window`]): after the
/// pre-diffusive transient and before `end_time` (the first exit, after which the remaining
/// particles are a biased subset).
///
/// `var_r` must be the *planar* variance ⟨(x−⟨x⟩)² + (y−⟨y⟩)²⟩, which is what (4.5) describes
/// (Lominé 2007 §4.4.2 prints (4.3) as the variance of the scalar radius; see docs/thesis.md,
/// "(4.3) planar variance"). Assumes Fickian spreading (variance linear in t) inside the
/// window; an initial blob size only shifts the intercept.
///
/// # Errors
/// Mismatched/invalid series, too few samples before `end_time`, or no diffusive window.
pub fn dispersion_from_series(
    t: &[f64],
    var_r: &[f64],
    var_z: &[f64],
    end_time: Option<f64>,
    opts: &WindowOptions,
) -> Result<Dispersion, AnalysisError> {
    check_same_len("variances (t, ⟨ΔR²⟩)", t.len(), var_r.len())?;
    check_same_len("variances (t, ⟨Δz²⟩)", t.len(), var_z.len())?;
    let end = end_index(t, end_time);
    let perp = find_linear_window("planar variance ⟨ΔR²⟩", t, var_r, end, opts)?;
    let par = find_linear_window("vertical variance ⟨Δz²⟩", t, var_z, end, opts)?;
    Ok(Dispersion {
        d_perp: perp.slope.scale(0.25),
        d_par: par.slope.scale(0.5),
        perp_window: perp,
        par_window: par,
    })
}

/// [`dispersion_from_series`] on engine samples ([`MomentSample::var_r`] is planar), ending
/// at `first_exit` if given, else at the first sample whose particle count dropped.
///
/// # Errors
/// As [`dispersion_from_series`].
pub fn dispersion_from_samples(
    samples: &[MomentSample],
    first_exit: Option<f64>,
    opts: &WindowOptions,
) -> Result<Dispersion, AnalysisError> {
    let v = VarianceSeries::from_samples(samples);
    let end = first_exit.or_else(|| count_drop_time(samples));
    dispersion_from_series(&v.t, &v.var_r, &v.var_z, end, opts)
}

/// Planar variance ⟨ΔR²⟩ ((4.3) in its planar form, Lominé 2007 §4.4.2) of positions (x, y)
/// with its standard error `sd(qᵢ)/√n`,
/// `qᵢ = (xᵢ−x̄)² + (yᵢ−ȳ)²`.
///
/// # Errors
/// Fewer than 3 points, mismatched or non-finite input.
pub fn planar_variance(x: &[f64], y: &[f64]) -> Result<Estimate, AnalysisError> {
    check_same_len("positions (x, y)", x.len(), y.len())?;
    check_len("positions", x.len(), 3)?;
    check_all_finite("positions x", x)?;
    check_all_finite("positions y", y)?;
    let (mx, _) = mean_m2(x);
    let (my, _) = mean_m2(y);
    let q: Vec<f64> = x
        .iter()
        .zip(y)
        .map(|(a, b)| (a - mx).powi(2) + (b - my).powi(2))
        .collect();
    let (mq, m2) = mean_m2(&q);
    let n = q.len() as f64;
    Ok(Estimate::new(mq, (m2 / (n - 1.0) / n).sqrt()))
}

/// D_⊥ from the lateral spread of exit positions: `⟨ΔR²⟩ = 4 D_⊥ ⟨t⟩` (2.3) with
/// `⟨t⟩ = H/V` (2.4), so `D_⊥ = V ⟨ΔR²⟩ / (4H)` (2.5).
///
/// Assumes lateral motion independent of the transit time, so that the exit spread is
/// `4 D_⊥ E[T]` (Wald's identity), and exits unaffected by side walls.
///
/// # Errors
/// Invalid positions, depth or velocity.
pub fn d_perp_from_exit_positions(
    x: &[f64],
    y: &[f64],
    depth: f64,
    velocity: Estimate,
) -> Result<Estimate, AnalysisError> {
    let h = check_positive("bed height H (m)", depth)?;
    check_positive("velocity V (m/s)", velocity.value)?;
    let var = planar_variance(x, y)?;
    let d = var.value * velocity.value / (4.0 * h);
    let rel = (var.relative_error().powi(2) + velocity.relative_error().powi(2)).sqrt();
    Ok(Estimate::new(d, d * rel))
}

/// [`d_perp_from_exit_positions`] on exit records.
///
/// # Errors
/// As [`d_perp_from_exit_positions`].
pub fn d_perp_from_exits(
    exits: &[ExitRecord],
    depth: f64,
    velocity: Estimate,
) -> Result<Estimate, AnalysisError> {
    let x: Vec<f64> = exits.iter().map(|e| e.x).collect();
    let y: Vec<f64> = exits.iter().map(|e| e.y).collect();
    d_perp_from_exit_positions(&x, &y, depth, velocity)
}

/// D_⊥ from exit spreads measured at several bed heights (Fig 2.23): `⟨ΔR²⟩ = (4D_⊥/V) H`
/// (2.5), so D_⊥ is V/4 times the least-squares slope of ⟨ΔR²⟩ against H (an intercept is
/// allowed for the top transient).
///
/// # Errors
/// Fewer than 3 heights, invalid input, or an invalid velocity.
pub fn d_perp_from_heights(
    heights: &[f64],
    var_r: &[f64],
    velocity: Estimate,
) -> Result<Estimate, AnalysisError> {
    check_positive("velocity V (m/s)", velocity.value)?;
    let fit = fit_line(heights, var_r)?;
    Ok(fit.slope.scale(0.25).product(&velocity))
}

/// D_⊥ by Bridgwater's radial relation (1.38): `r²/(4D_⊥t) = ln(N₀/(N₀ − N(r)))`, N(r) the
/// number of exits within radius r of `centre` (default: the mean position).
///
/// The right-hand side is computed at each sorted radius with the mid-rank N = i − ½ and
/// regressed on r² through the origin over the inner 90 % of the particles (the outer tail is
/// dominated by a few particles); `D_⊥ = 1/(4 t · slope)`. The standard error is the spread of
/// the estimate over 10 interleaved sub-samples. Assumes equal transit times `t` (use ⟨t⟩) and
/// a radially infinite bed, as Bridgwater did.
///
/// # Errors
/// Fewer than 20 positions, invalid input or transit time, or all positions at the centre.
pub fn d_perp_bridgwater(
    x: &[f64],
    y: &[f64],
    centre: Option<(f64, f64)>,
    transit_time: f64,
) -> Result<Estimate, AnalysisError> {
    check_same_len("positions (x, y)", x.len(), y.len())?;
    check_len("Bridgwater positions", x.len(), 20)?;
    check_all_finite("positions x", x)?;
    check_all_finite("positions y", y)?;
    let t = check_positive("transit time t (s)", transit_time)?;
    let (cx, cy) = centre.unwrap_or_else(|| (mean_m2(x).0, mean_m2(y).0));
    check_finite("Bridgwater centre x (m)", cx)?;
    check_finite("Bridgwater centre y (m)", cy)?;
    let r2: Vec<f64> = x
        .iter()
        .zip(y)
        .map(|(a, b)| (a - cx).powi(2) + (b - cy).powi(2))
        .collect();
    let estimate = |mut r2: Vec<f64>| -> Option<f64> {
        r2.sort_unstable_by(f64::total_cmp);
        let n = r2.len() as f64;
        let used = ((0.9 * n) as usize).max(2);
        let (mut sxy, mut sxx) = (0.0, 0.0);
        for (i, &q) in r2.iter().take(used).enumerate() {
            let f = (i as f64 + 0.5) / n;
            let lhs = -(1.0 - f).ln();
            sxy += q * lhs;
            sxx += q * q;
        }
        (sxx > 0.0 && sxy > 0.0).then(|| sxx / sxy / (4.0 * t))
    };
    let Some(d) = estimate(r2.clone()) else {
        return Err(AnalysisError::Degenerate {
            what: "Bridgwater radial relation",
            detail: "all positions coincide with the centre".into(),
        });
    };
    let subs: Vec<f64> = (0..10)
        .filter_map(|k| estimate(r2.iter().skip(k).step_by(10).copied().collect()))
        .collect();
    let se = if subs.len() >= 2 {
        let (_, m2) = mean_m2(&subs);
        (m2 / (subs.len() - 1) as f64 / subs.len() as f64).sqrt()
    } else {
        f64::INFINITY
    };
    Ok(Estimate::new(d, se))
}

/// Dispersivity α = D/V, m (Scheidegger; Ippolito et al. 2000, §1.6.2), with first-order error
/// propagation for independent D and V.
pub fn dispersivity(d: Estimate, v: Estimate) -> Estimate {
    d.ratio(&v)
}

/// Péclet number `Pe = V s / D` (1.22) for a characteristic length `s` (m).
pub fn peclet(v: f64, length: f64, d: f64) -> f64 {
    v * length / d
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn heights_slope_gives_d_perp() {
        // ⟨ΔR²⟩ = 4 D H / V + c with D = 3e-4, V = 0.05.
        let h = [0.05, 0.08, 0.1, 0.13, 0.16, 0.2];
        let v = Estimate::new(0.05, 1e-4);
        let var: Vec<f64> = h.iter().map(|h| 4.0 * 3e-4 * h / 0.05 + 1e-4).collect();
        let d = d_perp_from_heights(&h, &var, v).unwrap();
        assert!((d.value - 3e-4).abs() < 1e-10, "{d}");
        assert!(d.std_error > 0.0 && d.std_error < 1e-6);
    }

    #[test]
    fn dispersivity_and_peclet() {
        let a = dispersivity(Estimate::new(2e-4, 2e-6), Estimate::new(0.04, 4e-4));
        assert!((a.value - 5e-3).abs() < 1e-15);
        assert!((a.relative_error() - 2f64.sqrt() * 0.01).abs() < 1e-12);
        assert!((peclet(0.04, 0.16, 2e-4) - 32.0).abs() < 1e-12);
    }
}
