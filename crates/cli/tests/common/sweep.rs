//! Shared set-up of the `tamis sweep` tests: a 6-run sweep of tiny event-engine scenes, and
//! running the binary's sweep commands.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Output;

use tamis::scene::{EngineKind, Scene};

/// The `tamis` binary of this build, without a progress bar.
pub fn tamis() -> std::process::Command {
    let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_tamis"));
    c.env("NO_COLOR", "1");
    c
}

/// A tiny event-engine scene (a 2 D × 5 D × 5 D bed, `n` particles, 0.6 s at most): each run
/// takes a few hundredths of a second.
pub fn tiny_event(n: i64) -> Scene {
    let mut s = Scene::small(2.0, 5.0, n);
    s.engine = EngineKind::Event;
    s.effects.friction = false;
    s.stop.time_cap = 0.6;
    s.outputs.checkpoint_wall_interval = 0.0;
    s.outputs.energy_interval = 0.0;
    s
}

/// Writes `dir/base.toml` (a tiny event scene) and `dir/sweep.toml` sweeping
/// `blobs[0].count` over 3 values × 2 seeds = 6 runs, with Slurm limits; returns the sweep
/// file.
pub fn six_run_sweep(dir: &Path) -> PathBuf {
    std::fs::write(
        dir.join("base.toml"),
        tiny_event(5).to_toml().expect("scene renders"),
    )
    .expect("base written");
    let sweep = dir.join("sweep.toml");
    std::fs::write(
        &sweep,
        "base = \"base.toml\"\nseeds = 2\n[sweep]\n\"blobs[0].count\" = [4, 8, 12]\n[slurm]\ntime = \"00:05:00\"\nmem = \"100M\"\nmax_parallel = 4\n",
    )
    .expect("sweep written");
    sweep
}

/// Runs `tamis ARGS…` and returns its output.
pub fn tamis_out(args: &[&dyn AsRef<std::ffi::OsStr>]) -> Output {
    let mut c = tamis();
    for a in args {
        c.arg(a);
    }
    c.output().expect("tamis runs")
}

/// Runs `tamis ARGS…` and asserts it succeeds; returns its stdout.
pub fn tamis_ok(args: &[&dyn AsRef<std::ffi::OsStr>]) -> String {
    let o = tamis_out(args);
    assert!(
        o.status.success(),
        "tamis {:?}: {}\n{}",
        args.iter()
            .map(|a| a.as_ref().to_owned())
            .collect::<Vec<_>>(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// `tamis sweep plan SWEEP --out DIR`.
pub fn plan(sweep: &Path, dir: &Path) -> String {
    tamis_ok(&[&"sweep", &"plan", &sweep, &"--out", &dir])
}

/// `tamis sweep collect DIR` and the bytes of `DIR/results.csv`.
pub fn collect(dir: &Path) -> Vec<u8> {
    tamis_ok(&[&"sweep", &"collect", &dir]);
    std::fs::read(dir.join("results.csv")).expect("results.csv")
}

/// The run ids of a sweep folder's manifest, by index.
pub fn ids(dir: &Path) -> Vec<String> {
    let mut r = csv::Reader::from_path(dir.join("manifest.csv")).expect("manifest.csv");
    r.records()
        .map(|rec| rec.expect("a manifest line")[1].to_string())
        .collect()
}

/// Lines of `runs/<id>/attempts.log`: how many tasks started the run.
pub fn attempts(dir: &Path, id: &str) -> usize {
    std::fs::read_to_string(dir.join("runs").join(id).join("attempts.log"))
        .map(|t| t.lines().count())
        .unwrap_or(0)
}

/// Rows of a CSV file as maps from column to value.
pub fn table(path: &Path) -> Vec<std::collections::BTreeMap<String, String>> {
    let mut r = csv::Reader::from_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let head: Vec<String> = r
        .headers()
        .expect("a header")
        .iter()
        .map(str::to_string)
        .collect();
    r.records()
        .map(|rec| {
            head.iter()
                .cloned()
                .zip(rec.expect("a row").iter().map(str::to_string))
                .collect()
        })
        .collect()
}

/// Whether the cluster tools must be there (`TAMIS_REQUIRE_CLUSTER_TOOLS=1`, set by `.ci/run`).
pub fn tools_required() -> bool {
    std::env::var("TAMIS_REQUIRE_CLUSTER_TOOLS").is_ok_and(|v| v == "1")
}

/// The first of `tools` not found on `PATH` (or in `/usr/sbin`, `/sbin`).
pub fn missing_tool(tools: &[&str]) -> Option<String> {
    tools
        .iter()
        .find(|t| find_tool(t).is_none())
        .map(|t| t.to_string())
}

/// The path of `tool`, searched on `PATH` then in `/usr/sbin` and `/sbin` (daemons).
pub fn find_tool(tool: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH").unwrap_or_default();
    std::env::split_paths(&path)
        .chain(["/usr/sbin".into(), "/sbin".into(), "/usr/local/sbin".into()])
        .map(|d| d.join(tool))
        .find(|p| p.is_file())
}
