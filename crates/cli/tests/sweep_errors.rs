//! Every `tamis sweep` mistake: its exit status and a message naming the file, the key or the
//! value and how to fix it; `--help` of every sweep subcommand exits 0.

#[path = "common/sweep.rs"]
mod sweep;

use sweep::{plan, six_run_sweep, tamis, tamis_out};

#[test]
fn every_sweep_help_exits_zero() {
    for sub in [
        "", "plan", "run", "slurm", "parallel", "task", "status", "collect",
    ] {
        let mut args = vec!["sweep"];
        if !sub.is_empty() {
            args.push(sub);
        }
        args.push("--help");
        let o = tamis().args(&args).output().expect("tamis runs");
        assert!(o.status.success(), "tamis {args:?}: {:?}", o.status);
        assert!(!o.stdout.is_empty(), "tamis {args:?} printed nothing");
    }
}

/// Runs `tamis ARGS` in `cwd` and checks the status and that stderr holds every `needle`.
fn refused(cwd: &std::path::Path, args: &[&str], code: i32, needles: &[&str]) {
    let o = tamis()
        .current_dir(cwd)
        .args(args)
        .output()
        .expect("tamis runs");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(code), "tamis {args:?}: {err}");
    assert!(err.starts_with("error: "), "tamis {args:?}: {err}");
    assert!(!err.contains("panicked"), "tamis {args:?}: {err}");
    for n in needles {
        assert!(err.contains(n), "tamis {args:?}: `{n}` not in: {err}");
    }
}

#[test]
fn sweep_mistakes_name_the_key_and_the_fix() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let d = tmp.path();
    six_run_sweep(d);
    let write = |name: &str, text: &str| std::fs::write(d.join(name), text).expect("written");
    write(
        "bad_value.toml",
        "base = \"base.toml\"\n[sweep]\n\"contact.e_pg\" = [0.5, 1.5]\n",
    );
    refused(
        d,
        &["sweep", "plan", "bad_value.toml", "--out", "o1"],
        1,
        &["bad_value.toml", "contact.e_pg = 1.5", "must lie in (0, 1]"],
    );
    assert!(
        !d.join("o1/manifest.csv").exists(),
        "a refused plan wrote a manifest"
    );
    write("bad_key.toml", "[sweep]\n\"contact.e_gp\" = [0.5]\n");
    refused(
        d,
        &["sweep", "plan", "bad_key.toml", "--out", "o2"],
        1,
        &["contact.e_gp", "did you mean `e_pg`?"],
    );
    write("bad_top.toml", "seed = 3\n");
    refused(
        d,
        &["sweep", "plan", "bad_top.toml", "--out", "o3"],
        1,
        &[
            "bad_top.toml: seed: unknown key",
            "base, seeds, set, sweep, slurm",
        ],
    );
    write(
        "bad_range.toml",
        "[sweep]\n\"contact.e_pg\" = { from = 0.5, to = 0.9 }\n",
    );
    refused(
        d,
        &["sweep", "plan", "bad_range.toml", "--out", "o4"],
        1,
        &[
            "sweep.\"contact.e_pg\"",
            "no `steps`",
            "{ from = a, to = b, steps = n }",
        ],
    );
    write("bad_time.toml", "[slurm]\ntime = \"one hour\"\n");
    refused(
        d,
        &["sweep", "plan", "bad_time.toml", "--out", "o5"],
        1,
        &["bad_time.toml", "slurm.time", "HH:MM:SS"],
    );
    write("no_base.toml", "base = \"nothere.toml\"\n");
    refused(
        d,
        &["sweep", "plan", "no_base.toml", "--out", "o6"],
        1,
        &[
            "no_base.toml",
            "base",
            "nothere.toml",
            "relative to the sweep file",
        ],
    );
    refused(
        d,
        &["sweep", "plan", "missing.toml", "--out", "o7"],
        1,
        &["missing.toml"],
    );
    std::fs::create_dir(d.join("full")).expect("folder");
    write("full/other.txt", "x");
    refused(
        d,
        &["sweep", "plan", "sweep.toml", "--out", "full"],
        1,
        &["full", "not empty", "--force"],
    );

    plan(&d.join("sweep.toml"), &d.join("s"));
    refused(
        d,
        &["sweep", "task", "s", "--index", "9"],
        2,
        &["--index 9", "0 to 5"],
    );
    let o = tamis()
        .current_dir(d)
        .args(["sweep", "task", "s"])
        .env_remove("SLURM_ARRAY_TASK_ID")
        .output()
        .expect("tamis runs");
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("SLURM_ARRAY_TASK_ID"));
    let o = tamis()
        .current_dir(d)
        .args(["sweep", "task", "s"])
        .env("SLURM_ARRAY_TASK_ID", "x")
        .output()
        .expect("tamis runs");
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("SLURM_ARRAY_TASK_ID = \"x\""));
    refused(d, &["sweep", "run", "s"], 2, &["--local"]);
    refused(
        d,
        &["sweep", "run", "s", "--local", "--jobs", "0"],
        2,
        &["--jobs 0"],
    );
    refused(
        d,
        &["sweep", "parallel", "s", "--jobs", "0"],
        2,
        &["--jobs 0"],
    );
    for cmd in ["status", "collect", "slurm", "parallel"] {
        refused(
            d,
            &["sweep", cmd, "base.toml"],
            1,
            &["not a sweep folder", "tamis sweep plan"],
        );
    }
    refused(
        d,
        &["sweep", "collect", "s", "--plot", "mean_exit_time_s"],
        2,
        &["--plot mean_exit_time_s", "FIELD:KEY"],
    );
    tamis_out(&[&"sweep", &"task", &d.join("s"), &"--index", &"0"]);
    refused(
        d,
        &["sweep", "collect", "s", "--plot", "nope:blobs[0].count"],
        2,
        &["`nope` is not a field", "numeric fields: released"],
    );
    refused(
        d,
        &["sweep", "collect", "s", "--plot", "exited:contact.e_pg"],
        2,
        &[
            "`contact.e_pg` is not a swept key",
            "swept keys: blobs[0].count",
        ],
    );
    // A manifest damaged by hand names its line.
    let m = std::fs::read_to_string(d.join("s/manifest.csv")).expect("manifest");
    std::fs::write(
        d.join("s/manifest.csv"),
        m.replacen(",scene,", ",sceen,", 1),
    )
    .expect("manifest");
    refused(
        d,
        &["sweep", "status", "s"],
        1,
        &["manifest.csv: line 2", "kind"],
    );
    std::fs::write(d.join("s/manifest.csv"), m).expect("manifest");
    // No sbatch on PATH: the job file is written and the message says where to submit it.
    let o = tamis()
        .current_dir(d)
        .args(["sweep", "slurm", "s", "--submit"])
        .env("PATH", d)
        .output()
        .expect("tamis runs");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("sbatch: cannot run it") && err.contains("job.sbatch"),
        "{err}"
    );
    assert!(d.join("s/job.sbatch").is_file());
}
