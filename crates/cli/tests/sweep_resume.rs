//! A sweep task killed mid-run leaves nothing that looks finished, and the next task resumes it
//! from its last checkpoint to the same result as an uninterrupted task, bit for bit.

mod common;
#[path = "common/sweep.rs"]
mod sweep;

use std::path::Path;
use std::process::Stdio;
use std::time::{Duration, Instant};

use common::{assert_same_run, small_scene, write_scene};
use sweep::{ids, plan, tamis, tamis_ok};

/// A soft-engine sweep of one run with a checkpoint every 0.05 s of simulated time.
fn resumable_sweep(dir: &Path) -> std::path::PathBuf {
    let mut s = small_scene(15, 0.5);
    s.outputs.checkpoint_interval = 0.05;
    s.outputs.vtk_interval = 0.1;
    write_scene(dir, "base.toml", &s);
    let file = dir.join("sweep.toml");
    std::fs::write(&file, "base = \"base.toml\"\nseeds = [7]\n").expect("sweep written");
    file
}

fn checkpoints(run: &Path) -> usize {
    std::fs::read_dir(run.join("checkpoints"))
        .map(|d| {
            d.filter_map(Result::ok)
                .filter(|e| e.path().extension().is_some_and(|x| x == "ckpt"))
                .count()
        })
        .unwrap_or(0)
}

#[test]
fn a_killed_task_resumes_to_the_uninterrupted_result() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let file = resumable_sweep(tmp.path());
    let whole = tmp.path().join("whole");
    let cut = tmp.path().join("cut");
    plan(&file, &whole);
    plan(&file, &cut);
    let id = ids(&whole)[0].clone();
    assert_eq!(
        ids(&cut),
        vec![id.clone()],
        "the same plan has the same run id"
    );
    tamis_ok(&[&"sweep", &"task", &whole, &"--index", &"0"]);

    let mut child = tamis()
        .args(["sweep", "task"])
        .arg(&cut)
        .args(["--index", "0"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("tamis starts");
    let partial = cut.join("runs").join(&id).join("run.partial");
    let start = Instant::now();
    while checkpoints(&partial) == 0 {
        if let Ok(Some(s)) = child.try_wait() {
            panic!("the task ended ({s}) before its first checkpoint");
        }
        assert!(
            start.elapsed() < Duration::from_secs(300),
            "no checkpoint after 300 s"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().expect("kill");
    let status = child.wait().expect("wait");
    assert!(
        !status.success(),
        "the task finished before the kill: nothing to resume"
    );

    // Nothing looks finished: no result folder, and status reports the dead task.
    let rd = cut.join("runs").join(&id);
    assert!(!rd.join("run").exists(), "a killed task left a result");
    let s = tamis_ok(&[&"sweep", &"status", &cut]);
    assert!(
        s.contains("1 failed") && s.contains("ended without finishing"),
        "{s}"
    );

    let again = tamis_ok(&[&"sweep", &"task", &cut, &"--index", &"0"]);
    assert!(again.contains("resumed from its checkpoint"), "{again}");
    let (a, b) = (whole.join("runs").join(&id).join("run"), rd.join("run"));
    assert_same_run(&a, &b);
    assert_eq!(
        std::fs::read_to_string(rd.join("attempts.log"))
            .expect("attempts")
            .lines()
            .count(),
        2
    );
    assert_eq!(sweep::collect(&whole), sweep::collect(&cut));
}
