//! Shared set-up of the tests that drive the real `tamis` binary.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

use tamis::scene::Scene;

/// The `tamis` binary of this build.
pub fn tamis() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_tamis"));
    // No bar in captured output, whatever the terminal.
    c.env("NO_COLOR", "1");
    c
}

/// A scene that runs in about a second: a 2 D × 5 D × 5 D Powell bed and `n` particles, the
/// thesis laws, stopped at `cap` s.
pub fn small_scene(n: i64, cap: f64) -> Scene {
    let mut s = Scene::small(2.0, 5.0, n);
    s.stop.time_cap = cap;
    s.outputs.checkpoint_wall_interval = 0.0;
    s
}

/// Writes `scene` as `dir/NAME` and returns its path.
pub fn write_scene(dir: &Path, name: &str, scene: &Scene) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, scene.to_toml().expect("scene renders")).expect("scene file written");
    p
}

/// The rows of a CSV file (header excluded), as strings.
pub fn rows(path: &Path) -> Vec<Vec<String>> {
    let mut r = csv::Reader::from_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    r.records()
        .map(|rec| {
            rec.expect("a well-formed row")
                .iter()
                .map(str::to_string)
                .collect()
        })
        .collect()
}

/// The parsed `summary.json` of a run folder.
pub fn summary(dir: &Path) -> serde_json::Value {
    let p = dir.join("summary.json");
    let text = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    serde_json::from_str(&text).expect("summary.json parses")
}

/// The summary without what depends on the machine (wall times, rates).
pub fn physics(mut s: serde_json::Value) -> serde_json::Value {
    for k in ["wall_s", "ns_per_particle_step", "ns_per_event", "phase_ns"] {
        s.as_object_mut().expect("an object").remove(k);
    }
    s
}

/// Runs `tamis run SCENE --out OUT` without progress and asserts it succeeds.
pub fn run_ok(scene: &Path, out: &Path) {
    let o = tamis()
        .args(["run", "--progress", "off", "--out"])
        .arg(out)
        .arg(scene)
        .output()
        .expect("tamis runs");
    assert!(
        o.status.success(),
        "tamis run {}: {}",
        scene.display(),
        String::from_utf8_lossy(&o.stderr)
    );
}

/// Starts `tamis run SCENE --out OUT` in the background (output discarded).
pub fn spawn_run(scene: &Path, out: &Path) -> std::process::Child {
    tamis()
        .args(["run", "--progress", "off", "--out"])
        .arg(out)
        .arg(scene)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("tamis starts")
}

/// Every file the two folders share is identical, but for the summary's timings.
pub fn assert_same_run(a: &Path, b: &Path) {
    for f in [
        "exits.csv",
        "passages.csv",
        "trapped.csv",
        "moments.csv",
        "energy.csv",
        "particles.pvd",
    ] {
        let (x, y) = (
            std::fs::read(a.join(f)).expect("first run's file"),
            std::fs::read(b.join(f)).expect("second run's file"),
        );
        assert!(x == y, "{f} differs between the runs");
    }
    assert_eq!(physics(summary(a)), physics(summary(b)));
}
