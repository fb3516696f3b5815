//! The cluster executors on this machine: GNU parallel runs the 6-run sweep, and a real Slurm
//! (munged, slurmctld and slurmd started here with a minimal configuration in a temporary
//! folder) runs it as a job array submitted with `sbatch --wait`. Both tables equal the local
//! executor's bit for bit; after two results are deleted, a resubmission runs only those two.
//!
//! The tests install nothing: without the tools they print why and pass, unless
//! `TAMIS_REQUIRE_CLUSTER_TOOLS=1` (set by `.ci/run`, which installs them), then they fail.

#[path = "common/sweep.rs"]
mod sweep;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use sweep::{
    attempts, collect, find_tool, ids, missing_tool, plan, six_run_sweep, tamis_ok, tools_required,
};

/// Whether the test can go on: every tool is there; else it says why (and fails when the
/// tools are required).
fn tools_present(test: &str, tools: &[&str]) -> bool {
    match missing_tool(tools) {
        None => true,
        Some(t) => {
            assert!(
                !tools_required(),
                "{test}: `{t}` is not installed but TAMIS_REQUIRE_CLUSTER_TOOLS=1 \
                 (apt-get install slurm-wlm munge parallel)"
            );
            eprintln!(
                "{test}: skipped: `{t}` is not installed (apt-get install slurm-wlm munge \
                 parallel; set TAMIS_REQUIRE_CLUSTER_TOOLS=1 to make this a failure)"
            );
            false
        }
    }
}

/// The 6-run sweep planned into `name` and a second folder run by the local executor; returns
/// both folders and the local table.
fn planned_with_reference(tmp: &Path, name: &str) -> (PathBuf, Vec<u8>) {
    let file = six_run_sweep(tmp);
    let local = tmp.join("local");
    plan(&file, &local);
    tamis_ok(&[&"sweep", &"run", &local, &"--local", &"--jobs", &"2"]);
    let reference = collect(&local);
    let dir = tmp.join(name);
    plan(&file, &dir);
    (dir, reference)
}

/// Deletes the results of runs 1 and 4; returns the ids of all runs.
fn delete_two(dir: &Path) -> Vec<String> {
    let ids = ids(dir);
    for i in [1, 4] {
        std::fs::remove_dir_all(dir.join("runs").join(&ids[i]).join("run")).expect("deleted");
    }
    ids
}

fn assert_only_two_ran_again(dir: &Path, ids: &[String]) {
    for (i, id) in ids.iter().enumerate() {
        let want = if i == 1 || i == 4 { 2 } else { 1 };
        assert_eq!(
            attempts(dir, id),
            want,
            "run {i} started {} time(s)",
            attempts(dir, id)
        );
    }
}

#[test]
fn gnu_parallel_runs_the_sweep_to_the_local_table() {
    if !tools_present("gnu_parallel", &["parallel"]) {
        return;
    }
    let tmp = tempfile::tempdir().expect("temp dir");
    let (dir, reference) = planned_with_reference(tmp.path(), "parallel");
    let out = tamis_ok(&[&"sweep", &"parallel", &dir, &"--jobs", &"2"]);
    assert!(
        out.contains("parallel --jobs 2 --joblog") && out.contains("--resume-failed"),
        "{out}"
    );
    let jobs = std::fs::read_to_string(dir.join("jobs.txt")).expect("jobs.txt");
    assert_eq!(jobs.lines().count(), 6);
    let script = std::fs::read_to_string(dir.join("parallel.sh")).expect("parallel.sh");
    assert!(script.contains("--sshloginfile"), "{script}");
    let run = |what: &str| {
        let o = Command::new("sh")
            .arg(dir.join("parallel.sh"))
            .stdin(Stdio::null())
            .output()
            .expect("sh runs");
        assert!(
            o.status.success(),
            "{what}: {}\n{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        );
    };
    let t = Instant::now();
    run("parallel");
    eprintln!(
        "gnu_parallel: 6 tasks in {:.2} s",
        t.elapsed().as_secs_f64()
    );
    assert_eq!(
        collect(&dir),
        reference,
        "GNU parallel's table differs from the local one"
    );
    let joblog = std::fs::read_to_string(dir.join("parallel.joblog")).expect("joblog");
    assert_eq!(
        joblog.lines().count(),
        7,
        "a header and one line per task: {joblog}"
    );

    // The joblog remembers the done tasks; without it, the tasks themselves skip what is done.
    let ids = delete_two(&dir);
    std::fs::remove_file(dir.join("parallel.joblog")).expect("joblog removed");
    run("parallel again");
    assert_only_two_ran_again(&dir, &ids);
    assert_eq!(collect(&dir), reference);
}

/// The daemons this test started, stopped when it ends (also when it fails).
struct Daemons {
    children: Vec<(String, Child)>,
    dir: PathBuf,
}

impl Drop for Daemons {
    fn drop(&mut self) {
        // slurmd first, then the controller, then munge.
        for (name, c) in self.children.iter_mut().rev() {
            let _ = Command::new("kill")
                .args(["-TERM", &c.id().to_string()])
                .status();
            let t = Instant::now();
            while t.elapsed() < Duration::from_secs(10) {
                if let Ok(Some(_)) = c.try_wait() {
                    break;
                }
                std::thread::sleep(Duration::from_millis(50));
            }
            if !matches!(c.try_wait(), Ok(Some(_))) {
                eprintln!("slurm test: {name} did not stop on SIGTERM; killing it");
                let _ = c.kill();
                let _ = c.wait();
            }
        }
    }
}

impl Daemons {
    fn start(&mut self, name: &str, cmd: &mut Command) {
        let log = std::fs::File::create(self.dir.join(format!("{name}.out"))).expect("log");
        let child = cmd
            .stdin(Stdio::null())
            .stdout(log.try_clone().expect("log"))
            .stderr(log)
            .spawn()
            .unwrap_or_else(|e| panic!("{name} does not start: {e}"));
        self.children.push((name.to_string(), child));
    }

    /// The daemons' logs, for a failure message.
    fn logs(&self) -> String {
        let mut s = String::new();
        for f in [
            "munged.out",
            "slurmctld.out",
            "slurmd.out",
            "slurmctld.log",
            "slurmd.log",
        ] {
            if let Ok(t) = std::fs::read_to_string(self.dir.join(f)) {
                let tail: Vec<&str> = t.lines().rev().take(15).collect();
                s += &format!("--- {f}\n");
                for l in tail.into_iter().rev() {
                    s += l;
                    s += "\n";
                }
            }
        }
        s
    }
}

/// A TCP port nobody listens on now.
fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .expect("a free port")
}

