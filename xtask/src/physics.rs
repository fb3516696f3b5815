//! `cargo xtask peers --physics [--skip-liggghts] [--only two-body]`: the soft engine against
//! LIGGGHTS 3.8 on identical set-ups (`tamis::peers`), written into the "Physics" section of
//! `docs/peers.md`.
//!
//! - two-body: every case of `tamis::peers::two_body::cases()`; its deck and data file are
//!   written to `docs/peers/two_body/`, LIGGGHTS runs them in `target/peers-physics/`, and its
//!   outcomes are kept in `docs/peers/two_body/liggghts.json` (read back with
//!   `--skip-liggghts`, and by the tests). tamis runs each case with the thesis's conventions
//!   and with LIGGGHTS's.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use tamis::contact::Conventions;
use tamis::peers::scene::{self, Arrivals, Variant};
use tamis::peers::two_body::{self, Case, Deviation, Outcome};

/// Folder of the committed decks and peer results.
pub fn two_body_dir(root: &Path) -> PathBuf {
    root.join("docs/peers/two_body")
}

/// LIGGGHTS's outcomes, by case name, as committed.
pub const LIGGGHTS_JSON: &str = "liggghts.json";

struct Opts {
    skip_liggghts: bool,
    reuse_tamis: bool,
    only: Option<String>,
    variants: Option<Vec<String>>,
    report: bool,
    tamis_only: bool,
}

const HELP: &str = "usage: cargo xtask peers --physics [--skip-liggghts] [--reuse-tamis] [--only two-body|trajectory|scene]
                            [--variants fric_0,fric_1,...] [--no-report]
Runs tamis and LIGGGHTS on identical set-ups and writes the Physics section of docs/peers.md.
  --skip-liggghts  reuse the committed LIGGGHTS results in docs/peers/ (no LIGGGHTS needed)
  --reuse-tamis    reuse the committed tamis whole-scene arrivals in docs/peers/scene/
  --only PART      two-body, trajectory or scene (default: all three); a partial run, which
                   writes target/xtask/partial/docs/peers.md and leaves docs/peers.md alone
  --variants LIST  whole-scene runs to (re)do; the others are read from docs/peers/scene/
  --no-report      run and store results only, leave docs/peers.md alone
  --tamis-only     run and store tamis's whole-scene results only (implies --no-report)";

fn parse(args: &[String]) -> Result<Opts, String> {
    let mut o = Opts {
        skip_liggghts: false,
        reuse_tamis: false,
        only: None,
        variants: None,
        report: true,
        tamis_only: false,
    };
    let mut i = 0;
    while i < args.len() {
        match args[i].as_str() {
            "--skip-liggghts" => o.skip_liggghts = true,
            "--reuse-tamis" => o.reuse_tamis = true,
            "--no-report" => o.report = false,
            "--tamis-only" => {
                o.tamis_only = true;
                o.report = false;
            }
            "--only" => {
                i += 1;
                let v = args
                    .get(i)
                    .ok_or("--only needs a value: two-body or scene")?;
                if !["two-body", "trajectory", "scene"].contains(&v.as_str()) {
                    return Err(format!(
                        "--only {v:?}: known parts: two-body, trajectory, scene"
                    ));
                }
                o.only = Some(v.clone());
            }
            "--variants" => {
                i += 1;
                let v = args.get(i).ok_or("--variants needs a list")?;
                let mut known: Vec<&str> = scene::VARIANTS.iter().map(|v| v.name).collect();
                known.push(EVENT);
                let list: Vec<String> = v.split(',').map(str::to_string).collect();
                if let Some(bad) = list.iter().find(|x| !known.contains(&x.as_str())) {
                    return Err(format!(
                        "--variants: unknown {bad:?}; known: {}",
                        known.join(", ")
                    ));
                }
                o.variants = Some(list);
            }
            "--help" | "-h" => {
                println!("{HELP}");
                std::process::exit(0);
            }
            other => {
                return Err(format!(
                    "unknown flag {other:?} for peers --physics\n{HELP}"
                ));
            }
        }
        i += 1;
    }
    Ok(o)
}

use crate::out::workspace_root as root;

