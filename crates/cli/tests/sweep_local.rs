//! `tamis sweep` on this machine: plan → `run --local --jobs 2` → collect on a 6-run sweep of
//! tiny scenes; the table has every run, running or planning again does nothing, a different
//! plan is refused, status counts a dead task as failed, collect lists what is missing.

#[path = "common/sweep.rs"]
mod sweep;

use sweep::{attempts, collect, ids, plan, six_run_sweep, table, tamis_ok, tamis_out};

#[test]
fn plan_run_locally_and_collect_every_run_once() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let file = six_run_sweep(tmp.path());
    let dir = tmp.path().join("sweep");
    let said = plan(&file, &dir);
    assert!(said.contains("planned 6 runs"), "{said}");
    let ids = ids(&dir);
    assert_eq!(ids.len(), 6);
    // One resolved scene per run, named by its content hash.
    for id in &ids {
        let scene = dir.join("scenes").join(format!("{id}.toml"));
        assert!(scene.is_file(), "{} missing", scene.display());
        tamis_ok(&[&"scene", &"show", &scene]);
    }

    let out = tamis_ok(&[&"sweep", &"run", &dir, &"--local", &"--jobs", &"2"]);
    assert!(out.contains("6 started, 0 already done, 0 failed"), "{out}");
    let first = collect(&dir);
    let rows = table(&dir.join("results.csv"));
    assert_eq!(rows.len(), 6, "one row per run");
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r["status"], "done");
        assert_eq!(r["id"], ids[i]);
        // The swept value is the run's: the released particles are the swept count.
        assert_eq!(r["released"], r["blobs[0].count"]);
        assert!(
            !r["mean_exit_time_s"].is_empty(),
            "run {i} has no mean exit time"
        );
        // Every float is the summary's own, bit for bit.
        let s: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.join("runs").join(&ids[i]).join("run/summary.json"))
                .expect("summary.json"),
        )
        .expect("summary parses");
        let x: f64 = r["mean_exit_time_s"].parse().expect("a number");
        assert_eq!(
            x.to_bits(),
            s["mean_exit_time_s"].as_f64().expect("mean exit").to_bits()
        );
    }
    assert_eq!(
        rows.iter().map(|r| r["seed"].as_str()).collect::<Vec<_>>(),
        ["1", "2", "1", "2", "1", "2"]
    );
    let points = table(&dir.join("points.csv"));
    assert_eq!(points.len(), 3, "one point per count, over 2 seeds");
    assert!(points.iter().all(|p| p["done"] == "2"));
    let status = tamis_ok(&[&"sweep", &"status", &dir]);
    assert!(
        status.contains("6 runs: 6 done, 0 running, 0 failed, 0 missing"),
        "{status}"
    );

    // Running again runs nothing; planning the same sweep again changes nothing.
    let again = tamis_ok(&[&"sweep", &"run", &dir, &"--local", &"--jobs", &"2"]);
    assert!(again.contains("0 started, 6 already done"), "{again}");
    let same = plan(&file, &dir);
    assert!(same.contains("nothing changed"), "{same}");
    let task = tamis_ok(&[&"sweep", &"task", &dir, &"--index", &"3"]);
    assert!(task.contains("already done"), "{task}");
    assert!(
        ids.iter().all(|id| attempts(&dir, id) == 1),
        "a run ran twice"
    );
    assert_eq!(collect(&dir), first, "collecting again changed the table");

    // A different plan is refused, and accepted with --force (the shared runs are kept).
    std::fs::write(
        &file,
        "base = \"base.toml\"\nseeds = 2\n[sweep]\n\"blobs[0].count\" = [4, 8]\n",
    )
    .expect("sweep rewritten");
    let o = tamis_out(&[&"sweep", &"plan", &file, &"--out", &dir]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("holds another sweep plan") && err.contains("--force"),
        "{err}"
    );
    tamis_ok(&[&"sweep", &"plan", &file, &"--out", &dir, &"--force"]);
    let out = tamis_ok(&[&"sweep", &"run", &dir, &"--local"]);
    assert!(out.contains("4 runs: 0 started, 4 already done"), "{out}");
}

#[test]
fn status_and_collect_name_the_runs_not_done() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let file = six_run_sweep(tmp.path());
    let dir = tmp.path().join("sweep");
    plan(&file, &dir);
    let ids = ids(&dir);
    tamis_ok(&[&"sweep", &"task", &dir, &"--index", &"0"]);
    // A task that died: its status says running, but its process is gone.
    let dead = dir.join("runs").join(&ids[1]);
    std::fs::create_dir_all(&dead).expect("run folder");
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|h| h.trim().to_string())
        .unwrap_or_else(|_| "unknown".into());
    std::fs::write(
        dead.join("status"),
        format!("running host={host} pid=999999999\n"),
    )
    .expect("status");
    // A task that failed: its error line.
    let failed = dir.join("runs").join(&ids[2]);
    std::fs::create_dir_all(&failed).expect("run folder");
    std::fs::write(failed.join("status"), "failed: engine: it broke\n").expect("status");

    let s = tamis_ok(&[&"sweep", &"status", &dir]);
    assert!(
        s.contains("6 runs: 1 done, 0 running, 2 failed, 3 missing"),
        "{s}"
    );
    assert!(
        s.contains(&ids[1]) && s.contains("ended without finishing"),
        "{s}"
    );
    assert!(s.contains("engine: it broke"), "{s}");

    let o = tamis_out(&[
        &"sweep",
        &"collect",
        &dir,
        &"--plot",
        &"mean_exit_time_s:blobs[0].count",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    for id in &ids[1..] {
        assert!(err.contains(id.as_str()), "{id} not listed: {err}");
    }
    let rows = table(&dir.join("results.csv"));
    assert_eq!(rows.len(), 6, "a run not done keeps its row");
    let st: Vec<&str> = rows.iter().map(|r| r["status"].as_str()).collect();
    assert_eq!(
        st,
        ["done", "failed", "failed", "missing", "missing", "missing"]
    );
    assert!(
        dir.join("plots/mean_exit_time_s_vs_blobs_0__count.svg")
            .is_file()
    );
}
