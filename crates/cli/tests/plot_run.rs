//! `tamis_cli::plot::plot_run` on synthetic run folders whose laws are known: transit times
//! drawn (by quantiles) from the inverse-Gaussian pulse law of the ADE (1.27) with known V and
//! D_∥, moments that drift and spread linearly with known V_stat, D_∥, D_⊥ (4.5)–(4.6). The
//! parameters printed in the SVG legends must be the known ones, and must not match a
//! different law.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use tamis::scene::EngineKind;
use tamis_analysis::special::erfcx;
use tamis_cli::info::{InfoError, RunInfo};
use tamis_cli::plot::{PlotError, plot_run, plot_run_report};

/// The law a synthetic run folder is drawn from.
#[derive(Debug, Clone, Copy)]
struct Law {
    /// ADE velocity of the transit times, m/s.
    v: f64,
    /// ADE longitudinal dispersion of the transit times, m²/s.
    d: f64,
    /// Drift of ⟨z⟩ (downwards), m/s.
    v_stat: f64,
    /// Growth of ⟨Δz²⟩ = 2 D_∥ t, m²/s.
    d_par: f64,
    /// Growth of ⟨ΔR²⟩ = 4 D_⊥ t, m²/s.
    d_perp: f64,
}

const LAW: Law = Law {
    v: 0.04,
    d: 2e-4,
    v_stat: 0.035,
    d_par: 3e-5,
    d_perp: 1e-5,
};

const RELEASED: usize = 400;
const EXITED: usize = 380;
/// Exits placed 15 cm from the receptacle centre, outside its 20 cm wide grid.
const OUTSIDE: usize = 5;
const H_INIT: f64 = 0.15;
const FLOOR: f64 = 0.00075;
const CENTRE: [f64; 2] = [0.05, 0.05];

fn info() -> RunInfo {
    RunInfo {
        tamis_version: "0.1.0".into(),
        git_commit: "test".into(),
        engine: EngineKind::Soft,
        released: RELEASED,
        bed_diameter_m: 0.008,
        particle_diameter_m: 0.0015,
        bed_top_m: H_INIT + 0.016,
        h_init_m: Some(H_INIT),
        exit_floor_z_m: FLOOR,
        box_m: [0.1, 0.1, 0.2],
        receptacle_centre_m: CENTRE,
        receptacle_cell_m: 0.01,
        receptacle_cells: 20,
        dt_s: Some(1e-5),
        t_c_s: Some(1e-4),
    }
}

fn erfc(x: f64) -> f64 {
    if x >= 0.0 {
        erfcx(x) * (-x * x).exp()
    } else {
        2.0 - erfcx(-x) * (-x * x).exp()
    }
}

/// CDF of the inverse-Gaussian first-passage time through depth `x` at drift `v` and
/// dispersion `d` (mean μ = x/v, shape λ = x²/(2d)), in its Φ form
/// `Φ(√(λ/t)(t/μ − 1)) + e^{2λ/μ} Φ(−√(λ/t)(t/μ + 1))`, the large exponential folded into
/// erfcx so that it stays finite.
fn ig_cdf(x: f64, v: f64, d: f64, t: f64) -> f64 {
    let (mu, lambda) = (x / v, x * x / (2.0 * d));
    let s = (lambda / t).sqrt() / std::f64::consts::SQRT_2;
    let a = s * (t / mu - 1.0);
    let w = s * (t / mu + 1.0);
    0.5 * erfc(-a) + 0.5 * (2.0 * lambda / mu - w * w).exp() * erfcx(w)
}