/// Runs LIGGGHTS on one case in `work`, returning its outcome.
fn run_liggghts(case: &Case, work: &Path) -> Result<Outcome, String> {
    let (deck, data) = case.liggghts_deck().map_err(|e| e.to_string())?;
    std::fs::create_dir_all(work).map_err(|e| format!("{}: {e}", work.display()))?;
    let n = &case.name;
    std::fs::write(work.join(format!("{n}.in")), deck).map_err(|e| e.to_string())?;
    std::fs::write(work.join(format!("{n}.data")), data).map_err(|e| e.to_string())?;
    let out = Command::new("liggghts")
        .args(["-in", &format!("{n}.in"), "-log", &format!("{n}.log")])
        .current_dir(work)
        .env("OMP_NUM_THREADS", "1")
        .output()
        .map_err(|e| format!("liggghts could not start ({e}): apt-get install liggghts"))?;
    if !out.status.success() {
        return Err(format!(
            "liggghts failed on {n}: {}",
            String::from_utf8_lossy(&out.stdout)
                .lines()
                .rev()
                .take(5)
                .collect::<Vec<_>>()
                .join(" | ")
        ));
    }
    let read = |ext: &str| {
        std::fs::read_to_string(work.join(format!("{n}.{ext}")))
            .map_err(|e| format!("{n}.{ext}: {e}"))
    };
    case.parse_liggghts(&read("trace")?, &read("dump")?)
        .map_err(|e| e.to_string())
}

fn liggghts_version() -> String {
    // `liggghts -h` writes a log file where it runs: not in the checkout.
    Command::new("liggghts")
        .arg("-h")
        .current_dir(std::env::temp_dir())
        .output()
        .ok()
        .and_then(|o| {
            String::from_utf8_lossy(&o.stdout)
                .lines()
                .find(|l| l.contains("LIGGGHTS"))
                .map(|l| l.trim().to_string())
        })
        .unwrap_or_else(|| "unknown".into())
}

/// The committed LIGGGHTS outcomes with the version and command that produced them.
#[derive(serde::Serialize, serde::Deserialize)]
pub struct PeerResults {
    /// `liggghts -h` banner line.
    pub version: String,
    /// How they were produced.
    pub command: String,
    /// Outcome by case name.
    pub outcomes: BTreeMap<String, Outcome>,
}

fn fmt_dev(d: &Deviation) -> String {
    format!(
        "{:.1e} | {:.1e} | {:.1e} | {:+} | {:.1e}",
        d.velocity, d.spin, d.position, d.contact_steps, d.max_overlap
    )
}

