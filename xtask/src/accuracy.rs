//! `cargo xtask accuracy [--quick]`: what accuracy costs.
//!
//! Sweeps dt/t_c from 1/10 to 1/400 for every integrator of `tamis-integrate` and every normal
//! law of `tamis-contact` (LSD as printed (3.27), LSD with the max(0, ·) fix (3.33), Hertz
//! (3.21), viscoelastic Hertz (3.22), Walton–Braun (3.34)) on a sphere–plane impact, measures
//! the error in e_n and t_c against each law's closed form (worst over four contact-onset
//! phases within a step), measures the CPU time per contact-step (dt = t_c/100) and per
//! free-flight particle-step of every variant, interleaved, to a ±3 % confidence interval
//! ([`tamis_harness::timing`]), twice (two passes around the sweep), and writes
//! `docs/accuracy/contact.md`, `contact.svg` and `contact-costs.json` (the intervals; a previous
//! one is compared with, [`crate::costs`]). `--quick` (small budget) is a partial run: it writes
//! the same files under `target/xtask/partial/docs/accuracy/` ([`crate::out`]) and leaves the
//! committed ones alone.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use plotters::prelude::*;
use tamis_cli::svg::COLORS;
use tamis_contact::{
    Hertz, Lsd, LsdNoAttraction, NormalLaw, ViscoelasticHertz, WaltonBraun, derive,
};
use tamis_harness::timing::{self, Budget, Estimate, Variant};
use tamis_harness::{Body, ContactModel, Geometry, Impact, Law};
use tamis_integrate::{
    FullStep, Gear, HalfStep, Integrator, Scheme, SchemeVisitor, Stormer, VelocityVerlet,
    with_scheme,
};

use crate::costs::{self, Cell, CostFile, Pass};
use crate::sysinfo;

/// dt = t_c / DIV for each entry.
const DIVS: [f64; 6] = [10.0, 20.0, 50.0, 100.0, 200.0, 400.0];
/// Contact-onset phases per cell ([`Impact::run_phases`]: onset and end of the contact at
/// every phase within a step).
const PHASES: usize = 16;
/// Impact speed, m/s.
const SPEED: f64 = 0.5;
/// Accuracy targets used for the recommendation.
const E_TOL: f64 = 1e-3;
const T_TOL: f64 = 1e-2;

/// One normal law of the sweep with its reference values.
#[derive(Debug, Clone, Copy)]
enum Case {
    Lsd(Lsd),
    LsdFix(LsdNoAttraction),
    Hertz(Hertz),
    ViscoHertz(ViscoelasticHertz<true>),
    WaltonBraun(WaltonBraun),
}

#[derive(Debug, Clone)]
struct CaseInfo {
    case: Case,
    name: &'static str,
    what: String,
    e_ref: f64,
    t_ref: f64,
}

fn body() -> Body {
    Body::of_density(0.5e-3, 7800.0)
}

fn cases() -> Result<Vec<CaseInfo>, String> {
    let b = body();
    let m = b.mass;
    let k = 2e5;
    let e = 0.5;
    let s = |e: tamis_contact::ContactError| e.to_string();
    let lsd = Lsd::from_restitution(e, k, m, derive::Targeting::Thesis).map_err(s)?;
    let fix = LsdNoAttraction::from_restitution(e, k, m, derive::Targeting::Thesis).map_err(s)?;
    let kh = 1.1e11;
    let eff = Impact::normal(Geometry::SpherePlane, b, b, SPEED, 1.0).effective();
    let hertz = Hertz::new(kh).map_err(s)?;
    let visco = ViscoelasticHertz::<true>::new(kh, 2e-6).map_err(s)?;
    let wb = WaltonBraun::from_restitution(k, 0.84).map_err(s)?;
    let t_h = derive::hertz_contact_time(kh, eff.mass, eff.radius, SPEED);
    let mut out = vec![
        CaseInfo {
            case: Case::Lsd(lsd),
            name: "lsd",
            what: format!(
                "LSD as printed (3.27), k_n = {k:e} N/m, e_n = {e} via (3.44); reference (3.32), (3.30)"
            ),
            e_ref: derive::lsd_restitution(k, lsd.nu_n, m),
            t_ref: derive::lsd_contact_time_from_damping(k, lsd.nu_n, m),
        },
        CaseInfo {
            case: Case::LsdFix(fix),
            name: "lsd-fix",
            what: format!(
                "LSD with max(0, ·) (3.33), same k_n and ν_n (thesis targeting); reference Schwager & Pöschel (2007): e = {:.4}, t* = {:.4e} s",
                derive::lsd_no_attraction_restitution(k, fix.nu_n, m),
                derive::lsd_no_attraction_contact_time(k, fix.nu_n, m)
            ),
            e_ref: derive::lsd_no_attraction_restitution(k, fix.nu_n, m),
            t_ref: derive::lsd_no_attraction_contact_time(k, fix.nu_n, m),
        },
        CaseInfo {
            case: Case::Hertz(hertz),
            name: "hertz",
            what: format!(
                "Hertz (3.21), k_n = {kh:e} Pa, elastic; reference e = 1 and the Hertz time {t_h:.4e} s at {SPEED} m/s"
            ),
            e_ref: 1.0,
            t_ref: t_h,
        },
        CaseInfo {
            case: Case::ViscoHertz(visco),
            name: "visco-hertz",
            what: String::new(),
            e_ref: f64::NAN,
            t_ref: f64::NAN,
        },
        CaseInfo {
            case: Case::WaltonBraun(wb),
            name: "walton-braun",
            what: format!(
                "Walton–Braun (3.34), k1 = {k:e} N/m, k2 = k1/0.84² = {:.4e} N/m; reference e = √(k1/k2) = 0.84 and (3.35)",
                wb.k2
            ),
            e_ref: wb.restitution(),
            t_ref: std::f64::consts::FRAC_PI_2 * ((m / wb.k1).sqrt() + (m / wb.k2).sqrt()),
        },
    ];
    // Viscoelastic Hertz has no closed form for e_n or t_c: the reference is a Richardson
    // extrapolation of velocity Verlet (full-step velocity) at t_h/8000 and t_h/16000.
    let run = |div: f64| -> Result<(f64, f64), String> {
        let imp = Impact::normal(Geometry::SpherePlane, b, b, SPEED, t_h / div);
        let r = imp
            .run(VelocityVerlet::<FullStep, false>::new(), Law::normal(visco))
            .map_err(|e| e.to_string())?;
        Ok((r.restitution, r.contact_time))
    };
    let (e1, t1) = run(8000.0)?;
    let (e2, t2) = run(16000.0)?;
    let (e_ref, t_ref) = ((4.0 * e2 - e1) / 3.0, (4.0 * t2 - t1) / 3.0);
    out[3].e_ref = e_ref;
    out[3].t_ref = t_ref;
    out[3].what = format!(
        "viscoelastic Hertz (3.22), k_n = {kh:e} Pa, ζ = 2e-6 s, clamped at 0; reference (no closed form): Richardson-extrapolated velocity Verlet at t/8000, t/16000: e = {e_ref:.6}, t_c = {t_ref:.6e} s"
    );
    Ok(out)
}

