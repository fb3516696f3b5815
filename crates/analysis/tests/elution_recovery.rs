//! Recovery of known V and D_∥ from synthetic cumulative curves with 1 % noise (5,000 points).

mod common;

use common::{X, exact_curve, fit_default, noisy_curve, rel};
use tamis_analysis::elution::{
    ElutionFitOptions, ElutionLaw, LawParams, Param, Weighting, fit_elution,
};

const N: usize = 5000;

fn truth(law: ElutionLaw) -> LawParams {
    let mut p = LawParams::new(0.04, 2.0e-4); // ⟨t⟩ = 4 s, Pe = 32
    match law {
        ElutionLaw::Deposition => {
            p.r = 1.3;
            p.k = 0.03;
        }
        ElutionLaw::Production => {
            p.r = 1.3;
            p.gamma = 0.004;
        }
        _ => {}
    }
    p
}

fn curve(law: ElutionLaw, p: &LawParams, seed: u64) -> (Vec<f64>, Vec<f64>) {
    let mean = p.r * X / p.v;
    let t: Vec<f64> = (0..N)
        .map(|i| mean * (0.1 + 2.9 * i as f64 / (N - 1) as f64))
        .collect();
    let c = noisy_curve(law, p, &t, seed);
    (t, c)
}

#[test]
fn every_law_recovers_v_and_d_within_two_percent() {
    for (k, law) in ElutionLaw::ALL.into_iter().enumerate() {
        let p = truth(law);
        let (t, c) = curve(law, &p, 11 + k as u64);
        let mut opts = ElutionFitOptions::default();
        for &q in law.params() {
            if !matches!(q, Param::V | Param::DPar) {
                opts = opts.fix(q, p.get(q));
            }
        }
        let fit = fit_elution(law, X, &t, &c, &opts).unwrap();
        assert!(fit.termination.converged(), "{law:?}: {fit:?}");
        let (v, d) = (fit.velocity(), fit.d_par());
        assert!(rel(v.value, p.v) < 0.02, "{law:?} V = {v} vs {}", p.v);
        assert!(
            rel(d.value, p.d_par) < 0.02,
            "{law:?} D = {d} vs {}",
            p.d_par
        );
        assert!((fit.quality.rmse - 0.01).abs() < 0.001, "{:?}", fit.quality);
        assert!(fit.quality.r2 > 0.99);
        // The truth lies inside three reported standard errors.
        assert!((v.value - p.v).abs() < 3.0 * v.std_error, "{law:?} {v}");
        assert!((d.value - p.d_par).abs() < 3.0 * d.std_error, "{law:?} {d}");
        eprintln!(
            "{law:?}: V {v} (z = {:.2}), D {d} (z = {:.2}), {} passes",
            (v.value - p.v) / v.std_error,
            (d.value - p.d_par) / d.std_error,
            fit.iterations
        );
    }
}

#[test]
fn free_extra_parameters_fall_inside_their_standard_errors() {
    for (k, law) in [ElutionLaw::Deposition, ElutionLaw::Production]
        .into_iter()
        .enumerate()
    {
        let p = truth(law);
        let (t, c) = curve(law, &p, 101 + k as u64);
        // R is exactly confounded with V and D (C depends on V/R, D/R, K/R, γ/R only): with all
        // five free the fit must say so.
        let all_free = ElutionFitOptions::default()
            .free(Param::C0)
            .start(Param::R, 1.0);
        let fit = fit_elution(law, X, &t, &c, &all_free).unwrap();
        assert!(fit.rank_deficient, "{law:?}: {fit:?}");
        assert!(fit.get(Param::R).unwrap().std_error.is_infinite());
        let v = fit.velocity().value / fit.get(Param::R).unwrap().value;
        assert!(rel(v, p.v / p.r) < 0.02, "{law:?}: V/R = {v}");
        // With R held, the remaining parameters are determined and within their errors. For
        // (1.31) C0 must be held too: V, K and C0 enter only through β and C0·e^{xV/(2D)}.
        let mut opts = ElutionFitOptions::default().fix(Param::R, p.r);
        if law == ElutionLaw::Production {
            opts = opts.free(Param::C0);
        } else {
            let fit = fit_elution(law, X, &t, &c, &opts.clone().free(Param::C0)).unwrap();
            assert!(fit.rank_deficient, "{fit:?}");
        }
        let fit = fit_elution(law, X, &t, &c, &opts).unwrap();
        assert!(
            !fit.rank_deficient && fit.termination.converged(),
            "{fit:?}"
        );
        for f in fit.params.iter().filter(|f| !f.fixed) {
            let want = p.get(f.param);
            let z = (f.estimate.value - want) / f.estimate.std_error;
            eprintln!(
                "{law:?} {:?}: {} (truth {want}, z = {z:.2})",
                f.param, f.estimate
            );
            assert!(
                z.abs() < 2.0,
                "{law:?} {:?}: {} vs {want}",
                f.param,
                f.estimate
            );
        }
    }
}

#[test]
fn short_time_weighting_changes_the_diffusion_fit_but_converges() {
    // (2.1) fitted to an ADE curve: the weighted fit (Fig 2.11) follows the early rise better.
    let p = LawParams::new(0.04, 6.0e-4);
    let (t, c) = curve(ElutionLaw::Advection, &p, 7);
    let plain = fit_default(ElutionLaw::Diffusion, &t, &c).unwrap();
    let weighted = fit_elution(
        ElutionLaw::Diffusion,
        X,
        &t,
        &c,
        &ElutionFitOptions::default().weighting(Weighting::ShortTimes {
            until: 4.0,
            factor: 10.0,
        }),
    )
    .unwrap();
    assert!(plain.termination.converged() && weighted.termination.converged());
    let early_err = |f: &tamis_analysis::elution::ElutionFit| -> f64 {
        t.iter()
            .filter(|&&ti| ti <= 4.0)
            .map(|&ti| (f.curve(ti) - ElutionLaw::Advection.cumulative(X, &p, ti)).powi(2))
            .sum()
    };
    assert!(early_err(&weighted) < early_err(&plain));
}

