//! What `tamis run` writes, read back as a user would: energy.csv closes the balance, the
//! ParaView series parses with the same crate that wrote it and holds the particles still in
//! the box, and the event engine's folder says what its run cost.

mod common;

use std::path::Path;

use common::{rows, run_ok, small_scene, summary, tamis, write_scene};
use tamis_cli::output::vtk::{read_pvd, read_vtu};

/// The columns of energy.csv as numbers, by header name.
fn energy(dir: &Path) -> Vec<std::collections::HashMap<String, f64>> {
    let mut r = csv::Reader::from_path(dir.join("energy.csv")).expect("energy.csv");
    let header: Vec<String> = r
        .headers()
        .expect("header")
        .iter()
        .map(str::to_string)
        .collect();
    r.records()
        .map(|rec| {
            let rec = rec.expect("row");
            header
                .iter()
                .cloned()
                .zip(rec.iter().map(|v| v.parse::<f64>().expect("a number")))
                .collect()
        })
        .collect()
}

/// Largest |Σ columns − Σ columns at t = 0| over the rows, relative to the initial sum.
fn worst_residual(rows: &[std::collections::HashMap<String, f64>], columns: &[&str]) -> f64 {
    let sum =
        |r: &std::collections::HashMap<String, f64>| columns.iter().map(|c| r[*c]).sum::<f64>();
    let e0 = sum(&rows[0]);
    rows.iter()
        .map(|r| (sum(r) - e0).abs() / e0.abs())
        .fold(0.0, f64::max)
}

const ALL: [&str; 7] = [
    "kinetic_j",
    "potential_j",
    "elastic_normal_j",
    "elastic_tangential_j",
    "dissipated_normal_j",
    "dissipated_tangential_j",
    "exited_j",
];

#[test]
fn a_frictionless_elastic_run_keeps_its_energy_to_1e_6() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let mut s = small_scene(8, 0.15);
    s.contact.e_pg = 1.0;
    s.contact.e_pp = 1.0;
    s.contact.k_npp = s.contact.k_npg;
    s.contact.mu = 0.0;
    s.contact.tangential = tamis_soft::TangentialChoice::Frictionless;
    s.effects.friction = false;
    s.integrator = tamis_integrate::Scheme::VelocityVerletFull;
    // The balance of velocity Verlet closes as dt²: t_c/1000 brings it below 1e-6.
    s.dt_divisor = 1000.0;
    s.outputs.energy_interval = 1e-3;
    let file = write_scene(tmp.path(), "elastic.toml", &s);
    let out = tmp.path().join("run");
    run_ok(&file, &out);
    let e = energy(&out);
    assert!(e.len() > 100, "{} energy rows", e.len());
    // The check must have seen contacts: energy stored in springs at some row.
    assert!(
        e.iter().any(|r| r["elastic_normal_j"] > 0.0),
        "no contact during the run: the balance tests free fall only"
    );
    let worst = worst_residual(&e, &ALL);
    eprintln!("frictionless elastic run: worst |E(t) − E(0)| = {worst:.3e} of E(0)");
    assert!(worst <= 1e-6, "energy drifts by {worst:e} of E(0)");
    // total_j is the sum of the columns, as written.
    for r in &e {
        let sum: f64 = ALL.iter().map(|c| r[*c]).sum();
        assert!((r["total_j"] - sum).abs() <= 1e-15 * sum.abs().max(1.0));
    }
}