/// Errors of one cell: |bias| (phase mean − reference) and worst per-collision error, for
/// e_n (absolute) and t_c (relative).
#[derive(Debug, Clone, Copy, Default)]
struct Err {
    e_bias: f64,
    e_spread: f64,
    t_bias: f64,
    t_spread: f64,
}

/// Results of one (scheme, law) pair.
#[derive(Debug, Clone)]
struct Row {
    scheme: &'static str,
    /// Per DIVS entry.
    errors: Vec<Err>,
    /// CPU ns per contact-step at dt = t_c/100, pass 1.
    cost: Estimate,
}

struct Sweep<'a> {
    info: &'a CaseInfo,
}

impl Sweep<'_> {
    fn run<I: Integrator, N: NormalLaw>(&self, integ: I, law: N) -> Result<Row, String> {
        let b = body();
        let mut errors = Vec::with_capacity(DIVS.len());
        for div in DIVS {
            let imp = Impact::normal(Geometry::SpherePlane, b, b, SPEED, self.info.t_ref / div);
            let st = imp
                .run_phases(integ.clone(), Law::normal(law), PHASES)
                .map_err(|e| format!("{} {} dt = t_c/{div}: {e}", I::NAME, self.info.name))?;
            let (e, t) = (self.info.e_ref, self.info.t_ref);
            errors.push(Err {
                e_bias: st.restitution_bias(e).abs(),
                e_spread: st.restitution_spread(e),
                t_bias: st.contact_time_bias(t).abs(),
                t_spread: st.contact_time_spread(t),
            });
        }
        Ok(Row {
            scheme: I::NAME,
            errors,
            // Filled in from pass 1 of the cost measurement.
            cost: Estimate::from_samples(&[], 0.95, 0.03),
        })
    }
}

impl SchemeVisitor for &Sweep<'_> {
    type Output = Result<Row, String>;
    fn visit<I: Integrator>(self, integ: I) -> Self::Output {
        match self.info.case {
            Case::Lsd(l) => self.run(integ, l),
            Case::LsdFix(l) => self.run(integ, l),
            Case::Hertz(l) => self.run(integ, l),
            Case::ViscoHertz(l) => self.run(integ, l),
            Case::WaltonBraun(l) => self.run(integ, l),
        }
    }
}

/// What a cost variant times: the contact at dt = t_c/100, or a free flight at that dt.
#[derive(Debug, Clone, Copy)]
enum Work {
    Contact,
    FreeFlight,
}

/// Builds one cost variant for a concrete integrator. Not a [`SchemeVisitor`]: a variant owns
/// its integrator beyond the visit, which needs `I: 'static`, a bound `visit` does not give.
struct MakeVariant<'a> {
    info: &'a CaseInfo,
    work: Work,
    batch_cpu: Duration,
}

impl MakeVariant<'_> {
    fn make<I: Integrator + 'static>(&self, integ: I) -> Result<Variant<'static>, String> {
        match self.info.case {
            Case::Lsd(l) => self.with(integ, Law::normal(l)),
            Case::LsdFix(l) => self.with(integ, Law::normal(l)),
            Case::Hertz(l) => self.with(integ, Law::normal(l)),
            Case::ViscoHertz(l) => self.with(integ, Law::normal(l)),
            Case::WaltonBraun(l) => self.with(integ, Law::normal(l)),
        }
    }

    fn with<I: Integrator + 'static, M: ContactModel + Clone + 'static>(
        &self,
        integ: I,
        model: M,
    ) -> Result<Variant<'static>, String> {
        let dt = self.info.t_ref / 100.0;
        match self.work {
            Work::Contact => {
                let imp = Impact::normal(Geometry::SpherePlane, body(), body(), SPEED, dt);
                timing::contact_variant(I::NAME, &imp, integ, model, self.batch_cpu)
            }
            Work::FreeFlight => {
                timing::free_flight_variant(I::NAME, body(), dt, integ, model, self.batch_cpu)
            }
        }
        .map_err(|e| format!("{} {}: {e}", I::NAME, self.info.name))
    }

    /// [`with_scheme`] with `'static` integrators.
    fn scheme(&self, scheme: Scheme) -> Result<Variant<'static>, String> {
        match scheme {
            Scheme::Stormer => self.make(Stormer::<false>::new()),
            Scheme::VelocityVerletHalf => self.make(VelocityVerlet::<HalfStep, false>::new()),
            Scheme::VelocityVerletFull => self.make(VelocityVerlet::<FullStep, false>::new()),
            Scheme::Gear3 => self.make(Gear::<3, false>::new()),
            Scheme::Gear4 => self.make(Gear::<4, false>::new()),
            Scheme::Gear5 => self.make(Gear::<5, false>::new()),
            Scheme::Gear6 => self.make(Gear::<6, false>::new()),
        }
    }
}