/// The two-body table (markdown), running LIGGGHTS unless `skip`.
fn two_body_section(skip: bool) -> Result<String, String> {
    let root = root();
    let dir = two_body_dir(&root);
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    let cases = two_body::cases();
    let json = dir.join(LIGGGHTS_JSON);
    let peer: PeerResults = if skip {
        let t = std::fs::read_to_string(&json).map_err(|e| format!("{}: {e}", json.display()))?;
        serde_json::from_str(&t).map_err(|e| format!("{}: {e}", json.display()))?
    } else {
        let work = root.join("target/peers-physics/two_body");
        let mut outcomes = BTreeMap::new();
        for c in &cases {
            eprintln!("liggghts: {}", c.name);
            outcomes.insert(c.name.clone(), run_liggghts(c, &work)?);
        }
        let r = PeerResults {
            version: liggghts_version(),
            command: "cargo xtask peers --physics (liggghts -in <case>.in, one thread)".into(),
            outcomes,
        };
        let text = serde_json::to_string_pretty(&r).map_err(|e| e.to_string())?;
        std::fs::write(&json, text + "\n").map_err(|e| e.to_string())?;
        r
    };
    // The decks stay in the repository beside the results they produced.
    for c in &cases {
        let (deck, data) = c.liggghts_deck().map_err(|e| e.to_string())?;
        std::fs::write(dir.join(format!("{}.in", c.name)), deck).map_err(|e| e.to_string())?;
        std::fs::write(dir.join(format!("{}.data", c.name)), data).map_err(|e| e.to_string())?;
    }
    let mut md = String::new();
    let _ = writeln!(
        md,
        "### Two-body cases\n\n\
         Each case is one LIGGGHTS deck in `docs/peers/two_body/` ({}), run for a fixed number \
         of steps; LIGGGHTS's results are in `docs/peers/two_body/{LIGGGHTS_JSON}`. Deviations \
         of tamis from LIGGGHTS: final velocity and spin (largest over the free bodies, relative \
         to the case's largest speed v and to v/r), final position of body 1 (relative to r), \
         steps in contact (tamis − LIGGGHTS) and largest overlap (relative).\n",
        peer.version
    );
    let _ = writeln!(
        md,
        "| case | what | steps | LIGGGHTS contact steps | thesis conventions: Δv | Δω | Δx | Δsteps | Δδmax | LIGGGHTS conventions: Δv | Δω | Δx | Δsteps | Δδmax |"
    );
    let _ = writeln!(
        md,
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    let mut worst = (0.0f64, 0.0f64);
    for c in &cases {
        let p = peer
            .outcomes
            .get(&c.name)
            .ok_or_else(|| format!("{}: no LIGGGHTS result for {}", json.display(), c.name))?;
        let a = two_body::run_tamis(c, Conventions::THESIS).map_err(|e| e.to_string())?;
        let b = two_body::run_tamis(c, Conventions::LIGGGHTS).map_err(|e| e.to_string())?;
        let (da, db) = (Deviation::between(c, &a, p), Deviation::between(c, &b, p));
        worst = (worst.0.max(da.worst()), worst.1.max(db.worst()));
        let _ = writeln!(
            md,
            "| `{}` | {} | {} | {} | {} | {} |",
            c.name,
            c.what,
            c.steps,
            p.contact_steps,
            fmt_dev(&da),
            fmt_dev(&db)
        );
    }
    let _ = writeln!(
        md,
        "\nLargest relative deviation over all cases: {:.2e} with the thesis's conventions, \
         {:.2e} with LIGGGHTS's.\n",
        worst.0, worst.1
    );
    let _ = writeln!(
        md,
        "Where the two codes differ by convention (tamis keeps the thesis's by default; \
         `contact.conventions` in a scene, `tamis::contact::Conventions::LIGGGHTS` in code, \
         selects LIGGGHTS's):\n\n\
         | | tamis default (thesis) | LIGGGHTS 3.8 | scene key |\n\
         |---|---|---|---|\n\
         | lever arm to the contact point, in V^t and in the torque | R_i, thesis (3.2) | R_i − δ/2 (`surface_model_default.h`: `cri = radi - 0.5*deltan`) | `lever_arm = \"contact_point\"` |\n\
         | tangential spring when the normal turns | rotated into the new tangent plane, length kept | normal component dropped, spring shortened (`tangential_model_history.h`) | `spring = \"project\"` |\n\n\
         Both act only through friction, so head-on and frictionless cases agree to round-off \
         either way. Everything else is the same in both codes: LSD with attraction allowed and \
         damping γ m_eff (the grain's mass infinite), the Coulomb bound μ|F_n| on the total \
         normal force (attractive or not), truncation of a sliding spring to −F_t/k_t, \
         half-step velocities at the force point (`nve/sphere`), moment of inertia (2/5) m r². \
         One difference was a tamis bug, fixed: a state that starts in contact (the \
         `*_preloaded` cases, a data file of grains inside the bed) got gravity only in its \
         first half-kick; tamis now computes the forces of the initial state as LIGGGHTS does \
         at set-up (test `a_state_that_starts_in_contact_feels_its_contact_force_from_the_first_half_kick`).\n"
    );
    Ok(md)
}

/// The report file: `docs/peers.md`, or its partial mirror for `--only` (one part of the
/// section must not replace all three).
fn report_file(root: &Path, o: &Opts) -> PathBuf {
    crate::out::report_path(root, "docs/peers.md", o.only.is_some())
}

/// Replaces the Physics section of `path` (from its heading to the end) with `body`.
fn write_section(path: &Path, body: &str) -> Result<(), String> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    let old = std::fs::read_to_string(path).unwrap_or_default();
    let head = match old.find(PHYSICS_HEADING) {
        Some(i) => &old[..i],
        None => &old[..],
    };
    let text = format!(
        "{}{PHYSICS_HEADING}\n\n{body}",
        head.trim_end().to_string() + "\n\n"
    );
    std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))
}

/// The heading the timing report keeps untouched below itself.
pub const PHYSICS_HEADING: &str = "## Physics: tamis against LIGGGHTS on identical set-ups";

/// Entry point of `cargo xtask peers --physics`.
pub fn run(args: &[String]) -> Result<(), String> {
    let o = parse(args)?;
    let part = |p: &str| o.only.as_deref().is_none_or(|x| x == p);
    let mut body = String::new();
    let _ = writeln!(
        body,
        "Written by `cargo xtask peers --physics {}` on {} ({}).\n",
        args.join(" "),
        crate::sysinfo::date_utc(),
        crate::sysinfo::machine()
    );
    if part("two-body") {
        body += &two_body_section(o.skip_liggghts)?;
    }
    if part("trajectory") && !o.tamis_only {
        body += &trajectory_section(o.skip_liggghts)?;
    }
    if part("scene") {
        body += &scene_section(&o)?;
    }
    println!("{body}");
    if o.report {
        let path = report_file(&root(), &o);
        if o.only.is_some() {
            crate::out::announce_partial("peers --physics --only", &path);
        }
        write_section(&path, &body)?;
        println!("wrote {}", path.display());
    }
    Ok(())
}

