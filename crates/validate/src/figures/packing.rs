//! Chapter 3: the packing (Fig 3.2). No engine runs: the beds are built directly with
//! `tamis::packing` exactly as the scene builder builds them (`PowellParams::filling` up to the
//! bed height, 20 % uniform size dispersion), one bed per seed, and measured in `judge`.

use tamis::packing::stats::{self, Spheres};
use tamis::packing::{Distribution, Packing, PowellParams, generate};
use tamis_analysis::Estimate;

use crate::campaign::Results;
use crate::criteria::{Point, Series, fmt, fmt_est, in_band};
use crate::observables::combine;
use crate::registry::{FigureSpec, Judgement, Mode, Plan, Plot, Table, ThesisEngine};
use crate::scenes::{BED_D, THESIS_DISPERSION};
use crate::verdict::Check;

/// The family's registry entries.
pub static FIGURES: &[FigureSpec] = &[FigureSpec {
    id: "3.2",
    title: "compacity profile of a Powell bed",
    claim: "« Avec cette technique, on obtient des empilements dont la compacité est voisine de \
            0,60. » « L'encart montre que la compacité décroît jusqu'à une valeur nulle sur une \
            hauteur de l'ordre de deux diamètres de grains. » (Powell beds have a packing \
            fraction close to 0.60; at the top it falls to zero over about two grain \
            diameters.) JSTAT (Annex A): « This leads to six contacts on average per sphere \
            and porosity around 0.40. »",
    source: "§3.3, l. 1036 (caption), l. 1038 (text, 20 % dispersion); Annex A, l. 2116",
    thesis_engine: ThesisEngine::Packing,
    criteria: "Per bed (one per seed), bulk = the slab from 2 D above the floor to 3 D below \
               z₅₀ (where the D/10-slab profile last reaches 50 % of the provisional bulk \
               value); error bars = seed-to-seed standard error. (1) bulk C in 0.60 ± 0.03 \
               (±2σ inside the band agrees, outside disagrees; the thesis says « voisine de \
               0,60 », the band is the plan's); (2) surface decay: the 90 % → 10 % width of \
               C(z) at the top in [1, 3] D, judged on both sides (thesis « de l'ordre de deux \
               diamètres »; the plan's band); (3) bulk mean coordination (contact = gap below \
               1e-6 D) in 6.0 ± 0.3 (JSTAT « six contacts on average »; the plan's band); \
               soft: rms height of the top surface (max z + r over D × D columns) below 0.5 D \
               (« surface quasi plane »).",
    plan: plan_3_2,
    judge: judge_3_2,
}];

/// Bed geometry of a mode: lateral side L/D and height H/D.
fn bed_size(mode: &Mode) -> (f64, f64) {
    mode.pick((6.0, 8.0), (16.0, 14.0), (24.0, 30.0))
}

/// The beds' seeds: `evaluate` only adds seeds to figures with runs, so the size of the list
/// is the mode's maximum (beds cost seconds).
fn bed_seeds(mode: &Mode) -> Vec<u64> {
    (0..mode.max_seeds.max(1) as u64)
        .map(|k| mode.base_seed + k)
        .collect()
}

fn plan_3_2(mode: &Mode) -> Plan {
    let (l, h) = bed_size(mode);
    let mut deviations = vec![format!(
        "the thesis does not state the size of the bed of Fig 3.2 (Fig 3.1 shows 70 000 spheres); \
         beds of {l} D × {l} D × {h} D here, built as the percolation scenes build theirs"
    )];
    if mode.size == crate::registry::Size::Smoke {
        deviations.push("smoke: a bed only 8 D tall, too thin for a real bulk".into());
    }
    Plan {
        points: Vec::new(),
        deviations,
        engine: format!(
            "tamis::packing::generate (Powell), {} seeds, no dynamics",
            bed_seeds(mode).len()
        ),
        not_attempted: None,
    }
}

