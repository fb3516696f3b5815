//! Packing and geometry: Fig 3.2 (packing-fraction profile of a Powell bed, with JSTAT's
//! ≈ 6 contacts per sphere) and the geometric constants of §1.3 (Φ_a, Φ_b, V_p, N_p/N).

use tamis_analysis::geometry::{crowding_number, omega, phi_a, phi_b, pore_volume};
use tamis_packing::stats::{self, Spheres};
use tamis_packing::{PowellParams, generate};

use super::Ctx;
use super::plot::{self, Axes, Series};
use super::report::{Check, Figure, Table, Verdict};
use super::scene::BED_D;
use super::trend::close;

/// Fig 3.2: C(z) of a Powell bed; bulk ≈ 0.60, ≈ 6 contacts, decay to 0 over ≈ 2 D at the top.
pub fn fig3_2(ctx: &mut Ctx) -> Result<Figure, String> {
    let n = ctx.pick(20_000, 70_000);
    let p = PowellParams::cubic(n, BED_D).with_seed(ctx.seed);
    let bed = generate(&p).map_err(|e| e.to_string())?;
    let view = Spheres::from(&bed);
    let s = stats::summarize(view);
    let dz = 0.1 * BED_D;
    let prof = stats::profile(view, dz);
    let l = bed.domain.lengths();
    let mut fig = Figure::new(
        "fig3_2",
        "packing-fraction profile of a Powell bed (Fig 3.2)",
        format!(
            "`tamis_packing::generate`: {} spheres requested, {} placed, D = 16 mm, 5 % uniform \
             dispersion, base {:.1} D × {:.1} D periodic, seed {}; profile in bins of D/10 \
             (`stats::profile`), bulk = [2 D, top − 2 D].",
            n,
            bed.len(),
            l.x / BED_D,
            l.y / BED_D,
            ctx.seed
        ),
    );
    let phi = s.packing_fraction_bulk.unwrap_or(f64::NAN);
    fig.checks.push(close(
        "bulk packing fraction ≈ 0.60",
        phi,
        0.60,
        0.02,
        "bulk C",
    ));
    fig.checks.push(close(
        "≈ 6 contacts per sphere (JSTAT)",
        s.mean_coordination_bulk.unwrap_or(f64::NAN),
        6.0,
        0.3,
        "bulk coordination",
    ));
    let width = s.surface_decay_width_over_d.unwrap_or(f64::NAN);
    fig.checks.push(Check {
        expectation: "C falls from the bulk value to 0 within ≈ 2 D of the top".into(),
        measured: format!(
            "C < 95 % of bulk only in the last {width:.2} D; half the bulk value {:.2} D below \
             the top",
            s.surface_half_depth_over_d.unwrap_or(f64::NAN)
        ),
        verdict: if !width.is_finite() {
            Verdict::Missing
        } else if width <= 2.5 {
            Verdict::Yes
        } else {
            Verdict::No
        },
    });
    let top = bed.top();
    let mut t = Table::new(&["depth below top / D", "C"]);
    for (z, c) in prof.iter().rev().step_by(5).take(12) {
        t.row(vec![format!("{:.2}", (top - z) / BED_D), format!("{c:.4}")]);
    }
    fig.table = t;
    fig.notes.push(format!(
        "Bulk porosity {:.4}; coordination over all spheres (surface included) {:.3}; max \
         overlap {:.1e} D.",
        s.porosity_bulk.unwrap_or(f64::NAN),
        s.mean_coordination_all,
        s.max_overlap_over_d
    ));
    fig.notes.push(
        "The thesis' inset shows a decay over ≈ 2 D; this bed's surface is sharper (lowest-site \
         deposition gives an almost flat top), which is within the statement but not equal to it."
            .into(),
    );
    let name = "fig3_2.svg";
    plot::xy(
        &ctx.out.join(name),
        &Axes::new(
            format!("Fig 3.2 — packing fraction profile, {} spheres", bed.len()),
            "z / D",
            "packing fraction C",
        ),
        &[
            Series::curve(
                "C(z), bins D/10",
                prof.iter().map(|(z, c)| (z / BED_D, *c)).collect(),
            ),
            Series::curve(
                format!("bulk {phi:.3}"),
                vec![(0.0, phi), (top / BED_D, phi)],
            ),
        ],
    )?;
    fig.plots.push(name.into());
    Ok(fig)
}

/// The geometric constants of §1.3 against values evaluated independently from their closed forms.
pub fn geometry(_ctx: &mut Ctx) -> Result<Figure, String> {
    let mut fig = Figure::new(
        "geometry",
        "trapping thresholds and crowding number (§1.3, (1.9), (1.10))",
        "`tamis_analysis::geometry` against check values evaluated from the closed forms of \
         Lominé 2007 §1.3.2.",
    );
    let s = |e: tamis_analysis::AnalysisError| e.to_string();
    let np = |ratio: f64| crowding_number(1.0, BED_D / ratio, BED_D);
    let rows: Vec<(&str, f64, f64, f64)> = vec![
        ("Φ_a = (2/√3 − 1)⁻¹ (1.9)", phi_a(), 6.4641, 1e-4),
        ("Φ_b = (√(3/2) − 1)⁻¹ (1.10)", phi_b(), 4.4495, 1e-4),
        ("Ω = 3 arccos(1/3) − π", omega(), 0.551286, 1e-6),
        (
            "V_p / D³",
            pore_volume(BED_D).map_err(s)? / BED_D.powi(3),
            0.0166209,
            1e-7,
        ),
        ("N_p / N at D/d = 10", np(10.0).map_err(s)?, 0.0315024, 1e-7),
        (
            "N_p / N at D/d = 16",
            np(16.0).map_err(s)?,
            0.00769101,
            1e-8,
        ),
    ];
    let mut t = Table::new(&["quantity", "tamis", "check value", "agrees"]);
    for (what, got, want, tol) in rows {
        let c = close(what, got, want, tol, what);
        t.row(vec![
            what.into(),
            format!("{got:.8}"),
            format!("{want}"),
            if c.verdict == Verdict::Yes {
                "yes"
            } else {
                "**no**"
            }
            .into(),
        ]);
        fig.checks.push(c);
    }
    fig.table = t;
    Ok(fig)
}