/// The `p`-quantile of [`ig_cdf`], by bisection.
fn ig_quantile(x: f64, v: f64, d: f64, p: f64) -> f64 {
    let (mut lo, mut hi) = (1e-9, 100.0 * x / v);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if ig_cdf(x, v, d, mid) < p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Writes a run folder drawn from `law` into `dir`: every particle passes H_init, `EXITED` of
/// them exit after an inverse-Gaussian transit time, the others are trapped.
fn write_run(dir: &Path, law: &Law) {
    info().write(dir).unwrap();
    let x = H_INIT - FLOOR;
    let t_init = |id: usize| 0.3 + 0.0005 * id as f64;
    let mut passages = String::from("id,t_s\n");
    for id in 0..RELEASED {
        writeln!(passages, "{id},{}", t_init(id)).unwrap();
    }
    std::fs::write(dir.join("passages.csv"), passages).unwrap();
    // Quantile k goes to particle (7k mod EXITED), so that ids and times are not in step.
    let mut exits: Vec<(usize, f64, f64, f64)> = (0..EXITED)
        .map(|k| {
            let id = (7 * k) % EXITED;
            let transit = ig_quantile(x, law.v, law.d, (k as f64 + 0.5) / EXITED as f64);
            let (dx, dy) = if k < OUTSIDE {
                (0.15, 0.0)
            } else {
                let a = k as f64 * 2.399_963; // golden angle: a disc filled evenly
                let r = 0.085 * (k as f64 / EXITED as f64).sqrt();
                (r * a.cos(), r * a.sin())
            };
            (id, t_init(id) + transit, CENTRE[0] + dx, CENTRE[1] + dy)
        })
        .collect();
    exits.sort_by(|a, b| a.1.total_cmp(&b.1));
    let mut text = String::from("id,t_s,x_m,y_m\n");
    for (id, t, x, y) in &exits {
        writeln!(text, "{id},{t},{x},{y}").unwrap();
    }
    std::fs::write(dir.join("exits.csv"), text).unwrap();
    let mut trapped = String::from("id,x_m,y_m,z_m,since_s\n");
    for id in EXITED..RELEASED {
        writeln!(trapped, "{id},0.04,0.05,0.07,2.5").unwrap();
    }
    std::fs::write(dir.join("trapped.csv"), trapped).unwrap();
    let first_exit = exits[0].1;
    let mut moments = String::from("t_s,inside,mean_x_m,mean_y_m,mean_z_m,var_z_m2,var_r_m2\n");
    for k in 0..400 {
        let t = 0.01 * k as f64;
        let inside = RELEASED - exits.iter().filter(|e| e.1 <= t).count();
        let z = 0.17 - law.v_stat * t;
        let (vz, vr) = (1e-6 + 2.0 * law.d_par * t, 2e-6 + 4.0 * law.d_perp * t);
        writeln!(moments, "{t},{inside},0.05,0.05,{z},{vz},{vr}").unwrap();
    }
    assert!(
        first_exit > 1.0,
        "the moments need a long window: {first_exit}"
    );
    std::fs::write(dir.join("moments.csv"), moments).unwrap();
    let mut energy = String::from(
        "t_s,kinetic_j,potential_j,elastic_normal_j,elastic_tangential_j,dissipated_normal_j,dissipated_tangential_j,exited_j,total_j\n",
    );
    for k in 0..50 {
        let t = 0.1 * k as f64;
        let (kin, pot) = (1e-3 * t, 1e-2 - 2.1e-3 * t);
        let (en, et, dn, dt) = (1e-6, 5e-7, 6e-4 * t, 4e-4 * t);
        let ex = 1e-4 * t;
        let total = kin + pot + en + et + dn + dt + ex;
        writeln!(energy, "{t},{kin},{pot},{en},{et},{dn},{dt},{ex},{total}").unwrap();
    }
    std::fs::write(dir.join("energy.csv"), energy).unwrap();
}

/// The text elements of an SVG, unescaped; panics if the file is not an `<svg>` document.
fn svg_texts(path: &Path) -> Vec<String> {
    let s = std::fs::read_to_string(path).unwrap();
    assert!(
        s.trim_start().starts_with("<svg"),
        "{}: not an SVG",
        path.display()
    );
    assert!(
        s.trim_end().ends_with("</svg>"),
        "{}: truncated",
        path.display()
    );
    let mut out = Vec::new();
    let mut rest = s.as_str();
    while let Some(i) = rest.find("<text") {
        rest = &rest[i..];
        let open = rest.find('>').unwrap() + 1;
        let close = rest.find("</text>").unwrap();
        out.push(
            rest[open..close]
                .trim()
                .replace("&lt;", "<")
                .replace("&gt;", ">")
                .replace("&quot;", "\"")
                .replace("&apos;", "'")
                .replace("&amp;", "&"),
        );
        rest = &rest[close..];
    }
    out
}

/// The number printed after `key` in the first text of `texts` that starts with `prefix`.
fn printed(texts: &[String], prefix: &str, key: &str) -> f64 {
    let t = texts
        .iter()
        .find(|t| t.starts_with(prefix))
        .unwrap_or_else(|| panic!("no text starting with {prefix:?} in {texts:?}"));
    let after = &t[t
        .find(key)
        .unwrap_or_else(|| panic!("{key:?} not in {t:?}"))
        + key.len()..];
    let num: String = after
        .chars()
        .take_while(|c| c.is_ascii_digit() || "+-.e".contains(*c))
        .collect();
    num.parse()
        .unwrap_or_else(|_| panic!("{num:?} after {key:?} in {t:?}"))
}

fn close(measured: f64, known: f64, rel: f64) -> bool {
    (measured - known).abs() <= rel * known.abs()
}

/// Everything the figures print about a run folder drawn from some law.
struct Printed {
    v: f64,
    d: f64,
    v_stat: f64,
    d_par: f64,
    d_perp: f64,
}

fn plot_and_read(dir: &Path) -> (Vec<PathBuf>, Printed) {
    let written = plot_run(dir).unwrap();
    let plots = dir.join("plots");
    let elution = svg_texts(&plots.join("elution.svg"));
    let z = svg_texts(&plots.join("mean_z.svg"));
    let var = svg_texts(&plots.join("variances.svg"));
    let p = Printed {
        v: printed(&elution, "ADE (1.28) fit:", "V = "),
        d: printed(&elution, "ADE (1.28) fit:", "D_∥ = "),
        v_stat: printed(&z, "fit: V_stat", "V_stat = "),
        d_par: printed(&var, "fit 2 D_∥ t", "D_∥ = "),
        d_perp: printed(&var, "fit 4 D_⊥ t", "D_⊥ = "),
    };
    (written, p)
}

/// Whether every printed parameter is the one of `law`: V and V_stat to 1 %, the
/// dispersions to 5 % (a dispersion is a second moment: its estimate is the noisier).
fn matches(p: &Printed, law: &Law) -> bool {
    close(p.v, law.v, 0.01)
        && close(p.d, law.d, 0.05)
        && close(p.v_stat, law.v_stat, 0.01)
        && close(p.d_par, law.d_par, 0.05)
        && close(p.d_perp, law.d_perp, 0.05)
}

#[test]
fn every_figure_is_written_with_its_title_and_the_known_parameters() {
    let dir = tempfile::tempdir().unwrap();
    write_run(dir.path(), &LAW);
    let (written, p) = plot_and_read(dir.path());
    let names: Vec<String> = written
        .iter()
        .map(|w| w.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, tamis_cli::plot::FIGURES);
    let plots = dir.path().join("plots");
    let has = |file: &str, text: &str| {
        let texts = svg_texts(&plots.join(file));
        assert!(
            texts.iter().any(|t| t == text),
            "{file}: no text {text:?} in {texts:?}"
        );
    };
    has(
        "exits.svg",
        "Cumulative exits N_exit(t)/N — N = 400 released, 380 exited, 20 trapped",
    );
    has(
        "elution.svg",
        "Elution curve: transit times t_exit − t_init and the ADE law (1.27)–(1.28)",
    );
    has(
        "mean_z.svg",
        "Mean altitude ⟨z⟩(t) and the stationary velocity V_stat",
    );
    has(
        "variances.svg",
        "Variances ⟨Δz²⟩(t), ⟨ΔR²⟩(t) and the fits 2 D_∥ t, 4 D_⊥ t (4.5)–(4.6)",
    );
    has(
        "receptacle.svg",
        "Receptacle: exits per cell (20 × 20 cells of 10 mm), 5 of 380 exits outside the grid",
    );
    has("energy.svg", "Energy terms against t");
    has(
        "energy_balance.svg",
        "Energy balance residual E_total(t) − E_total(0)",
    );
    eprintln!(
        "printed: V = {} (known {}), D = {} (known {}), V_stat = {} (known {}), D_par = {} (known {}), D_perp = {} (known {})",
        p.v, LAW.v, p.d, LAW.d, p.v_stat, LAW.v_stat, p.d_par, LAW.d_par, p.d_perp, LAW.d_perp
    );
    assert!(
        matches(&p, &LAW),
        "printed parameters are not the known law's"
    );
    // The Péclet number printed is xV/D_∥ of the printed values (1.22).
    let elution = svg_texts(&plots.join("elution.svg"));
    let pe = printed(&elution, "ADE (1.28) fit:", "Pe = xV/D_∥ = ");
    assert!(close(pe, (H_INIT - FLOOR) * p.v / p.d, 1e-3), "Pe = {pe}");
    // The synthetic budget conserves its total (kinetic + potential + elastic + dissipated),
    // so the residual is rounding only; the terms themselves change by 10⁻² J.
    let balance = svg_texts(&plots.join("energy_balance.svg"));
    let worst = printed(&balance, "E_total − E_total(0)", "max |·| = ");
    assert!(worst < 1e-12, "residual {worst} J");
}

#[test]
fn a_run_drawn_from_another_law_does_not_pass_for_the_known_one() {
    let other = Law {
        d: 2.0 * LAW.d,
        d_par: 1.5 * LAW.d_par,
        ..LAW
    };
    let dir = tempfile::tempdir().unwrap();
    write_run(dir.path(), &other);
    let (_, p) = plot_and_read(dir.path());
    assert!(matches(&p, &other), "the other law itself is recovered");
    assert!(
        !matches(&p, &LAW),
        "a different law passed for the known one"
    );
    assert!(!close(p.d, LAW.d, 0.05) && !close(p.d_par, LAW.d_par, 0.05));
}

#[test]
fn a_malformed_row_names_the_file_and_the_line() {
    let dir = tempfile::tempdir().unwrap();
    write_run(dir.path(), &LAW);
    let path = dir.path().join("exits.csv");
    let mut text = std::fs::read_to_string(&path).unwrap();
    text.push_str("7,abc,0.1,0.2\n");
    let line = text.lines().count();
    std::fs::write(&path, &text).unwrap();
    let e = plot_run(dir.path()).unwrap_err();
    let msg = e.to_string();
    assert!(
        matches!(e, PlotError::Row { line: l, .. } if l as usize == line),
        "{msg}"
    );
    assert!(
        msg.contains("exits.csv") && msg.contains(&format!("line {line}")),
        "{msg}"
    );
    assert!(msg.contains("t_s") && msg.contains("\"abc\""), "{msg}");
    // A short row and a wrong header are named too.
    std::fs::write(&path, "id,t_s,x_m,y_m\n1,2.0,0.1\n").unwrap();
    let msg = plot_run(dir.path()).unwrap_err().to_string();
    assert!(
        msg.contains("exits.csv: line 2: 3 fields, expected 4"),
        "{msg}"
    );
    std::fs::write(&path, "id,time,x_m,y_m\n").unwrap();
    let e = plot_run(dir.path()).unwrap_err();
    assert!(matches!(e, PlotError::Header { .. }), "{e}");
}

#[test]
fn a_missing_run_json_is_an_error_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    write_run(dir.path(), &LAW);
    std::fs::remove_file(dir.path().join("run.json")).unwrap();
    let e = plot_run(dir.path()).unwrap_err();
    assert!(
        matches!(&e, PlotError::Info(InfoError::Missing { path }) if path.ends_with("run.json")),
        "{e}"
    );
}

