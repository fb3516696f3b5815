//! The validation campaign as a sweep folder: `tamis_cli::sweep::export_runs` writes one
//! `spec.json` per run and a manifest of `kind = validate` lines; a task run by hand as a Slurm
//! array task (`SLURM_ARRAY_TASK_ID`) stores the same record as `campaign::execute`.

#[path = "common/sweep.rs"]
mod sweep;

use sweep::{table, tamis, tamis_ok};
use tamis_cli::sweep::{SweepLimits, export_runs};
use tamis_validate::scenes::Percolation;
use tamis_validate::{RunSpec, Store};

fn tiny_campaign() -> Vec<RunSpec> {
    let p = Percolation {
        h_over_d: 4.0,
        lateral_over_d: 5.0,
        time_cap: 1.0,
        ..Percolation::ed(8, 1)
    };
    let mut specs = p.seeds(&[1, 2]);
    // A run shared by two figures is exported once.
    specs.push(specs[0].clone());
    specs
}

/// The record as JSON without its wall time (the only field that depends on the machine).
fn without_wall(r: &tamis_validate::RunRecord) -> serde_json::Value {
    let mut v = serde_json::to_value(r).expect("a record serialises");
    v["wall_s"] = serde_json::Value::from(0.0);
    v
}

#[test]
fn an_exported_validation_run_stores_the_record_execute_makes() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let dir = tmp.path().join("campaign");
    let specs = tiny_campaign();
    let limits = SweepLimits {
        time: Some("00:10:00".into()),
        ..SweepLimits::default()
    };
    let r = export_runs(&dir, &specs, &limits).expect("exported");
    assert_eq!((r.combinations, r.runs, r.unchanged), (3, 2, false));
    assert!(export_runs(&dir, &specs, &limits).expect("again").unchanged);
    let other = export_runs(&dir, &specs[..1], &limits).expect_err("another campaign");
    assert!(
        other.to_string().contains("holds another sweep plan"),
        "{other}"
    );

    let manifest = table(&dir.join("manifest.csv"));
    assert_eq!(manifest.len(), 2);
    assert!(manifest.iter().all(|m| m["kind"] == "validate"));
    assert_eq!(manifest[1]["id"], specs[1].key().0);
    let spec_file = dir.join(&manifest[1]["path"]);
    let back = RunSpec::from_text(&std::fs::read_to_string(&spec_file).expect("spec.json"))
        .expect("spec reads back");
    assert_eq!(back, specs[1]);

    // Task 1, as Slurm would start it.
    let o = tamis()
        .args(["sweep", "task"])
        .arg(&dir)
        .env("SLURM_ARRAY_TASK_ID", "1")
        .output()
        .expect("tamis runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stored = Store::open(dir.join("store"))
        .expect("store")
        .load(&specs[1].key())
        .expect("the task stored its record");
    assert!(stored.error.is_none(), "{:?}", stored.error);
    let direct = tamis_validate::campaign::execute(&specs[1], tamis_cli::provenance().1);
    assert_eq!(without_wall(&stored), without_wall(&direct));

    // Only that run is done; the task again skips it; collect lists the other as missing.
    let s = tamis_ok(&[&"sweep", &"status", &dir]);
    assert!(
        s.contains("2 runs: 1 done, 0 running, 0 failed, 1 missing"),
        "{s}"
    );
    let again = tamis()
        .args(["sweep", "task"])
        .arg(&dir)
        .env("SLURM_ARRAY_TASK_ID", "1")
        .output()
        .expect("tamis runs");
    assert!(String::from_utf8_lossy(&again.stdout).contains("already done"));
    let o = tamis()
        .args(["sweep", "collect"])
        .arg(&dir)
        .output()
        .expect("tamis runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains(&specs[0].key().0));
    let rows = table(&dir.join("results.csv"));
    assert_eq!(rows[0]["status"], "missing");
    assert_eq!(rows[1]["status"], "done");
    assert_eq!(
        rows[1]["simulated_s"]
            .parse::<f64>()
            .expect("a number")
            .to_bits(),
        direct.simulated_s.to_bits()
    );
}