/// Group name of the free-flight variants in the cost results.
const FLIGHT: &str = "free-flight";

/// A cost variant's (group, unit of a step).
type Tag = (String, &'static str);

/// All cost variants, with their (group, unit): 5 laws × 7 schemes of contact-steps, then one
/// free flight per scheme (under the first law, which it never evaluates).
fn variants(
    infos: &[CaseInfo],
    batch_cpu: Duration,
) -> Result<(Vec<Variant<'static>>, Vec<Tag>), String> {
    let mut vs = Vec::new();
    let mut tags = Vec::new();
    for info in infos {
        let mk = MakeVariant {
            info,
            work: Work::Contact,
            batch_cpu,
        };
        for sc in Scheme::ALL {
            vs.push(mk.scheme(sc)?);
            tags.push((info.name.to_string(), "contact-step"));
        }
    }
    let mk = MakeVariant {
        info: &infos[0],
        work: Work::FreeFlight,
        batch_cpu,
    };
    for sc in Scheme::ALL {
        vs.push(mk.scheme(sc)?);
        tags.push((FLIGHT.to_string(), "particle-step"));
    }
    Ok((vs, tags))
}

/// One interleaved pass over all variants.
fn cost_pass(vs: &mut [Variant<'static>], tags: &[Tag], budget: &Budget, seed: u64) -> Pass {
    let wall = Instant::now();
    let m = timing::interleaved(vs, budget, seed);
    let cells = vs
        .iter()
        .zip(tags)
        .zip(&m.estimates)
        .map(|((v, (g, unit)), e)| Cell {
            group: g.clone(),
            unit: (*unit).to_string(),
            scheme: v.name.clone(),
            estimate: *e,
        })
        .collect();
    Pass {
        seed,
        rounds: m.rounds,
        cpu_s: m.cpu.as_secs_f64(),
        wall_s: wall.elapsed().as_secs_f64(),
        cells,
    }
}

/// Energy behaviour over 10⁶ steps of the 1-D harmonic oscillator x'' = −x, dt = 0.05:
/// (max |ΔE|/E0, mean ΔE/E0 over the last 10⁵ steps − mean over the first 10⁵).
struct Drift;

impl SchemeVisitor for Drift {
    type Output = (f64, f64);
    fn visit<I: Integrator>(self, mut integ: I) -> (f64, f64) {
        let (dt, n) = (0.05, 1_000_000usize);
        integ.push(-tamis_core::DVec3::X, tamis_core::DVec3::ZERO);
        let mut pos = vec![tamis_core::DVec3::X];
        let mut vel = vec![tamis_core::DVec3::ZERO];
        let mut acc = vec![tamis_core::DVec3::ZERO];
        let (mut max, mut first, mut last) = (0.0f64, 0.0, 0.0);
        for k in 0..n {
            let mut st = tamis_integrate::State::translation(&mut pos, &mut vel);
            integ.predict(&mut st, dt);
            acc[0] = -st.pos[0];
            integ.correct(&mut st, &acc, &[], dt);
            let de = (vel[0].x * vel[0].x + pos[0].x * pos[0].x) - 1.0;
            max = max.max(de.abs());
            if k < n / 10 {
                first += de;
            } else if k >= n - n / 10 {
                last += de;
            }
        }
        (max, (last - first) / (n / 10) as f64)
    }
}

#[derive(clap::Parser, Debug)]
#[command(
    name = "cargo xtask accuracy",
    about = "Error against cost of every contact law x integrator (docs/accuracy/contact.md)",
    after_help = "A --quick run is partial: it writes contact.md, contact.svg and contact-costs.json to \
                  target/xtask/partial/docs/accuracy/ and leaves the committed ones in \
                  docs/accuracy/ as they are."
)]
struct Args {
    /// Small cost budget (wide intervals). Partial run: writes to
    /// target/xtask/partial/docs/accuracy/.
    #[arg(long)]
    quick: bool,
}

/// The folder of `contact.md`, `contact.svg` and `contact-costs.json`: `docs/accuracy`, or its
/// partial mirror for `--quick`, whose wider intervals must not replace the committed ones.
fn docs_dir(root: &Path, quick: bool) -> PathBuf {
    crate::out::report_path(root, "docs/accuracy", quick)
}