#[test]
fn an_empty_run_skips_the_exit_figures_and_says_why() {
    let dir = tempfile::tempdir().unwrap();
    write_run(dir.path(), &LAW);
    // A complete plot first: its exit figures must not survive as if they were current.
    plot_run(dir.path()).unwrap();
    assert!(dir.path().join("plots/exits.svg").exists());
    for (f, header) in [("exits.csv", "id,t_s,x_m,y_m"), ("passages.csv", "id,t_s")] {
        std::fs::write(dir.path().join(f), format!("{header}\n")).unwrap();
    }
    std::fs::remove_file(dir.path().join("energy.csv")).unwrap();
    let r = plot_run_report(dir.path()).unwrap();
    let names: Vec<String> = r
        .written
        .iter()
        .map(|w| w.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["mean_z.svg", "variances.svg", "notes.txt"]);
    for gone in ["exits.svg", "elution.svg", "receptacle.svg", "energy.svg"] {
        assert!(
            !dir.path().join("plots").join(gone).exists(),
            "{gone} left behind"
        );
    }
    let notes = r.notes.join("\n");
    assert!(
        notes.contains("exits.csv has no rows")
            && notes.contains("exits.svg, elution.svg and receptacle.svg are skipped"),
        "{notes}"
    );
    assert!(notes.contains("energy.csv absent"), "{notes}");
    let file = std::fs::read_to_string(dir.path().join("plots/notes.txt")).unwrap();
    assert_eq!(file.trim_end(), notes);
    // Once the run is complete again, the notes go.
    write_run(dir.path(), &LAW);
    assert!(
        !plot_run(dir.path())
            .unwrap()
            .iter()
            .any(|p| p.ends_with("notes.txt"))
    );
    assert!(!dir.path().join("plots/notes.txt").exists());
}