/// What one bed measures.
#[derive(Debug, Clone, PartialEq)]
pub struct BedFigures {
    /// Seed of the bed.
    pub seed: u64,
    /// Spheres placed.
    pub spheres: usize,
    /// Bulk packing fraction with its error over 1 D sub-slabs.
    pub bulk_c: Result<Estimate, String>,
    /// 90 % → 10 % width of the top decay, in D.
    pub decay_width: Result<f64, String>,
    /// Bulk mean coordination with its error over spheres.
    pub coordination: Result<Estimate, String>,
    /// Rms height of the top surface over D × D columns, in D.
    pub surface_rms: Result<f64, String>,
    /// The profile (z/D, C) in D/10 slabs.
    pub profile: Vec<(f64, f64)>,
}

/// Builds the bed of `seed` as the scene builder does and measures it.
pub fn measure_bed(lateral_over_d: f64, height_over_d: f64, seed: u64) -> BedFigures {
    let l = lateral_over_d * BED_D;
    let params = PowellParams::filling(height_over_d * BED_D, BED_D, (l, l))
        .with_dispersion(THESIS_DISPERSION, Distribution::Uniform)
        .with_seed(seed);
    match generate(&params) {
        Ok(bed) => measure(&bed, seed),
        Err(e) => {
            let why = format!("bed of seed {seed}: {e}");
            BedFigures {
                seed,
                spheres: 0,
                bulk_c: Err(why.clone()),
                decay_width: Err(why.clone()),
                coordination: Err(why.clone()),
                surface_rms: Err(why),
                profile: Vec::new(),
            }
        }
    }
}

fn measure(bed: &Packing, seed: u64) -> BedFigures {
    let s = Spheres::from(bed);
    let d = s.mean_diameter();
    let dz = 0.1 * d;
    let prof = stats::profile(s, dz);
    let z0 = s.domain.lo().z;
    let profile: Vec<(f64, f64)> = prof.iter().map(|(z, c)| ((z - z0) / d, *c)).collect();
    let fail = |why: String| BedFigures {
        seed,
        spheres: bed.len(),
        bulk_c: Err(why.clone()),
        decay_width: Err(why.clone()),
        coordination: Err(why.clone()),
        surface_rms: Err(why),
        profile: profile.clone(),
    };
    // Provisional bulk (the library's [2 D, top − 2 D]) only to place z₅₀.
    let Some(c_prov) = stats::bulk_packing_fraction(s) else {
        return fail(format!("bed of seed {seed} has no bulk (too thin)"));
    };
    let Some(z50) = highest_at_least(&prof, 0.5 * c_prov) else {
        return fail("no slab reaches half the bulk value".into());
    };
    let (a, b) = (z0 + 2.0 * d, z50 - 3.0 * d);
    if b - a < d {
        return fail(format!(
            "bulk slab [2 D, z₅₀ − 3 D] is {} D thick (< 1 D)",
            fmt((b - a) / d)
        ));
    }
    // Bulk C and its error over whole-D sub-slabs.
    let k = ((b - a) / d).floor().max(1.0) as usize;
    let w = (b - a) / k as f64;
    let subs: Vec<f64> = (0..k)
        .map(|i| {
            let lo = a + i as f64 * w;
            stats::slab_packing_fraction(s, lo, lo + w)
        })
        .collect();
    let c = stats::slab_packing_fraction(s, a, b);
    let bulk_c = Ok(Estimate::new(c, sd(&subs) / (k as f64).sqrt()));
    let decay_width = match (
        highest_at_least(&prof, 0.9 * c),
        highest_at_least(&prof, 0.1 * c),
    ) {
        (Some(z90), Some(z10)) => Ok((z10 - z90) / d),
        _ => Err("the profile never reaches 90 % of the bulk value".into()),
    };
    let counts = stats::contact_counts(s, stats::CONTACT_TOL);
    let inside: Vec<f64> = s
        .centers
        .iter()
        .zip(&counts)
        .filter(|(p, _)| p.z >= a && p.z <= b)
        .map(|(_, &n)| f64::from(n))
        .collect();
    let coordination = if inside.len() >= 2 {
        let m = inside.iter().sum::<f64>() / inside.len() as f64;
        Ok(Estimate::new(m, sd(&inside) / (inside.len() as f64).sqrt()))
    } else {
        Err("fewer than two spheres in the bulk".into())
    };
    BedFigures {
        seed,
        spheres: bed.len(),
        bulk_c,
        decay_width,
        coordination,
        surface_rms: surface_rms(s),
        profile,
    }
}