/// Runs the command.
pub fn run(args: &[String]) -> Result<(), String> {
    let Args { quick } = crate::out::parse_or_exit("cargo xtask accuracy", args);
    // Timings mean something only in an optimised build: `cargo xtask` runs the dev profile,
    // so re-run this command once under `--release` (same target dir).
    if cfg!(debug_assertions) && std::env::var_os("TAMIS_XTASK_RELEASE").is_none() {
        let root = crate::out::workspace_root();
        eprintln!("xtask accuracy: re-running with --release for meaningful timings");
        let status =
            std::process::Command::new(std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into()))
                .current_dir(&root)
                .args([
                    "run",
                    "--release",
                    "--quiet",
                    "--package",
                    "xtask",
                    "--",
                    "accuracy",
                ])
                .args(args)
                .env("TAMIS_XTASK_RELEASE", "1")
                .status()
                .map_err(|e| format!("could not run cargo --release: {e}"))?;
        return if status.success() {
            Ok(())
        } else {
            Err(format!("release run failed: {status}"))
        };
    }
    let started = Instant::now();
    let root = crate::out::workspace_root();
    let dir = docs_dir(&root, quick);
    let json = dir.join("contact-costs.json");
    // Read before anything is written: the comparison is with the previous invocation.
    let previous: Option<CostFile> = std::fs::read_to_string(&json)
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok());
    let (date, commit, machine) = (
        sysinfo::now_utc(),
        sysinfo::git_commit_in(&root),
        sysinfo::cpu_model(),
    );
    let load_before = sysinfo::load_avg();
    let (budget, batch_cpu) = if quick {
        (
            Budget {
                min_rounds: 3,
                max_rounds: 20,
                max_cpu: Duration::from_secs(4),
                ..Budget::default()
            },
            Duration::from_millis(1),
        )
    } else {
        (
            // At least 120 rounds: the ±3 % target alone stops after a few dozen, with intervals
            // too wide to order schemes a few % apart the same way twice.
            Budget {
                min_rounds: 120,
                max_rounds: 2000,
                max_cpu: Duration::from_secs(100),
                ..Budget::default()
            },
            Duration::from_millis(4),
        )
    };
    let infos = cases()?;
    let (mut vs, tags) = variants(&infos, batch_cpu)?;
    eprintln!(
        "xtask accuracy: cost pass 1 ({} variants, interleaved)",
        vs.len()
    );
    let pass1 = cost_pass(&mut vs, &tags, &budget, 1);
    eprintln!(
        "  {} rounds, {:.0} s CPU, {:.0} s wall",
        pass1.rounds, pass1.cpu_s, pass1.wall_s
    );
    // The accuracy sweep runs between the two passes, so that they are apart in time.
    let mut table: Vec<(CaseInfo, Vec<Row>)> = Vec::new();
    for info in &infos {
        let sweep = Sweep { info };
        let mut rows = Vec::new();
        for scheme in Scheme::ALL {
            let mut row = with_scheme::<false, _>(scheme, &sweep)?;
            if let Some(c) = pass1
                .cells
                .iter()
                .find(|c| c.group == info.name && c.scheme == row.scheme)
            {
                row.cost = c.estimate;
            }
            eprintln!(
                "{:13} {:8} {:>24} ns/contact-step  |Δe| at t_c/100 = {:.2e}",
                info.name,
                row.scheme,
                costs::cell_text(&row.cost),
                row.errors[3].e_bias
            );
            rows.push(row);
        }
        table.push((info.clone(), rows));
    }
    let drift: Vec<(&'static str, (f64, f64))> = Scheme::ALL
        .iter()
        .map(|&sc| (sc.name(), with_scheme::<false, _>(sc, Drift)))
        .collect();
    eprintln!("xtask accuracy: cost pass 2 (another order)");
    let pass2 = cost_pass(&mut vs, &tags, &budget, 2);
    eprintln!(
        "  {} rounds, {:.0} s CPU, {:.0} s wall",
        pass2.rounds, pass2.cpu_s, pass2.wall_s
    );
    let file = CostFile {
        date,
        commit,
        machine,
        load_before,
        load_after: sysinfo::load_avg(),
        quick,
        batch_cpu_ms: batch_cpu.as_secs_f64() * 1e3,
        budget,
        passes: vec![pass1, pass2],
    };
    if quick {
        crate::out::announce_partial("accuracy --quick", &dir);
    }
    std::fs::create_dir_all(&dir).map_err(|e| format!("creating {}: {e}", dir.display()))?;
    let md = dir.join("contact.md");
    let svg = dir.join("contact.svg");
    let text = markdown(&table, &drift, &file, previous.as_ref(), started.elapsed());
    std::fs::write(&md, text).map_err(|e| format!("writing {}: {e}", md.display()))?;
    let body = serde_json::to_string_pretty(&file).map_err(|e| e.to_string())?;
    std::fs::write(&json, body + "\n").map_err(|e| format!("writing {}: {e}", json.display()))?;
    plot(&svg, &table)?;
    println!("wrote {}", md.display());
    println!("wrote {}", svg.display());
    println!("wrote {}", json.display());
    Ok(())
}

/// Largest dt/t_c (smallest DIV) at which `row`'s biases meet both tolerances at that step
/// and every smaller one.
fn largest_ok(row: &Row) -> Option<usize> {
    (0..DIVS.len()).find(|&i| {
        row.errors[i..]
            .iter()
            .all(|e| e.e_bias <= E_TOL && e.t_bias <= T_TOL)
    })
}