/// Folder of the committed whole-scene results.
pub fn scene_dir(root: &Path) -> PathBuf {
    root.join("docs/peers/scene")
}

fn data_file() -> Result<PathBuf, String> {
    Ok(crate::peers::peers_dir()?.join("scenes/scene_blob_1000.data"))
}

fn wanted(o: &Opts, v: &Variant) -> bool {
    wanted_name(o, v.name)
}

fn wanted_name(o: &Opts, name: &str) -> bool {
    o.variants
        .as_ref()
        .is_none_or(|l| l.iter().any(|x| x == name))
}

/// `--variants` name of the event-driven run (on the file's own state).
const EVENT: &str = "event";

fn read_arrivals(path: &Path) -> Result<Arrivals, String> {
    let t = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    Arrivals::from_csv(&t).map_err(|e| format!("{}: {e}", path.display()))
}

/// Runs (or reads back) one tamis whole-scene variant.
fn tamis_variant(o: &Opts, v: &Variant, event: bool) -> Result<Arrivals, String> {
    let code = if event { "event" } else { "tamis" };
    let path = scene_dir(&root()).join(format!("{code}_{}.csv", v.name));
    let name = if event { EVENT } else { v.name };
    if o.reuse_tamis || !wanted_name(o, name) {
        return read_arrivals(&path);
    }
    let data = data_file()?;
    let mut built = scene::scene(&data, v.friction)
        .build()
        .map_err(|e| e.to_string())?;
    if let Some(seed) = v.perturb_seed {
        scene::perturb(&mut built.system, scene::PERTURBATION, seed);
    }
    eprintln!("{code}: {} ...", v.name);
    let t0 = std::time::Instant::now();
    let a = if event {
        scene::run_event(&built)
    } else {
        scene::run_soft(&built)
    }
    .map_err(|e| format!("{code} {}: {e}", v.name))?;
    let wall = t0.elapsed().as_secs_f64();
    eprintln!(
        "{code}: {} done in {wall:.0} s, {} arrived, {} not",
        v.name,
        a.times.len(),
        a.not_arrived
    );
    let comment = [
        format!(
            "{code} {} on shared/peers/scenes/scene_blob_1000.data",
            v.name
        ),
        format!(
            "friction {}, perturbation {}",
            v.friction,
            v.perturb_seed.map_or("none".into(), |s| format!(
                "seed {s}, uniform +-{:e} m",
                scene::PERTURBATION
            ))
        ),
        format!(
            "command: cargo xtask peers --physics --only scene --variants {}; commit {}; wall {wall:.0} s",
            v.name,
            crate::sysinfo::git_commit()
        ),
    ];
    std::fs::create_dir_all(path.parent().expect("has a parent")).map_err(|e| e.to_string())?;
    std::fs::write(&path, a.to_csv(&comment)).map_err(|e| e.to_string())?;
    Ok(a)
}