/// Highest slab centre whose C reaches `level`.
fn highest_at_least(prof: &[(f64, f64)], level: f64) -> Option<f64> {
    prof.iter()
        .rev()
        .find(|(_, c)| *c >= level)
        .map(|(z, _)| *z)
}

fn sd(v: &[f64]) -> f64 {
    let n = v.len() as f64;
    if n < 2.0 {
        return 0.0;
    }
    let m = v.iter().sum::<f64>() / n;
    (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
}

/// Rms of the top surface height (max z + r of the spheres whose centre falls in each D × D
/// column), in D.
fn surface_rms(s: Spheres<'_>) -> Result<f64, String> {
    let d = s.mean_diameter();
    let lo = s.domain.lo();
    let l = s.domain.lengths();
    let (nx, ny) = (
        (l.x / d).floor().max(1.0) as usize,
        (l.y / d).floor().max(1.0) as usize,
    );
    let mut top = vec![f64::NEG_INFINITY; nx * ny];
    for (c, r) in s.centers.iter().zip(s.radii) {
        let i = ((((c.x - lo.x).rem_euclid(l.x)) / l.x * nx as f64) as usize).min(nx - 1);
        let j = ((((c.y - lo.y).rem_euclid(l.y)) / l.y * ny as f64) as usize).min(ny - 1);
        let t = &mut top[j * nx + i];
        *t = t.max(c.z + r);
    }
    if top.iter().any(|t| !t.is_finite()) {
        return Err("an empty D × D column".into());
    }
    Ok(sd(&top) / d)
}

fn judge_3_2(mode: &Mode, _plan: &Plan, _results: &Results) -> Judgement {
    let (l, h) = bed_size(mode);
    let beds: Vec<BedFigures> = bed_seeds(mode)
        .into_iter()
        .map(|s| measure_bed(l, h, s))
        .collect();
    judge_beds(&beds)
}

/// Combines per-bed values of one quantity over seeds (a failed bed fails the quantity).
fn over_beds(
    beds: &[BedFigures],
    f: impl Fn(&BedFigures) -> Result<Estimate, String>,
) -> Result<Estimate, String> {
    let mut v = Vec::new();
    for b in beds {
        match f(b) {
            Ok(e) if e.value.is_finite() => v.push(e),
            Ok(_) => return Err(format!("seed {}: not finite", b.seed)),
            Err(e) => return Err(format!("seed {}: {e}", b.seed)),
        }
    }
    combine(&v).ok_or_else(|| "no beds".into())
}

/// The checks, table and plot of Fig 3.2 from measured beds.
pub fn judge_beds(beds: &[BedFigures]) -> Judgement {
    let c = over_beds(beds, |b| b.bulk_c.clone());
    let w = over_beds(beds, |b| {
        b.decay_width.clone().map(|x| Estimate::new(x, 0.0))
    });
    let z = over_beds(beds, |b| b.coordination.clone());
    let rms = over_beds(beds, |b| {
        b.surface_rms.clone().map(|x| Estimate::new(x, 0.0))
    });
    let checks = vec![
        Check::hard(
            "bulk packing fraction « voisine de 0,60 »",
            "bulk C within 0.60 ± 0.03 at ±2σ (two-sided)",
            in_band("bulk C", c.clone(), 0.57, 0.63),
        ),
        Check::hard(
            "C falls to 0 over « de l'ordre de deux diamètres » at the top",
            "90 % → 10 % width of the top decay in [1, 3] D at ±2σ (two-sided)",
            in_band("decay width / D", w.clone(), 1.0, 3.0),
        ),
        Check::hard(
            "six contacts on average per sphere (JSTAT)",
            "bulk mean coordination within 6.0 ± 0.3 at ±2σ",
            in_band("bulk coordination", z.clone(), 5.7, 6.3),
        ),
        Check::soft(
            "« surface quasi plane »",
            "rms top-surface height over D × D columns below 0.5 D at ±2σ",
            in_band("surface rms / D", rms, 0.0, 0.5),
        ),
    ];
    let mut t = Table::new(&[
        "seed",
        "spheres",
        "bulk C",
        "decay width 90→10 % (D)",
        "bulk coordination",
        "surface rms (D)",
    ]);
    let show = |r: &Result<Estimate, String>| match r {
        Ok(e) => fmt_est(*e),
        Err(e) => format!("— ({e})"),
    };
    let show_f = |r: &Result<f64, String>| match r {
        Ok(x) => fmt(*x),
        Err(e) => format!("— ({e})"),
    };
    for b in beds {
        t.row(vec![
            b.seed.to_string(),
            b.spheres.to_string(),
            show(&b.bulk_c),
            show_f(&b.decay_width),
            show(&b.coordination),
            show_f(&b.surface_rms),
        ]);
    }
    let series: Vec<Series> = beds
        .iter()
        .take(3)
        .map(|b| {
            Series::new(
                format!("seed {}", b.seed),
                b.profile
                    .iter()
                    .map(|&(x, y)| Point::ok(x, Estimate::new(y, 0.0)))
                    .collect(),
            )
        })
        .collect();
    let mut notes = Vec::new();
    if let (Ok(c), Ok(w), Ok(z)) = (&c, &w, &z) {
        notes.push(format!(
            "Over {} beds: bulk C = {}, porosity {}, top decay 90 → 10 % over {} D, {} contacts \
             per bulk sphere.",
            beds.len(),
            fmt_est(*c),
            fmt(1.0 - c.value),
            fmt_est(*w),
            fmt_est(*z)
        ));
    }
    Judgement {
        checks,
        tables: vec![t],
        plots: vec![Plot {
            name: "fig3_2".into(),
            title: "Fig 3.2 — compacity profile of Powell beds (slabs D/10)".into(),
            x_label: "z / D".into(),
            y_label: "compacity C".into(),
            series,
        }],
        notes,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::campaign::Campaign;
    use crate::registry::{Size, evaluate};
    use crate::verdict::Verdict;

    #[test]
    fn smoke_plans_and_judges() {
        let mode = Mode::of(Size::Smoke);
        let figs: Vec<&FigureSpec> = FIGURES.iter().collect();
        let r = evaluate(
            &figs,
            &mode,
            &Campaign::in_memory(1),
            &mut Results::default(),
        )
        .unwrap();
        assert_eq!(r.len(), 1);
        assert_ne!(r[0].verdict, Verdict::NotAttempted);
        assert_eq!(r[0].judgement.checks.len(), 4);
        assert!(r[0].judgement.tables[0].rows.len() == 1);
        // The bed was built: its profile is there.
        assert!(!r[0].judgement.plots[0].series[0].points.is_empty());
    }

    fn bed(c: f64, w: f64, z: f64) -> BedFigures {
        BedFigures {
            seed: 1,
            spheres: 100,
            bulk_c: Ok(Estimate::new(c, 0.003)),
            decay_width: Ok(w),
            coordination: Ok(Estimate::new(z, 0.02)),
            surface_rms: Ok(0.2),
            profile: vec![(0.5, c)],
        }
    }

    #[test]
    fn checks_agree_on_thesis_like_beds_and_disagree_on_wrong_ones() {
        let good: Vec<BedFigures> = [0.598, 0.602, 0.600]
            .iter()
            .zip([1.9, 2.1, 2.0])
            .map(|(&c, w)| bed(c, w, 6.0))
            .collect();
        let j = judge_beds(&good);
        for ch in &j.checks[..3] {
            assert_eq!(
                ch.outcome.verdict,
                Verdict::Agrees,
                "{}",
                ch.outcome.measured
            );
        }
        // Too loose, too sharp a top (the old one-sided check passed this), too few contacts.
        let bad: Vec<BedFigures> = [0.520, 0.522, 0.521]
            .iter()
            .zip([0.30, 0.32, 0.31])
            .map(|(&c, w)| bed(c, w, 4.5))
            .collect();
        let j = judge_beds(&bad);
        for ch in &j.checks[..3] {
            assert_eq!(
                ch.outcome.verdict,
                Verdict::Disagrees,
                "{}",
                ch.outcome.measured
            );
        }
        // A too-wide decay disagrees as well (two-sided).
        let wide: Vec<BedFigures> = (0..3).map(|_| bed(0.60, 4.5, 6.0)).collect();
        assert_eq!(
            judge_beds(&wide).checks[1].outcome.verdict,
            Verdict::Disagrees
        );
    }
}