fn host_name() -> String {
    let o = Command::new("hostname").arg("-s").output();
    match o {
        Ok(o) if o.status.success() && !o.stdout.is_empty() => {
            String::from_utf8_lossy(&o.stdout).trim().to_string()
        }
        _ => std::fs::read_to_string("/proc/sys/kernel/hostname")
            .expect("a host name")
            .trim()
            .to_string(),
    }
}

/// Starts munged, slurmctld and slurmd with everything under `dir`; returns the guard and
/// the configuration file.
fn start_slurm(dir: &Path) -> (Daemons, PathBuf) {
    use std::os::unix::fs::PermissionsExt;
    let mut d = Daemons {
        children: Vec::new(),
        dir: dir.to_path_buf(),
    };
    for sub in ["state", "spool", "munge"] {
        std::fs::create_dir_all(dir.join(sub)).expect("folder");
    }
    // munged checks that the key is the owner's alone and that the socket's folders are
    // reachable.
    std::fs::set_permissions(dir, std::fs::Permissions::from_mode(0o755)).expect("chmod");
    let key = dir.join("munge/munge.key");
    let mut bytes = vec![0u8; 1024];
    {
        use std::io::Read;
        std::fs::File::open("/dev/urandom")
            .and_then(|mut f| f.read_exact(&mut bytes))
            .expect("random key");
    }
    std::fs::write(&key, &bytes).expect("munge key");
    std::fs::set_permissions(&key, std::fs::Permissions::from_mode(0o600)).expect("chmod key");
    let socket = dir.join("munge/munge.socket");
    d.start(
        "munged",
        Command::new(find_tool("munged").expect("munged"))
            .arg("--foreground")
            .arg("--force")
            .arg(format!("--socket={}", socket.display()))
            .arg(format!("--key-file={}", key.display()))
            .arg(format!(
                "--pid-file={}",
                dir.join("munge/munged.pid").display()
            ))
            .arg(format!(
                "--seed-file={}",
                dir.join("munge/munged.seed").display()
            ))
            .arg(format!(
                "--log-file={}",
                dir.join("munge/munged.log").display()
            )),
    );
    let t = Instant::now();
    while !socket.exists() {
        assert!(
            t.elapsed() < Duration::from_secs(20),
            "munged did not start:\n{}",
            d.logs()
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    let host = host_name();
    let conf = dir.join("slurm.conf");
    let p = |f: &str| dir.join(f).display().to_string();
    std::fs::write(
        &conf,
        format!(
            "ClusterName=tamistest\n\
             SlurmctldHost={host}\n\
             SlurmctldPort={ctld}\n\
             SlurmdPort={slurmd}\n\
             SlurmUser=root\n\
             SlurmdUser=root\n\
             AuthType=auth/munge\n\
             CredType=cred/munge\n\
             AuthInfo=socket={socket}\n\
             StateSaveLocation={state}\n\
             SlurmdSpoolDir={spool}\n\
             SlurmctldPidFile={ctld_pid}\n\
             SlurmdPidFile={slurmd_pid}\n\
             SlurmctldLogFile={ctld_log}\n\
             SlurmdLogFile={slurmd_log}\n\
             ProctrackType=proctrack/linuxproc\n\
             TaskPlugin=task/none\n\
             SelectType=select/cons_tres\n\
             SelectTypeParameters=CR_Core\n\
             SchedulerType=sched/builtin\n\
             ReturnToService=2\n\
             MpiDefault=none\n\
             JobAcctGatherType=jobacct_gather/none\n\
             AccountingStorageType=accounting_storage/none\n\
             JobCompType=jobcomp/none\n\
             NodeName={host} CPUs=2 RealMemory=1000 State=UNKNOWN\n\
             PartitionName=debug Nodes={host} Default=YES MaxTime=INFINITE State=UP\n",
            ctld = free_port(),
            slurmd = free_port(),
            socket = socket.display(),
            state = p("state"),
            spool = p("spool"),
            ctld_pid = p("slurmctld.pid"),
            slurmd_pid = p("slurmd.pid"),
            ctld_log = p("slurmctld.log"),
            slurmd_log = p("slurmd.log"),
        ),
    )
    .expect("slurm.conf");
    d.start(
        "slurmctld",
        Command::new(find_tool("slurmctld").expect("slurmctld"))
            .args(["-D", "-i", "-f"])
            .arg(&conf)
            .env("SLURM_CONF", &conf),
    );
    d.start(
        "slurmd",
        Command::new(find_tool("slurmd").expect("slurmd"))
            .args(["-D", "-f"])
            .arg(&conf)
            .env("SLURM_CONF", &conf),
    );
    // Ready when the node is idle.
    let t = Instant::now();
    loop {
        let o = Command::new(find_tool("sinfo").expect("sinfo"))
            .args(["-h", "-o", "%t"])
            .env("SLURM_CONF", &conf)
            .output();
        if let Ok(o) = o
            && String::from_utf8_lossy(&o.stdout).trim() == "idle"
        {
            break;
        }
        assert!(
            t.elapsed() < Duration::from_secs(60),
            "the Slurm node is not idle after 60 s:\n{}",
            d.logs()
        );
        std::thread::sleep(Duration::from_millis(200));
    }
    (d, conf)
}

fn sbatch_wait(dir: &Path, conf: &Path, daemons: &Daemons) -> f64 {
    let t = Instant::now();
    let o = sweep::tamis()
        .args(["sweep", "slurm"])
        .arg(dir)
        .args(["--submit", "--wait"])
        .env("SLURM_CONF", conf)
        .output()
        .expect("tamis runs");
    assert!(
        o.status.success(),
        "tamis sweep slurm --wait: {}\n{}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
        daemons.logs()
    );
    t.elapsed().as_secs_f64()
}

#[test]
fn slurm_runs_the_sweep_as_a_job_array_and_reruns_only_what_is_missing() {
    if !tools_present(
        "slurm",
        &["sbatch", "sinfo", "slurmctld", "slurmd", "munged"],
    ) {
        return;
    }
    let tmp = tempfile::tempdir().expect("temp dir");
    let (dir, reference) = planned_with_reference(tmp.path(), "slurm");
    let t = Instant::now();
    let (daemons, conf) = start_slurm(&tmp.path().join("slurm-daemons"));
    let started = t.elapsed().as_secs_f64();

    let first = sbatch_wait(&dir, &conf, &daemons);
    let job = std::fs::read_to_string(dir.join("job.sbatch")).expect("job.sbatch");
    for line in [
        "#SBATCH --array=0-5%4",
        "#SBATCH --cpus-per-task=1",
        "#SBATCH --time=00:05:00",
        "#SBATCH --mem=100M",
        "#SBATCH --output=",
    ] {
        assert!(job.contains(line), "`{line}` not in job.sbatch:\n{job}");
    }
    let logs = std::fs::read_dir(dir.join("logs")).expect("logs").count();
    assert_eq!(logs, 6, "one log per array task");
    assert_eq!(
        collect(&dir),
        reference,
        "Slurm's table differs from the local one"
    );

    let ids = delete_two(&dir);
    let second = sbatch_wait(&dir, &conf, &daemons);
    assert_only_two_ran_again(&dir, &ids);
    assert_eq!(collect(&dir), reference);
    eprintln!(
        "slurm: daemons up in {started:.1} s; 6-task array in {first:.1} s; resubmission \
         (2 to run) in {second:.1} s"
    );
    drop(daemons);
}