#[test]
fn huge_peclet_fit_is_finite_and_accurate() {
    let p = LawParams::new(0.1, 0.16 * 0.1 / 1e4); // Pe = 1e4
    let mean = X / p.v;
    let t: Vec<f64> = (0..2000)
        .map(|i| mean * (0.9 + 0.2 * i as f64 / 1999.0))
        .collect();
    let c = exact_curve(ElutionLaw::Advection, &p, &t);
    let fit = fit_default(ElutionLaw::Advection, &t, &c).unwrap();
    assert!(rel(fit.velocity().value, p.v) < 1e-6, "{fit:?}");
    assert!(rel(fit.d_par().value, p.d_par) < 1e-4, "{fit:?}");
}

#[test]
fn reported_standard_errors_have_their_nominal_coverage() {
    // Over 60 independent noisy curves per law, the truth should fall within 1 SE ~68 % of the
    // time and within 2 SE ~95 %: this checks the JᵀJ covariance, not just the point estimates
    // (it caught a zero-width numerical-derivative step for rates starting at 0).
    for law in [
        ElutionLaw::Advection,
        ElutionLaw::Deposition,
        ElutionLaw::Production,
    ] {
        let p = truth(law);
        let mut opts = ElutionFitOptions::default();
        if law != ElutionLaw::Advection {
            opts = opts.fix(Param::R, p.r);
        }
        if law == ElutionLaw::Production {
            opts = opts.free(Param::C0);
        }
        let (mut in1, mut in2, mut total) = (0usize, 0usize, 0usize);
        for seed in 0..60u64 {
            let (t, c) = curve(law, &p, 1000 + seed);
            // Every tenth point: 500 per curve.
            let (t, c): (Vec<f64>, Vec<f64>) = t.iter().zip(&c).step_by(10).unzip();
            let fit = fit_elution(law, X, &t, &c, &opts).unwrap();
            assert!(fit.termination.converged(), "{law:?} seed {seed}: {fit:?}");
            for f in fit.params.iter().filter(|f| !f.fixed) {
                let z = ((f.estimate.value - p.get(f.param)) / f.estimate.std_error).abs();
                total += 1;
                in1 += usize::from(z <= 1.0);
                in2 += usize::from(z <= 2.0);
            }
        }
        let (c1, c2) = (in1 as f64 / total as f64, in2 as f64 / total as f64);
        eprintln!("{law:?} coverage: 1 SE {c1:.3}, 2 SE {c2:.3} over {total} estimates");
        assert!(c1 > 0.55 && c1 < 0.82, "{law:?}: 1-SE coverage {c1}");
        assert!(c2 > 0.88, "{law:?}: 2-SE coverage {c2}");
    }
}

#[test]
fn censored_and_shifted_curves_still_converge() {
    // A run stopped when 60 % of the batch was out: the moment guess is poor (it takes the last
    // value as the plateau) but the fit with C0 = 1 still finds V and D.
    let p = LawParams::new(0.04, 2.0e-4);
    let t: Vec<f64> = (1..400).map(|i| i as f64 * 0.02).collect();
    let (t, c): (Vec<f64>, Vec<f64>) = t
        .iter()
        .map(|&t| (t, ElutionLaw::Advection.cumulative(X, &p, t)))
        .take_while(|&(_, c)| c < 0.6)
        .unzip();
    let fit = fit_default(ElutionLaw::Advection, &t, &c).unwrap();
    assert!(fit.termination.converged(), "{fit:?}");
    assert!(rel(fit.velocity().value, p.v) < 1e-4, "{fit:?}");
    assert!(rel(fit.d_par().value, p.d_par) < 1e-3, "{fit:?}");
    // Data only from t = 3 s on (the early part missing).
    let t: Vec<f64> = (0..500).map(|i| 3.0 + i as f64 * 0.02).collect();
    let c = exact_curve(ElutionLaw::Advection, &p, &t);
    let fit = fit_default(ElutionLaw::Advection, &t, &c).unwrap();
    assert!(rel(fit.velocity().value, p.v) < 1e-4, "{fit:?}");
}

#[test]
fn long_curves_are_split_deterministically() {
    // 60,000 points take the two-thread path; the fixed split gives bit-identical results.
    let p = LawParams::new(0.04, 2.0e-4);
    let t: Vec<f64> = (0..60_000).map(|i| 0.4 + i as f64 * 2e-4).collect();
    let c = noisy_curve(ElutionLaw::Advection, &p, &t, 99);
    let opts = ElutionFitOptions::default();
    let a = fit_elution(ElutionLaw::Advection, X, &t, &c, &opts).unwrap();
    let b = fit_elution(ElutionLaw::Advection, X, &t, &c, &opts).unwrap();
    assert_eq!(a, b);
    assert!(rel(a.velocity().value, p.v) < 0.002 && rel(a.d_par().value, p.d_par) < 0.01);
    // The same fit on the first 40,000 points (single-threaded path) agrees statistically.
    let s = fit_elution(ElutionLaw::Advection, X, &t[..40_000], &c[..40_000], &opts).unwrap();
    assert!((s.velocity().value - a.velocity().value).abs() < 5.0 * s.velocity().std_error);
}