#[test]
fn a_damped_frictional_run_closes_its_balance_only_with_the_dissipated_terms() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let mut s = small_scene(8, 0.25);
    s.integrator = tamis_integrate::Scheme::VelocityVerletFull;
    s.outputs.energy_interval = 1e-3;
    let file = write_scene(tmp.path(), "damped.toml", &s);
    let out = tmp.path().join("run");
    run_ok(&file, &out);
    let e = energy(&out);
    let last = e.last().expect("rows");
    let lost = last["dissipated_normal_j"] + last["dissipated_tangential_j"];
    assert!(
        lost > 0.0,
        "nothing dissipated: the check below tests nothing"
    );
    let e0 = ALL.iter().map(|c| e[0][*c]).sum::<f64>().abs();
    let closed = worst_residual(&e, &ALL) * e0 / lost;
    let open = worst_residual(
        &e,
        &[
            "kinetic_j",
            "potential_j",
            "elastic_normal_j",
            "elastic_tangential_j",
            "exited_j",
        ],
    ) * e0
        / lost;
    eprintln!("damped run: residual {closed:.3e} of the dissipated energy, {open:.3e} without it");
    // The soft engine's measured residual for this integrator is ~3e-4 of the dissipation.
    assert!(
        closed < 2e-3,
        "balance open by {closed:e} of the dissipation"
    );
    assert!(
        open > 0.5,
        "dropping the dissipated terms left the balance closed ({open:e})"
    );
}

#[test]
fn the_paraview_series_reads_back_with_the_particles_in_the_box() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let mut s = small_scene(20, 0.6);
    s.outputs.vtk_interval = 0.05;
    let bed_spheres = s.build().expect("scene builds").system.bed.len();
    let file = write_scene(tmp.path(), "scene.toml", &s);
    let out = tmp.path().join("run");
    run_ok(&file, &out);
    let series = read_pvd(&out.join("particles.pvd")).expect("pvd parses");
    let end = summary(&out)["simulated_s"].as_f64().expect("simulated_s");
    // One snapshot at t0 and one per 0.05 s of the run.
    assert_eq!(
        series.len(),
        (end / 0.05).floor() as usize + 1,
        "{series:?}"
    );
    let exits: Vec<(u32, f64)> = rows(&out.join("exits.csv"))
        .iter()
        .map(|r| (r[0].parse().expect("id"), r[1].parse().expect("t")))
        .collect();
    assert!(!exits.is_empty(), "no exits: the counts below test nothing");
    for (t, file) in &series {
        let back = read_vtu(&out.join(file)).expect("vtu parses");
        let gone: Vec<u32> = exits.iter().filter(|e| e.1 <= *t).map(|e| e.0).collect();
        assert_eq!(back.ids.len(), 20 - gone.len(), "snapshot at {t} s");
        let mut ids = back.ids.clone();
        ids.sort_unstable();
        ids.dedup();
        assert_eq!(ids.len(), back.ids.len(), "a particle twice at {t} s");
        assert!(
            ids.iter().all(|id| !gone.contains(id)),
            "an exited particle at {t} s"
        );
        assert!(back.radius.iter().all(|&r| (r - 0.0008).abs() < 1e-12));
    }
    let bed = read_vtu(&out.join("bed.vtu")).expect("bed.vtu parses");
    assert_eq!(bed.ids.len(), bed_spheres);
}

#[test]
fn the_event_engine_reports_events_and_says_what_it_drops() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let file = write_scene(tmp.path(), "scene.toml", &small_scene(10, 0.6));
    let out = tmp.path().join("run");
    let run = tamis()
        .args(["run", "--progress", "off", "--set", "engine=event", "--out"])
        .arg(&out)
        .arg(&file)
        .output()
        .expect("tamis runs");
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");
    assert!(
        stderr.contains("friction (mu = 0.3) and rotation are dropped"),
        "{stderr}"
    );
    let s = summary(&out);
    assert_eq!(s["engine"], "event");
    assert!(s["events"].as_u64().expect("events") > 0);
    assert!(s["ns_per_event"].as_f64().is_some());
    assert!(s["dt_s"].is_null() && s["steps"].is_null() && s["ns_per_particle_step"].is_null());
    assert_eq!(
        rows(&out.join("exits.csv")).len() as u64,
        s["exited"].as_u64().expect("exited")
    );
    assert!(
        !out.join("energy.csv").exists(),
        "the event engine has no energy ledger"
    );
}