/// Runs (or reads back) one LIGGGHTS whole-scene variant.
fn liggghts_variant(o: &Opts, v: &Variant) -> Result<Arrivals, String> {
    let root = root();
    let path = scene_dir(&root).join(format!("liggghts_{}.csv", v.name));
    let work = root
        .join("target/peers-physics/scene/liggghts")
        .join(v.name);
    // Without running LIGGGHTS, a finished run in the work folder still becomes its CSV.
    if (o.skip_liggghts || !wanted(o, v)) && !work.join("done").is_file() {
        return read_arrivals(&path);
    }
    std::fs::create_dir_all(&work).map_err(|e| e.to_string())?;
    let peers = crate::peers::peers_dir()?;
    let deck = scene_dir(&root).join("in.arrivals");
    let args: Vec<String> = [
        "-in".into(),
        deck.to_string_lossy().into_owned(),
        "-var".into(),
        "data".into(),
        data_file()?.to_string_lossy().into_owned(),
        "-var".into(),
        "params".into(),
        peers
            .join("scenes/params.lmp")
            .to_string_lossy()
            .into_owned(),
        "-var".into(),
        "out".into(),
        "arrivals.dump".into(),
        "-var".into(),
        "fric".into(),
        if v.friction { "1" } else { "0" }.into(),
        "-var".into(),
        "perturb".into(),
        v.perturb_seed
            .map_or("0".into(), |_| format!("{:e}", scene::PERTURBATION)),
        "-var".into(),
        "seed".into(),
        v.peer_seed.to_string(),
        "-var".into(),
        "chunk".into(),
        "2500".into(),
        "-var".into(),
        "cap".into(),
        "5".into(),
        "-screen".into(),
        "none".into(),
        "-log".into(),
        "log.txt".into(),
    ]
    .to_vec();
    // A finished run in the work folder (the same deck and variables) is reused.
    if !work.join("done").is_file() {
        eprintln!("liggghts: {} ...", v.name);
        let st = Command::new("liggghts")
            .args(&args)
            .current_dir(&work)
            .env("OMP_NUM_THREADS", "1")
            .status()
            .map_err(|e| format!("liggghts could not start ({e}): apt-get install liggghts"))?;
        if !st.success() {
            return Err(format!(
                "liggghts {} failed: see {}",
                v.name,
                work.join("log.txt").display()
            ));
        }
        std::fs::write(work.join("done"), "").map_err(|e| e.to_string())?;
    }
    let read = |f: &str| {
        std::fs::read_to_string(work.join(f))
            .map_err(|e| format!("{}: {e}", work.join(f).display()))
    };
    // No `.left` file: every sphere arrived (`write_dump` of an empty group is skipped).
    let left = read("arrivals.dump.left").unwrap_or_default();
    let a = Arrivals::from_liggghts(&read("arrivals.dump")?, &left, two_body::DT)
        .map_err(|e| format!("liggghts {}: {e}", v.name))?;
    let loop_s: f64 = read("log.txt")?
        .lines()
        .filter_map(|l| l.strip_prefix("Loop time of "))
        .filter_map(|l| l.split_whitespace().next()?.parse::<f64>().ok())
        .sum();
    let comment = [
        format!(
            "LIGGGHTS {} on shared/peers/scenes/scene_blob_1000.data",
            v.name
        ),
        liggghts_version(),
        format!(
            "deck docs/peers/scene/in.arrivals; liggghts {}",
            args[2..args.len() - 4]
                .join(" ")
                .replace(&*peers.to_string_lossy(), "shared/peers")
        ),
        format!("loop time {loop_s:.0} s on one core"),
    ];
    std::fs::write(&path, a.to_csv(&comment)).map_err(|e| e.to_string())?;
    Ok(a)
}

fn range(v: &[f64]) -> String {
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mean = v.iter().sum::<f64>() / v.len().max(1) as f64;
    format!("{lo:.3}–{hi:.3} (mean {mean:.3}, {} pairs)", v.len())
}

fn quantile_row(name: &str, runs: &[Arrivals]) -> String {
    let q = |p: f64| {
        let v: Vec<f64> = runs.iter().filter_map(|a| a.quantile(p)).collect();
        v.iter().sum::<f64>() / v.len().max(1) as f64
    };
    let (mean, se) = scene::ensemble_mean(runs).unwrap_or((f64::NAN, f64::NAN));
    let na: Vec<String> = runs.iter().map(|a| a.not_arrived.to_string()).collect();
    format!(
        "| {name} | {} | {mean:.4} ± {se:.4} | {:.4} | {:.4} | {:.4} | {} |",
        runs.len(),
        q(0.1),
        q(0.5),
        q(0.9),
        na.join(", ")
    )
}

