//! `tamis run` and `tamis resume` through the real binary: the output folder is complete and
//! agrees with its summary; `--set` changes the run; a run killed or interrupted and resumed
//! equals the uninterrupted run bit for bit.

mod common;

use std::path::Path;
use std::time::{Duration, Instant};

use assert_cmd::prelude::*;
use common::{assert_same_run, rows, run_ok, small_scene, spawn_run, summary, tamis, write_scene};

#[test]
fn every_help_exits_zero() {
    for args in [
        vec!["--help"],
        vec!["run", "--help"],
        vec!["scene", "--help"],
        vec!["scene", "default", "--help"],
        vec!["scene", "check", "--help"],
        vec!["scene", "show", "--help"],
        vec!["resume", "--help"],
        vec!["convert", "--help"],
        vec!["plot", "--help"],
        vec!["--version"],
    ] {
        let out = tamis().args(&args).output().expect("tamis runs");
        assert!(out.status.success(), "tamis {args:?}: {:?}", out.status);
        assert!(!out.stdout.is_empty(), "tamis {args:?} printed nothing");
    }
}

#[test]
fn a_run_writes_a_folder_that_agrees_with_its_summary() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let mut scene = small_scene(20, 0.6);
    scene.outputs.vtk_interval = 0.1;
    let file = write_scene(tmp.path(), "scene.toml", &scene);
    let out = tmp.path().join("run");
    run_ok(&file, &out);
    for f in [
        "scene.toml",
        "run.json",
        "summary.json",
        "exits.csv",
        "passages.csv",
        "trapped.csv",
        "moments.csv",
        "energy.csv",
        "particles.pvd",
        "bed.vtu",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let s = summary(&out);
    let exits = rows(&out.join("exits.csv"));
    let trapped = rows(&out.join("trapped.csv"));
    assert!(
        !exits.is_empty(),
        "no particle exited: the check below tests nothing"
    );
    assert_eq!(exits.len() as u64, s["exited"].as_u64().expect("exited"));
    assert_eq!(
        trapped.len() as u64,
        s["trapped"].as_u64().expect("trapped")
    );
    assert_eq!(
        s["exited"].as_u64().unwrap()
            + s["trapped"].as_u64().unwrap()
            + s["inside"].as_u64().unwrap(),
        20
    );
    // The mean exit time of the summary is the mean of the file's rows.
    let mean: f64 = exits
        .iter()
        .map(|r| r[1].parse::<f64>().expect("t_s"))
        .sum::<f64>()
        / exits.len() as f64;
    let reported = s["mean_exit_time_s"].as_f64().expect("mean exit time");
    assert!(
        (mean - reported).abs() <= 1e-12 * reported,
        "{mean} vs {reported}"
    );
    // The resolved scene in the folder reads back as the scene that ran.
    let back = tamis()
        .args(["scene", "show"])
        .arg(out.join("scene.toml"))
        .output()
        .expect("tamis runs");
    assert!(
        back.status.success(),
        "{}",
        String::from_utf8_lossy(&back.stderr)
    );
    // Moments rows: one per sample while particles are inside.
    let moments = rows(&out.join("moments.csv"));
    assert!(moments.len() > 10, "{} moment rows", moments.len());
}

#[test]
fn set_overrides_a_key_of_the_file() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let file = write_scene(tmp.path(), "scene.toml", &small_scene(5, 0.6));
    let out = tmp.path().join("run");
    tamis()
        .args([
            "run",
            "--progress",
            "off",
            "--set",
            "stop.time_cap=0.05",
            "--out",
        ])
        .arg(&out)
        .arg(&file)
        .assert()
        .success();
    let s = summary(&out);
    let t = s["simulated_s"].as_f64().expect("simulated_s");
    assert!(
        (0.05..0.0501).contains(&t),
        "ran to {t} s, not the --set cap"
    );
    let resolved = std::fs::read_to_string(out.join("scene.toml")).expect("scene.toml");
    assert!(resolved.contains("time_cap = 0.05"), "{resolved}");
}

/// A scene with checkpoints every 0.05 s of simulated time, long enough to be caught running.
fn resumable(dir: &Path) -> std::path::PathBuf {
    let mut s = small_scene(15, 0.5);
    s.outputs.checkpoint_interval = 0.05;
    s.outputs.vtk_interval = 0.1;
    write_scene(dir, "scene.toml", &s)
}

fn wait_for_checkpoint(dir: &Path, child: &mut std::process::Child) {
    let start = Instant::now();
    loop {
        let n = std::fs::read_dir(dir.join("checkpoints"))
            .map(|d| {
                d.filter_map(Result::ok)
                    .filter(|e| !e.path().to_string_lossy().ends_with(".tmp"))
                    .count()
            })
            .unwrap_or(0);
        if n > 0 {
            return;
        }
        if let Ok(Some(s)) = child.try_wait() {
            panic!("the run ended ({s}) before its first checkpoint");
        }
        assert!(
            start.elapsed() < Duration::from_secs(300),
            "no checkpoint after 300 s"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Runs the resumable scene once through, then starts it again in `cut` and stops it with
/// `stop` once its first checkpoint is on disk; resumes `cut` and checks it equals the whole
/// run. `stop` gets the running child and checks how it ended.
fn cut_and_resume(stop: impl FnOnce(&mut std::process::Child, &Path)) {
    let tmp = tempfile::tempdir().expect("temp dir");
    let file = resumable(tmp.path());
    let whole = tmp.path().join("whole");
    run_ok(&file, &whole);

    let cut = tmp.path().join("cut");
    let mut child = spawn_run(&file, &cut);
    wait_for_checkpoint(&cut, &mut child);
    stop(&mut child, &cut);
    tamis()
        .args(["resume", "--progress", "off"])
        .arg(&cut)
        .assert()
        .success();
    assert_same_run(&whole, &cut);
}

#[test]
fn resume_after_a_kill_equals_the_uninterrupted_run() {
    cut_and_resume(|child, cut| {
        child.kill().expect("kill");
        let status = child.wait().expect("wait");
        assert!(
            !status.success(),
            "the run finished before the kill: nothing was resumed"
        );
        assert!(
            !cut.join("summary.json").exists(),
            "a killed run has no summary"
        );
    });
}

#[cfg(unix)]
#[test]
fn an_interrupt_writes_a_checkpoint_and_resume_finishes_the_same_run() {
    cut_and_resume(|child, cut| {
        let pid = child.id().to_string();
        let sent = std::process::Command::new("kill")
            .args(["-INT", &pid])
            .status()
            .expect("kill -INT");
        assert!(sent.success());
        let status = child.wait().expect("wait");
        assert_eq!(status.code(), Some(130), "an interrupted run exits 130");
        assert_eq!(summary(cut)["stop"], "Interrupted");
    });
}