fn markdown(
    table: &[(CaseInfo, Vec<Row>)],
    drift: &[(&str, (f64, f64))],
    file: &CostFile,
    previous: Option<&CostFile>,
    elapsed: Duration,
) -> String {
    let quick = file.quick;
    let (p1, p2) = (&file.passes[0], &file.passes[1]);
    let mut s = String::new();
    let _ = writeln!(s, "# What contact accuracy costs\n");
    let _ = writeln!(
        s,
        "Generated by `cargo xtask accuracy{}` (`xtask/src/accuracy.rs`, over `tamis-harness`, `tamis-integrate`, \
         `tamis-contact`); do not edit by hand.\n",
        if quick { " --quick" } else { "" }
    );
    let _ = writeln!(
        s,
        "- date: {}\n- machine: {}\n- load average (1, 5, 15 min): {} before, {} after\n- commit: `{}`\n",
        file.date, file.machine, file.load_before, file.load_after, file.commit
    );
    let _ = writeln!(s, "## Set-up\n");
    let _ = writeln!(
        s,
        "A steel sphere (R = 0.5 mm, ρ = 7800 kg/m³, m = {:.4e} kg) hits a fixed plane normally at {SPEED} m/s \
         (sphere–plane, m_ij = m, no gravity). For each scheme and dt ≈ t_c/N, N ∈ {{10, 20, 50, 100, 200, 400}}, the \
         impact is run {PHASES} times (`Impact::run_phases`): the contact onset at phases (k + ½)/{PHASES} of a step and \
         t_c/dt shifted by a fraction in [0, 1), so that both ends of the contact fall at every phase within a step, as in \
         a real simulation. Reported per cell:\n\n\
         - **bias**: |mean over the runs − reference| (e_n absolute, t_c relative) — the systematic error a scene sees;\n\
         - **spread**: the worst single-collision error max |value − reference|.\n\n\
         Why both: a dashpot makes the force jump at the onset (by ν_n v_0 for the LSD) and, for the LSD as printed, at the \
         end. A jump inside a step is an O(dt) impulse error whose sign depends on the phase, so every scheme, whatever its \
         order, has a per-collision spread that is first order in dt (see the tables); it mostly averages \
         out, leaving the bias. With t_c/dt an exact integer the onset and end errors of the LSD as printed cancel and hide \
         the spread, which is why the sweep shifts t_c/dt.\n\n\
         The plot's x-axis is **ns per contact** = mean CPU ns per contact-step (pass 1) × N.\n",
        body().mass,
    );
    let bud = &file.budget;
    let _ = writeln!(
        s,
        "Cost: **CPU ns per step** (the thread's CPU time, `tamis_harness::timing::thread_cpu_time`, so that time \
         slices given to other processes do not count), built with `--release`, for two kinds of step:\n\n\
         - **contact-step**: predict + contact force + correct of the two-body system over one whole contact at \
           dt = t_c/100, replayed from the onset, for every law × scheme ({} variants);\n\
         - **particle-step** in free flight: the same loop with the sphere falling under gravity 1 m above the plane \
           (predict, an overlap test that finds no contact, correct), {} steps per flight, one variant per scheme.\n\n\
         All {} variants are measured together in rounds: each round runs one batch (≈ {} ms of CPU) of every variant, \
         in an order shuffled every round (fixed seed per pass), so that a slow drift of the machine falls on all \
         variants alike. Rounds go on until every variant's {:.0} % confidence interval of the mean (Student t over \
         batches) is within ±{:.0} % of its mean, after at least {} rounds, or until {} rounds or {:.0} s of CPU. A † marks \
         an interval that did not reach ±{:.0} %. The whole measurement is done twice (**pass 1** before the accuracy \
         sweep, **pass 2** after it, with another round order): orderings are claimed from pass 1, only where two \
         intervals are disjoint, and checked in pass 2.\n",
        p1.cells.iter().filter(|c| c.unit == "contact-step").count(),
        timing::FLIGHT_STEPS,
        p1.cells.len(),
        file.batch_cpu_ms,
        bud.confidence * 100.0,
        bud.rel_half_width * 100.0,
        bud.min_rounds,
        bud.max_rounds,
        bud.max_cpu.as_secs_f64(),
        bud.rel_half_width * 100.0,
    );
    let _ = writeln!(s, "Laws (all frictionless, `Law::normal`):\n");
    for (info, _) in table {
        let _ = writeln!(s, "- `{}`: {}", info.name, info.what);
    }
    let _ = writeln!(
        s,
        "\nSchemes (`tamis_integrate`): `stormer` — (3.51) with (3.52), forces see v ≈ (x_n − x_{{n−1}})/dt + a_{{n−1}}dt/2; \
         `vv-half` — velocity Verlet handing v(t+dt/2) to the forces; `vv-full` — velocity Verlet with v(t)+a(t)dt \
         (algebraically the same trajectory as `stormer`); `gearK` — Gear predictor–corrector with K values, forces see \
         the predicted velocity r'^p.\n"
    );

    let reached = |p: &Pass| p.cells.iter().filter(|c| c.estimate.reached).count();
    let _ = writeln!(
        s,
        "## Cost: CPU ns per step, mean ± 95 % half-width (n batches)\n"
    );
    for (name, p) in [("pass 1", p1), ("pass 2", p2)] {
        let _ = writeln!(
            s,
            "{name}: {} rounds, {:.1} s of CPU in the timed batches, {:.1} s of wall time; {} of {} intervals within ±{:.0} %.\n",
            p.rounds,
            p.cpu_s,
            p.wall_s,
            reached(p),
            p.cells.len(),
            file.budget.rel_half_width * 100.0
        );
    }
    for (name, p) in [("pass 1", p1), ("pass 2", p2)] {
        let _ = writeln!(s, "### ns per contact-step at dt = t_c/100, {name}\n");
        let _ = write!(s, "| scheme |");
        for (info, _) in table {
            let _ = write!(s, " {} |", info.name);
        }
        let _ = write!(s, "\n|---|");
        for _ in table {
            let _ = write!(s, "---|");
        }
        let _ = writeln!(s);
        for scheme in Scheme::ALL {
            let _ = write!(s, "| {} |", scheme.name());
            for (info, _) in table {
                let e = p
                    .cells
                    .iter()
                    .find(|c| c.group == info.name && c.scheme == scheme.name());
                let _ = write!(
                    s,
                    " {} |",
                    e.map_or("—".into(), |c| costs::cell_text(&c.estimate))
                );
            }
            let _ = writeln!(s);
        }
        let _ = writeln!(s);
    }
    let _ = writeln!(
        s,
        "### ns per particle-step in free flight\n\n| scheme | pass 1 | pass 2 |\n|---|---|---|"
    );
    for scheme in Scheme::ALL {
        let get = |p: &Pass| {
            p.cells
                .iter()
                .find(|c| c.group == FLIGHT && c.scheme == scheme.name())
                .map_or("—".into(), |c| costs::cell_text(&c.estimate))
        };
        let _ = writeln!(s, "| {} | {} | {} |", scheme.name(), get(p1), get(p2));
    }
    let _ = writeln!(
        s,
        "\n## Orderings\n\nWithin each group (a law's contact-steps, or the free-flight particle-steps), a scheme is \
         called faster than another only where its **envelope** (the smallest interval holding its intervals of both \
         passes, so that a drift between the passes counts against the claim) lies wholly below the other's; every \
         other pair is indistinguishable. Schemes sorted by their pass-1 mean, pass-1 intervals shown."
    );
    let claimed = costs::claims_all(&[p1, p2]);
    let _ = writeln!(s, "{}", costs::ordering_tables(&[p1, p2]));
    let _ = writeln!(s, "### Between the passes\n");
    let (text, _, _) = costs::check_section(&costs::claims(p1), p1, &[p2], "pass 1", "pass 2");
    let _ = writeln!(
        s,
        "{text}An ordering is claimed above only where the envelopes of both passes are disjoint: {} orderings are.\n",
        claimed.len()
    );
    let _ = writeln!(s, "### Across invocations\n");
    match previous {
        None => {
            let _ = writeln!(
                s,
                "No `contact-costs.json` existed when this invocation started: nothing to compare with yet. The next \
                 invocation compares its orderings with this one's.\n"
            );
        }
        Some(prev) if prev.passes.len() < 2 => {
            let _ = writeln!(
                s,
                "The previous `contact-costs.json` holds {} pass(es), not two: nothing to compare with.\n",
                prev.passes.len()
            );
        }
        Some(prev) => {
            let (q1, q2) = (&prev.passes[0], &prev.passes[1]);
            let _ = writeln!(
                s,
                "Previous invocation: {} at commit `{}` on {} (load {} before, {} after).\n",
                prev.date, prev.commit, prev.machine, prev.load_before, prev.load_after
            );
            let (text, _, _) = costs::check_section(
                &claimed,
                p1,
                &[q1, q2],
                "this invocation",
                "both passes of the previous one",
            );
            let _ = writeln!(s, "{text}");
            let (text, _, _) = costs::check_section(
                &costs::claims_all(&[q1, q2]),
                q1,
                &[p1, p2],
                "the previous invocation",
                "both passes of this one",
            );
            let _ = writeln!(s, "{text}");
        }
    }

    for (info, rows) in table {
        for (what, pick) in [
            ("e_n: bias / spread", 0usize),
            ("t_c (relative): bias / spread", 1usize),
        ] {
            let _ = writeln!(
                s,
                "\n## `{}` — {what} (e_ref = {:.6}, t_ref = {:.6e} s)\n",
                info.name, info.e_ref, info.t_ref
            );
            let _ = write!(s, "| scheme |");
            for d in DIVS {
                let _ = write!(s, " t_c/{d} |");
            }
            let _ = write!(s, "\n|---|");
            for _ in DIVS {
                let _ = write!(s, "---|");
            }
            let _ = writeln!(s);
            for row in rows {
                let _ = write!(s, "| {} |", row.scheme);
                for e in &row.errors {
                    let (b, w) = if pick == 0 {
                        (e.e_bias, e.e_spread)
                    } else {
                        (e.t_bias, e.t_spread)
                    };
                    let _ = write!(s, " {b:.1e} / {w:.1e} |");
                }
                let _ = writeln!(s);
            }
        }
    }

    let _ = writeln!(
        s,
        "\n## Largest step whose bias meets |Δe_n| ≤ {E_TOL:e} and |Δt_c|/t_c ≤ {T_TOL:e} (there and at every smaller step)\n"
    );
    let _ = write!(s, "| scheme |");
    for (info, _) in table {
        let _ = write!(s, " {} |", info.name);
    }
    let _ = writeln!(
        s,
        " all laws | ns per contact there (median ns/step over laws × N) |"
    );
    let _ = write!(s, "|---|");
    for _ in table {
        let _ = write!(s, "---|");
    }
    let _ = writeln!(s, "---|---|");
    let mut best: Option<(f64, &'static str, f64)> = None;
    for (k, scheme) in Scheme::ALL.iter().enumerate() {
        let _ = write!(s, "| {} |", scheme.name());
        let mut all = Some(0usize);
        for (_, rows) in table {
            match largest_ok(&rows[k]) {
                Some(i) => {
                    let _ = write!(s, " t_c/{} |", DIVS[i]);
                    all = all.map(|a| a.max(i));
                }
                None => {
                    let _ = write!(s, " — |");
                    all = None;
                }
            }
        }
        match all {
            Some(i) => {
                let mut ns: Vec<f64> = table.iter().map(|(_, rows)| rows[k].cost.mean_ns).collect();
                ns.sort_by(f64::total_cmp);
                let cost = ns[ns.len() / 2] * DIVS[i];
                let _ = writeln!(s, " t_c/{} | {cost:.0} |", DIVS[i]);
                if best.is_none_or(|b| cost < b.0) {
                    best = Some((cost, scheme.name(), DIVS[i]));
                }
            }
            None => {
                let _ = writeln!(s, " — | — |");
            }
        }
    }
    let default = Scheme::DEFAULT.name();
    let k_def = Scheme::ALL
        .iter()
        .position(|s| *s == Scheme::DEFAULT)
        .unwrap_or(0);
    let worst = |k: usize, i: usize| {
        table
            .iter()
            .map(|(_, rows)| rows[k].errors[i])
            .fold(Err::default(), |a, b| Err {
                e_bias: a.e_bias.max(b.e_bias),
                e_spread: a.e_spread.max(b.e_spread),
                t_bias: a.t_bias.max(b.t_bias),
                t_spread: a.t_spread.max(b.t_spread),
            })
    };
    let d100 = worst(k_def, 3);
    let d10 = worst(k_def, 0);
    let k_st = Scheme::ALL
        .iter()
        .position(|s| *s == Scheme::Stormer)
        .unwrap_or(0);
    let k_vh = Scheme::ALL
        .iter()
        .position(|s| *s == Scheme::VelocityVerletHalf)
        .unwrap_or(0);
    let (s100, s10, vh100) = (worst(k_st, 3), worst(k_st, 0), worst(k_vh, 3));
    let k_g6 = Scheme::ALL
        .iter()
        .position(|s| *s == Scheme::Gear6)
        .unwrap_or(0);
    let g6_10 = worst(k_g6, 0);
    // The LSD as printed is the first case.
    let lsd = &table[0].1;
    let (lsd_def10, lsd_st10) = (lsd[k_def].errors[0].e_bias, lsd[k_st].errors[0].e_bias);
    let spreads: Vec<f64> = lsd.iter().map(|r| r.errors[3].e_spread).collect();
    let (sp_lo, sp_hi) = spreads
        .iter()
        .fold((f64::INFINITY, 0.0f64), |a, &x| (a.0.min(x), a.1.max(x)));
    // How scheme `a` compares with `b` in both passes, counted over the groups given.
    let claimed = costs::claims_all(&[p1, p2]);
    let versus = |a: &str, b: &str, groups: &[&str]| {
        let (mut f, mut i, mut w) = (0, 0, 0);
        for g in groups {
            let holds = |x: &str, y: &str| {
                claimed
                    .iter()
                    .any(|c| c.group == *g && c.faster == x && c.slower == y)
            };
            if holds(a, b) {
                f += 1;
            } else if holds(b, a) {
                w += 1;
            } else {
                i += 1;
            }
        }
        format!(
            "`{a}` against `{b}`: faster in {f}, indistinguishable in {i}, slower in {w} of {} (both passes)",
            f + i + w
        )
    };
    let laws: Vec<&str> = table.iter().map(|(info, _)| info.name).collect();
    let gear_cost = format!(
        "{}; {}",
        versus("gear4", "gear5", &laws),
        versus("gear4", "gear6", &laws)
    );
    let flight_cost = [Scheme::Stormer, Scheme::VelocityVerletFull, Scheme::Gear5]
        .iter()
        .map(|sc| versus(default, sc.name(), &[FLIGHT]))
        .collect::<Vec<_>>()
        .join("; ");
    let _ = writeln!(s, "\n## Engine default\n");
    if let Some((cost, name, div)) = best {
        let _ = writeln!(
            s,
            "Cheapest scheme per contact whose bias meets both targets for every law: `{name}` at dt = t_c/{div} \
             (≈ {cost:.0} ns per contact in this measurement)."
        );
    }
    let _ = writeln!(
        s,
        "\nThe engine default is **`{default}` at dt = t_c/100** (`tamis_integrate::EngineDefault`, `Scheme::DEFAULT`; \
         t_c/100 is the thesis's step, §3.5.3, and keeps a factor 2 of margin on the cheapest step above). Over the five \
         laws, at t_c/100 its worst bias is |Δe_n| = {:.1e} and |Δt_c|/t_c = {:.1e} (worst single collision {:.1e} and \
         {:.1e}); at t_c/10, {:.1e} and {:.1e}. For comparison `stormer` has {:.1e} / {:.1e} at t_c/100 and {:.1e} / {:.1e} \
         at t_c/10, and `vv-half` {:.1e} / {:.1e} at t_c/100. Why:\n\n\
         - the dashpot needs a good force-time velocity: `vv-half` hands it v(t+dt/2) and its e_n bias at t_c/100 is \
           {:.1e}, above the 1e-3 target; its t_c bias is {:.1e};\n\
         - the Gear predicted velocity is better than the Verlet extrapolation at coarse steps: on the LSD as printed the \
           e_n bias at t_c/10 is {:.1e} for `{default}` against {:.1e} for `stormer`; K = 4, 5 and 6 all meet both \
           targets for every law from t_c/50 on; per contact-step (over the five laws) {gear_cost};\n\
         - K = 5 and 6 gain nothing at t_c/100 (the contact onset caps every Gear scheme's order, Tuley et al. 2010; \
           Danby et al. 2013) and misbehave at t_c/10 with strong damping (`gear6` worst bias there: {:.1e} in e_n, \
           {:.1e} in t_c);\n\
         - cost: see the orderings above (per free-flight particle-step: {flight_cost}). Gear keeps four extra \
           vectors per particle (a `[DVec3; 4]` whatever K), velocity Verlet and Störmer one;\n\
         - the per-collision spread at t_c/100 on the LSD is {:.1e}–{:.1e} in e_n whatever the scheme: it comes from the \
           force jump at the onset and is first order in dt, so only a smaller step (or an onset-aware force treatment) \
           reduces it;\n\
         - Gear with K ≥ 4 is not symplectic (energy-drift table below and test, `crates/harness/tests/integrators_energy.rs`): for long elastic \
           runs choose `stormer`.\n",
        d100.e_bias,
        d100.t_bias,
        d100.e_spread,
        d100.t_spread,
        d10.e_bias,
        d10.t_bias,
        s100.e_bias,
        s100.t_bias,
        s10.e_bias,
        s10.t_bias,
        vh100.e_bias,
        vh100.t_bias,
        vh100.e_bias,
        vh100.t_bias,
        lsd_def10,
        lsd_st10,
        g6_10.e_bias,
        g6_10.t_bias,
        sp_lo,
        sp_hi
    );
    let _ = writeln!(
        s,
        "## Energy drift over 10⁶ steps\n\nHarmonic oscillator x'' = −x, dt = 0.05 (≈ 126 steps per period, 8000 periods), \
         energy from the scheme's velocity column. Verlet schemes are symplectic: a bounded O(dt²) oscillation and no \
         secular drift. Gear with K = 3 is velocity Verlet in disguise for a velocity-independent force; K ≥ 4 is not \
         symplectic and drifts (the same run is a test in `crates/harness/tests/integrators_energy.rs`).\n\n\
         | scheme | max \\|ΔE\\|/E₀ | secular drift (last 10⁵ − first 10⁵ steps) |\n|---|---|---|"
    );
    for (name, (max, d)) in drift {
        let _ = writeln!(s, "| {name} | {max:.2e} | {d:+.2e} |");
    }
    let _ = writeln!(
        s,
        "\n## Regenerate\n\n```\ncargo xtask accuracy          # re-runs itself with --release\n\
         cargo xtask accuracy --quick  # small cost budget, written under target/xtask/partial/\n```\n\n\
         This invocation took {:.0} s of wall time after the build. It also wrote `contact-costs.json` (both passes' \
         intervals), which the next invocation compares its orderings with.\n",
        elapsed.as_secs_f64()
    );
    let _ = writeln!(s, "![error against cost](contact.svg)\n");
    s
}

fn plot(path: &Path, table: &[(CaseInfo, Vec<Row>)]) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| format!("plot {}: {e}", path.display());
    let root = SVGBackend::new(path, (1800, 1050)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let root = root
        .titled(
            "Contact accuracy vs cost: error against ns per contact (points: dt = t_c/10 ... t_c/400)",
            ("sans-serif", 20),
        )
        .map_err(|e| err(&e))?;
    let panels = root.split_evenly((3, table.len()));
    let floor = 1e-12;
    let rows_what = ["|bias e_n|", "max |Δe_n|", "max |Δt_c|/t_c"];
    for (col, (info, rows)) in table.iter().enumerate() {
        for (row_i, what) in rows_what.iter().enumerate() {
            let area = &panels[row_i * table.len() + col];
            let pts: Vec<Vec<(f64, f64)>> = rows
                .iter()
                .map(|r| {
                    DIVS.iter()
                        .zip(&r.errors)
                        .map(|(d, e)| {
                            let y = match row_i {
                                0 => e.e_bias,
                                1 => e.e_spread,
                                _ => e.t_spread,
                            };
                            (r.cost.mean_ns * d, y.max(floor))
                        })
                        .collect()
                })
                .collect();
            let (x0, x1) = pts
                .iter()
                .flatten()
                .fold((f64::INFINITY, 0.0f64), |a, p| (a.0.min(p.0), a.1.max(p.0)));
            let (y0, y1) = pts
                .iter()
                .flatten()
                .fold((f64::INFINITY, 0.0f64), |a, p| (a.0.min(p.1), a.1.max(p.1)));
            let mut chart = ChartBuilder::on(area)
                .caption(format!("{}: {what}", info.name), ("sans-serif", 15))
                .margin(8)
                .x_label_area_size(32)
                .y_label_area_size(52)
                .build_cartesian_2d(
                    (x0 / 1.5..x1 * 1.5).log_scale(),
                    (y0 / 3.0..(y1 * 3.0).max(y0 * 10.0)).log_scale(),
                )
                .map_err(|e| err(&e))?;
            chart
                .configure_mesh()
                .x_desc("ns per contact")
                .y_desc(*what)
                .x_labels(5)
                .y_labels(6)
                .x_label_formatter(&|v| format!("{v:.0e}"))
                .y_label_formatter(&|v| format!("{v:.0e}"))
                .draw()
                .map_err(|e| err(&e))?;
            for (k, (r, p)) in rows.iter().zip(&pts).enumerate() {
                let c = COLORS[k % COLORS.len()];
                let series = chart
                    .draw_series(LineSeries::new(p.clone(), c.stroke_width(2)))
                    .map_err(|e| err(&e))?;
                if row_i == 0 && col == 0 {
                    series.label(r.scheme).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
                    });
                }
                chart
                    .draw_series(p.iter().map(|&q| Circle::new(q, 3, c.filled())))
                    .map_err(|e| err(&e))?;
            }
            if row_i == 0 && col == 0 {
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.8))
                    .border_style(BLACK)
                    .position(SeriesLabelPosition::LowerLeft)
                    .draw()
                    .map_err(|e| err(&e))?;
            }
        }
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quick_writes_beside_the_committed_report_never_over_it() {
        let root = Path::new("ws");
        assert_eq!(docs_dir(root, false), root.join("docs/accuracy"));
        let partial = docs_dir(root, true);
        assert_ne!(partial, docs_dir(root, false));
        assert!(
            !partial.starts_with(root.join("docs")),
            "{}",
            partial.display()
        );
    }
}