/// Cumulative arrival curves of the ensembles.
fn plot_arrivals(
    path: &Path,
    sets: &[(&str, RGBColor, &[Arrivals])],
    title: &str,
) -> Result<(), String> {
    use plotters::prelude::*;
    let err = |e: &dyn std::fmt::Display| format!("plot {}: {e}", path.display());
    let tmax = sets
        .iter()
        .flat_map(|s| s.2.iter())
        .flat_map(|a| a.times.iter().map(|t| t.1))
        .fold(0.0, f64::max)
        * 1.05;
    let n = sets
        .iter()
        .flat_map(|s| s.2.iter())
        .map(|a| a.times.len() + a.not_arrived)
        .max()
        .unwrap_or(1) as f64;
    let root = SVGBackend::new(path, (900, 560)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..tmax.max(1e-3), 0.0..1.02)
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc("fraction of the spheres arrived below z = d")
        .draw()
        .map_err(|e| err(&e))?;
    for (label, color, runs) in sets {
        for (k, a) in runs.iter().enumerate() {
            let mut t = a.seconds();
            t.sort_by(f64::total_cmp);
            let pts: Vec<(f64, f64)> = std::iter::once((0.0, 0.0))
                .chain(t.iter().enumerate().map(|(i, &x)| (x, (i + 1) as f64 / n)))
                .collect();
            let style = color.stroke_width(if k == 0 { 2 } else { 1 });
            let s = chart
                .draw_series(LineSeries::new(pts, style))
                .map_err(|e| err(&e))?;
            if k == 0 {
                let c = *color;
                s.label(format!("{label} ({} runs)", runs.len()))
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
                    });
            }
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

use plotters::style::RGBColor;

const BLUE: RGBColor = RGBColor(31, 119, 180);
const RED: RGBColor = RGBColor(214, 39, 40);
const GREEN: RGBColor = RGBColor(44, 160, 44);

/// The whole-scene comparison (markdown), running what is not reused.
fn scene_section(o: &Opts) -> Result<String, String> {
    let mut md = String::new();
    let mut sets = Vec::new();
    let mut missing: Vec<String> = Vec::new();
    for friction in [true, false] {
        let vs: Vec<&Variant> = scene::VARIANTS
            .iter()
            .filter(|v| v.friction == friction && (!o.tamis_only || wanted(o, v)))
            .collect();
        let t: Vec<Arrivals> = vs
            .iter()
            .map(|v| tamis_variant(o, v, false))
            .collect::<Result<_, _>>()?;
        if o.tamis_only {
            continue;
        }
        // With --skip-liggghts a member without a result is left out, and said so.
        let mut l = Vec::new();
        for v in &vs {
            match liggghts_variant(o, v) {
                Ok(a) => l.push(a),
                Err(e) if o.skip_liggghts => {
                    eprintln!("liggghts {}: left out ({e})", v.name);
                    missing.push(format!("LIGGGHTS {}", v.name));
                }
                Err(e) => return Err(e),
            }
        }
        sets.push((friction, t, l));
    }
    // The event-driven engine, frictionless hard spheres, on the file's own state.
    if o.tamis_only && !wanted_name(o, EVENT) {
        return Ok(md);
    }
    let ev = tamis_variant(o, &scene::VARIANTS[0], true)?;
    if o.tamis_only {
        return Ok(md);
    }
    // Common horizon of each set: the earliest end of a run that still had spheres inside
    // (the event-driven run, frictionless hard spheres, is compared with the frictional set).
    let horizon_of = |runs: &mut dyn Iterator<Item = &Arrivals>| {
        runs.filter(|a| a.not_arrived > 0)
            .map(|a| a.end_time)
            .fold(f64::INFINITY, f64::min)
    };
    let mut horizons = Vec::new();
    let ev_raw = ev.clone();
    let mut ev = ev;
    for (friction, t, l) in &mut sets {
        let mut all = t.iter().chain(l.iter());
        let h = if *friction {
            horizon_of(&mut all.chain(std::iter::once(&ev)))
        } else {
            horizon_of(&mut all)
        };
        for a in t.iter_mut().chain(l.iter_mut()) {
            *a = a.until(h);
        }
        if *friction {
            ev = ev.until(h);
        }
        horizons.push((*friction, h));
    }
    let _ = writeln!(
        md,
        "### The whole scene: floor-arrival times\n\n\
         `shared/peers/scenes/scene_blob_1000.data` with the peers' parameters in both codes \
         (`tamis::peers::scene`); a sphere arrives the first time its centre is below z = d. \
         Ensemble members differ by a uniform displacement of at most 1e-9 d per component of \
         every small sphere (member 0: the file's state, the same in both codes). Within-code \
         KS distances are the chaotic scatter of one code; the codes agree when the cross-code \
         distances lie within it. LIGGGHTS checks arrivals every 2500 steps (0.5 ms) and stops at 5 s; every run is compared over the common horizon of the shortest one. Results \
         and the commands that produced them: `docs/peers/scene/*.csv`.\n"
    );
    for (friction, h) in &horizons {
        let _ = writeln!(
            md,
            "Common horizon of the {} runs: {}.",
            if *friction {
                "frictional"
            } else {
                "frictionless"
            },
            if h.is_finite() {
                format!("{h:.3} s")
            } else {
                "none (every sphere arrived in every run)".into()
            }
        );
    }
    md.push('\n');
    if !missing.is_empty() {
        let _ = writeln!(
            md,
            "Members without a result yet (left out below): {}.\n",
            missing.join(", ")
        );
    }
    for (friction, t, l) in &sets {
        let label = if *friction {
            "μ = 0.3"
        } else {
            "μ = 0 (frictionless)"
        };
        let _ = writeln!(md, "#### {label}\n");
        let _ = writeln!(
            md,
            "| code | runs | mean arrival time (s) ± SE | 10 % (s) | median (s) | 90 % (s) | not arrived |\n|---|---|---|---|---|---|---|"
        );
        let _ = writeln!(md, "{}", quantile_row("tamis (soft)", t));
        let _ = writeln!(md, "{}", quantile_row("LIGGGHTS 3.8", l));
        let _ = writeln!(
            md,
            "{}",
            quantile_row(
                "tamis (event-driven, μ = 0, no rotation)",
                std::slice::from_ref(if *friction { &ev } else { &ev_raw })
            )
        );
        let c = scene::Comparison::new(t, l);
        let (wt, wl, x) = (&c.within_a, &c.within_b, &c.cross);
        let (mt, ml) = (c.mean_a.0, c.mean_b.0);
        let (within_max, cross_mean) = (c.within_max(), c.cross_mean());
        let _ = writeln!(
            md,
            "\n- KS distance within tamis: {}; within LIGGGHTS: {}; tamis against LIGGGHTS: {}.",
            if wt.is_empty() {
                "–".into()
            } else {
                range(wt)
            },
            if wl.is_empty() {
                "–".into()
            } else {
                range(wl)
            },
            range(x)
        );
        let _ = writeln!(
            md,
            "- Mean arrival time, tamis − LIGGGHTS: {:+.2} % of LIGGGHTS's.",
            100.0 * c.relative_mean_difference()
        );
        let _ = writeln!(
            md,
            "- Difference of the means in units of its standard error: {:.1}.",
            c.mean_difference_in_se()
        );
        let verdict = match c.verdict() {
            scene::Verdict::Inconclusive => format!(
                "inconclusive: {} and {} within-code pairs are too few to measure the scatter (three runs per code at least)",
                wt.len(),
                wl.len()
            ),
            scene::Verdict::Agree => format!(
                "agree: the mean cross-code KS distance {cross_mean:.3} lies within the within-code scatter (largest {within_max:.3}) and the means within {:.0} %",
                100.0 * scene::MEAN_TOLERANCE
            ),
            scene::Verdict::Disagree => format!(
                "disagree: mean cross-code KS distance {cross_mean:.3} against a largest within-code one of {within_max:.3}, means {:+.2} % apart",
                100.0 * c.relative_mean_difference()
            ),
        };
        let _ = writeln!(md, "- Verdict: {verdict}.\n");
        {
            let e = if *friction { &ev } else { &ev_raw };
            let ks_to = |runs: &[Arrivals]| -> Vec<f64> {
                runs.iter()
                    .map(|a| tamis::analysis::stats::ks_distance(&a.seconds(), &e.seconds()))
                    .collect()
            };
            let me = e.mean().unwrap_or(f64::NAN);
            let _ = writeln!(
                md,
                "- The event-driven engine on the same file ({}): mean {:+.2} % from tamis's \
                 soft engine and {:+.2} % from LIGGGHTS; KS distance {} to the tamis runs and {} \
                 to the LIGGGHTS runs.\n",
                if *friction {
                    "hard spheres: no friction, no rotation, instantaneous binary contacts with \
                     the same e_pg and e_pp"
                } else {
                    "the same frictionless physics but for hard, instantaneous binary contacts"
                },
                100.0 * (me - mt) / mt,
                100.0 * (me - ml) / ml,
                range(&ks_to(t)),
                range(&ks_to(l))
            );
        }
        let name = if *friction {
            "arrivals_friction.svg"
        } else {
            "arrivals_frictionless.svg"
        };
        let path = scene_dir(&root()).join(name);
        let mut series: Vec<(&str, RGBColor, &[Arrivals])> = vec![
            ("tamis", BLUE, t.as_slice()),
            ("LIGGGHTS", RED, l.as_slice()),
        ];
        let e = if *friction { &ev } else { &ev_raw };
        series.push(("tamis event-driven", GREEN, std::slice::from_ref(e)));
        plot_arrivals(
            &path,
            &series,
            &format!("scene_blob_1000, {label}: cumulative arrivals"),
        )?;
        let _ = writeln!(md, "![cumulative arrivals, {label}](peers/scene/{name})\n");
    }
    Ok(md)
}

/// One sphere through the bed in both codes (markdown).
fn trajectory_section(skip: bool) -> Result<String, String> {
    use tamis::peers::trajectory::{self as tr, Divergence, Trajectory};
    let root = root();
    let dir = root.join("docs/peers/trajectory");
    let work = root.join("target/peers-physics/trajectory");
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    std::fs::create_dir_all(&work).map_err(|e| e.to_string())?;
    let blob = tamis::io::lammps::LammpsData::read(data_file()?).map_err(|e| e.to_string())?;
    let single = tr::single_sphere(&blob, tr::KEPT_ID, 2).map_err(|e| e.to_string())?;
    let data = work.join("single.data");
    single.write(&data).map_err(|e| e.to_string())?;
    let deck = tr::liggghts_deck("single.data", "params.lmp");
    std::fs::write(dir.join("trajectory.in"), &deck).map_err(|e| e.to_string())?;
    let csv = dir.join("liggghts.csv");
    let peer = if skip {
        let t = std::fs::read_to_string(&csv).map_err(|e| format!("{}: {e}", csv.display()))?;
        Trajectory::from_csv(&t).map_err(|e| e.to_string())?
    } else {
        std::fs::copy(
            crate::peers::peers_dir()?.join("scenes/params.lmp"),
            work.join("params.lmp"),
        )
        .map_err(|e| e.to_string())?;
        std::fs::write(work.join("trajectory.in"), &deck).map_err(|e| e.to_string())?;
        // A finished run of the same deck in the work folder is reused.
        let done = work.join("done");
        let st = if done.is_file() {
            None
        } else {
            eprintln!("liggghts: trajectory ...");
            Some(
                Command::new("liggghts")
                    .args(["-in", "trajectory.in", "-screen", "none", "-log", "log.txt"])
                    .current_dir(&work)
                    .env("OMP_NUM_THREADS", "1")
                    .status()
                    .map_err(|e| {
                        format!("liggghts could not start ({e}): apt-get install liggghts")
                    })?,
            )
        };
        if let Some(st) = &st
            && st.success()
        {
            std::fs::write(&done, "").map_err(|e| e.to_string())?;
        }
        if st.is_some_and(|s| !s.success()) {
            return Err(format!(
                "liggghts trajectory failed: see {}",
                work.join("log.txt").display()
            ));
        }
        let dump =
            std::fs::read_to_string(work.join("trajectory.dump")).map_err(|e| e.to_string())?;
        let t = Trajectory::from_liggghts(&dump).map_err(|e| e.to_string())?;
        let comment = [
            format!(
                "LIGGGHTS: sphere {} of shared/peers/scenes/scene_blob_1000.data alone in the bed",
                tr::KEPT_ID
            ),
            liggghts_version(),
            "deck docs/peers/trajectory/trajectory.in (data: the blob file with one small sphere)"
                .into(),
        ];
        std::fs::write(&csv, t.to_csv(two_body::DT, &comment)).map_err(|e| e.to_string())?;
        t
    };
    let mut built = scene::scene(&data, true)
        .build()
        .map_err(|e| e.to_string())?;
    built.config.observers.sample_interval = f64::INFINITY;
    let mut md = String::new();
    let _ = writeln!(
        md,
        "### One sphere through the bed\n\n\
         Sphere {} of `scene_blob_1000.data` alone in the bed (deck \
         `docs/peers/trajectory/trajectory.in`, LIGGGHTS positions every {} steps in \
         `docs/peers/trajectory/liggghts.csv`), the same initial state in both codes. \
         Separation |Δx| between the codes' centres, in small radii r; contacts are those \
         tamis's sphere began up to that time.\n",
        tr::KEPT_ID,
        tr::EVERY
    );
    let _ = writeln!(
        md,
        "| tamis conventions | Δx > 1e-9 r | > 1e-6 r | > 1e-3 r | > r | growth rate of Δx (1/s) | contacts over the {:.2} s compared |\n|---|---|---|---|---|---|---|",
        (peer.pos.len().saturating_sub(1) as u64 * tr::EVERY) as f64 * two_body::DT
    );
    for (name, conv) in [
        ("thesis", Conventions::THESIS),
        ("LIGGGHTS", Conventions::LIGGGHTS),
    ] {
        let t = tr::run_tamis(&built, conv).map_err(|e| e.to_string())?;
        let d = Divergence::between(&t, &peer, two_body::DT);
        let cell = |k: usize| match d.first_beyond[k].1 {
            Some((time, c)) => format!("t = {time:.4} s, after {c} contacts"),
            None => "never".into(),
        };
        let _ = writeln!(
            md,
            "| {name} | {} | {} | {} | {} | {} | {} |",
            cell(0),
            cell(1),
            cell(2),
            cell(3),
            d.rate.map_or("–".into(), |r| format!("{r:.0}")),
            d.contacts
        );
    }
    md.push('\n');
    Ok(md)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_writes_beside_the_committed_report_never_over_it() {
        let a = |s: &str| s.split_whitespace().map(String::from).collect::<Vec<_>>();
        let root = Path::new("ws");
        let committed = root.join("docs/peers.md");
        assert_eq!(report_file(root, &parse(&[]).unwrap()), committed);
        let partial = report_file(root, &parse(&a("--only two-body")).unwrap());
        assert_ne!(partial, committed);
        assert!(
            !partial.starts_with(root.join("docs")),
            "{}",
            partial.display()
        );
    }
}
