//! `rrs-sim sweep --executor slurm` through a real Slurm: this test starts a single-node cluster
//! on this machine (Debian's `slurm-wlm` and `munge`: munged, slurmctld and slurmd on 127.0.0.1
//! with a generated slurm.conf, spool, state and key in a temporary folder, on free ports), runs
//! a tiny plan of real `rrs-sim train` runs through `sbatch` as one job array, follows it with
//! `rrs-sim sweep --status`, and stops the daemons again (also when the test fails).
//!
//! Without the Slurm and munge programs this test fails, naming the packages: it is never
//! skipped silently.
use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// The tests' clusters would be one node under one name: one test at a time.
static ONE_CLUSTER: std::sync::Mutex<()> = std::sync::Mutex::new(());

const INSTALL: &str = "apt-get install -y --no-install-recommends slurm-wlm munge";

fn find(program: &str) -> PathBuf {
    for dir in ["/usr/sbin", "/usr/bin", "/usr/local/sbin", "/usr/local/bin", "/sbin", "/bin"] {
        let p = Path::new(dir).join(program);
        if p.exists() {
            return p;
        }
    }
    panic!(
        "`{program}` is not installed: this test starts a real single-node Slurm and needs \
         Slurm's and munge's programs (Debian: `{INSTALL}`)"
    );
}

fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port()
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

/// The daemons of a one-node cluster; dropping it stops them.
struct Cluster {
    dir: PathBuf,
    conf: PathBuf,
    socket: PathBuf,
}

impl Cluster {
    /// Starts a cluster in a folder named after `name` (not under /tmp, which a Slurm sweep
    /// refuses). One at a time ([`ONE_CLUSTER`]): both would be the same node.
    fn start(name: &str) -> Self {
        let (munged, slurmctld, slurmd) = (find("munged"), find("slurmctld"), find("slurmd"));
        for p in ["sbatch", "squeue", "sinfo", "scontrol"] {
            find(p);
        }
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
            .join(format!("rrs-slurm-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        for sub in ["munge", "state", "spool"] {
            std::fs::create_dir_all(dir.join(sub)).unwrap();
        }
        let key = dir.join("munge/munge.key");
        let bytes: Vec<u8> = (0..1024u32)
            .map(|i| (i.wrapping_mul(2_654_435_761) >> 13) as u8 ^ std::process::id() as u8)
            .collect();
        std::fs::write(&key, bytes).unwrap();
        let chmod = |p: &Path, mode: &str| {
            assert!(Command::new("chmod").arg(mode).arg(p).status().unwrap().success())
        };
        chmod(&key, "400");
        chmod(&dir.join("munge"), "755");
        let socket = dir.join("munge/munge.socket");
        let o = Command::new(&munged)
            .arg("--force")
            .arg(format!("--socket={}", socket.display()))
            .arg(format!("--key-file={}", key.display()))
            .arg(format!("--log-file={}", dir.join("munge/munged.log").display()))
            .arg(format!("--pid-file={}", dir.join("munge/munged.pid").display()))
            .arg(format!("--seed-file={}", dir.join("munge/munged.seed").display()))
            .output()
            .unwrap();
        assert!(o.status.success(), "munged: {}", text(&o));
        let cluster_guard =
            Self { dir: dir.clone(), conf: dir.join("slurm.conf"), socket: socket.clone() };

        let host =
            String::from_utf8(Command::new("hostname").arg("-s").output().unwrap().stdout).unwrap();
        let host = host.trim();
        let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
        let d = dir.display();
        let conf = format!(
            "ClusterName=rrstest\nSlurmctldHost={host}(127.0.0.1)\nSlurmctldPort={}\nSlurmdPort={}\n\
             AuthType=auth/munge\nCredType=cred/munge\nAuthInfo=socket={}\nSlurmUser=root\nSlurmdUser=root\n\
             StateSaveLocation={d}/state\nSlurmdSpoolDir={d}/spool\nSlurmctldPidFile={d}/slurmctld.pid\n\
             SlurmdPidFile={d}/slurmd.pid\nSlurmctldLogFile={d}/slurmctld.log\nSlurmdLogFile={d}/slurmd.log\n\
             ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\nJobAcctGatherType=jobacct_gather/none\n\
             AccountingStorageType=accounting_storage/none\nSchedulerType=sched/backfill\nSelectType=select/cons_tres\n\
             SelectTypeParameters=CR_Core\nMpiDefault=none\nReturnToService=2\nSchedulerParameters=sched_interval=1\n\
             NodeName={host} NodeAddr=127.0.0.1 CPUs={cpus} RealMemory=4000 State=UNKNOWN\n\
             PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP\n",
            free_port(),
            free_port(),
            socket.display()
        );
        std::fs::write(&cluster_guard.conf, conf).unwrap();
        for (daemon, args) in [(&slurmctld, &["-i"][..]), (&slurmd, &[][..])] {
            let o = Command::new(daemon)
                .args(args)
                .env("SLURM_CONF", &cluster_guard.conf)
                .output()
                .unwrap();
            assert!(
                o.status.success(),
                "{}: {}\n{}",
                daemon.display(),
                text(&o),
                cluster_guard.logs()
            );
        }
        // Ready when the node is idle.
        let t0 = Instant::now();
        loop {
            let o = cluster_guard.cmd("sinfo").args(["-h", "-o", "%T"]).output().unwrap();
            if String::from_utf8_lossy(&o.stdout).trim() == "idle" {
                break;
            }
            assert!(
                t0.elapsed() < Duration::from_secs(40),
                "the node did not come up: {}\n{}",
                text(&o),
                cluster_guard.logs()
            );
            std::thread::sleep(Duration::from_millis(250));
        }
        cluster_guard
    }

    fn cmd(&self, program: &str) -> Command {
        let mut c = Command::new(program);
        // One node: its /tmp is the cluster's shared file system (the clone may live there).
        c.env("SLURM_CONF", &self.conf).env("RRS_SIM_SHARED_TMP", "1").stdin(Stdio::null());
        c
    }

    fn logs(&self) -> String {
        ["slurmctld.log", "slurmd.log", "munge/munged.log"]
            .iter()
            .map(|f| {
                let t = std::fs::read_to_string(self.dir.join(f)).unwrap_or_default();
                let tail: Vec<&str> = t.lines().rev().take(15).collect();
                format!(
                    "--- {f} (last lines)\n{}",
                    tail.into_iter().rev().collect::<Vec<_>>().join("\n")
                )
            })
            .collect::<Vec<_>>()
            .join("\n")
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        let _ = self.cmd("scontrol").arg("shutdown").output();
        // Wait for both daemons to go (their pid files disappear), then for munged.
        let t0 = Instant::now();
        while ["slurmctld.pid", "slurmd.pid"].iter().any(|p| pid_alive(&self.dir.join(p)))
            && t0.elapsed() < Duration::from_secs(15)
        {
            std::thread::sleep(Duration::from_millis(100));
        }
        for p in ["slurmctld.pid", "slurmd.pid"] {
            kill_pid_file(&self.dir.join(p));
        }
        let _ = Command::new("munged")
            .arg("--stop")
            .arg(format!("--socket={}", self.socket.display()))
            .output();
        kill_pid_file(&self.dir.join("munge/munged.pid"));
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

fn pid_of(file: &Path) -> Option<i32> {
    std::fs::read_to_string(file).ok()?.trim().parse().ok()
}

fn pid_alive(file: &Path) -> bool {
    pid_of(file)
        .is_some_and(|pid| nix::sys::signal::kill(nix::unistd::Pid::from_raw(pid), None).is_ok())
}

fn kill_pid_file(file: &Path) {
    if let Some(pid) = pid_of(file)
        && pid_alive(file)
    {
        let _ = nix::sys::signal::kill(
            nix::unistd::Pid::from_raw(pid),
            nix::sys::signal::Signal::SIGTERM,
        );
    }
}

#[test]
fn a_tiny_plan_runs_through_a_real_slurm() {
    let _one = ONE_CLUSTER.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    let cluster = Cluster::start("tiny");
    let work = cluster.dir.join("work");
    std::fs::create_dir_all(&work).unwrap();
    let plan = work.join("plan.toml");
    std::fs::write(
        &plan,
        "name = \"slurm-test\"\nexecutor = \"slurm\"\n[grid]\ntask = [\"hopper\", \"halfcheetah\"]\n\
         shaping = [\"none\", \"rrs:auto\"]\nseed = [0]\n[fixed]\nsteps = 600\nstart_steps = 200\n\
         eval_every = 200\neval_episodes = 1\nhidden = \"16,16\"\nbatch_size = 16\nbuffer_size = 1000\n\
         rrs_window = 100\nquiet = true\n[slurm]\ntime = \"00:05:00\"\ncpus-per-task = 1\n\
         partition = \"debug\"\nmax-parallel = 2\n[[slurm.override]]\nmatch = { task = \"halfcheetah\" }\n\
         time = \"00:04:00\"\nmem = \"500M\"\n",
    )
    .unwrap();
    let out = work.join("out");
    let bin = env!("CARGO_BIN_EXE_rrs-sim");
    let o = cluster
        .cmd(bin)
        .args(["sweep", plan.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}\n{}", text(&o), cluster.logs());
    assert!(text(&o).contains("submitted job"), "{}", text(&o));
    // Without accounting, the per-user submit limit is unknown: said, and the sweep goes on.
    assert!(text(&o).contains("MaxSubmitJobs) is unknown"), "{}", text(&o));
    // Two arrays: Hopper's runs with the memory estimated from their task and replay, and
    // HalfCheetah's with their override's.
    let hopper =
        rrs_sim::sweep::resources::MemoryEstimate::new(rrs_sim::TaskName::Hopper, 600, 1000);
    for (name, mem, time) in [
        ("slurm-test-0", hopper.slurm_mem(), "00:05:00"),
        ("slurm-test-1", "500M".to_string(), "00:04:00"),
    ] {
        let script = std::fs::read_to_string(out.join(format!("slurm/{name}.sbatch"))).unwrap();
        for line in [
            "#SBATCH --array=0-1%2".to_string(),
            format!("#SBATCH --mem={mem}"),
            format!("#SBATCH --time={time}"),
        ] {
            assert!(script.lines().any(|l| l == line), "{line} missing:\n{script}");
        }
    }

    // Follow it with --status until every run has finished.
    let t0 = Instant::now();
    let mut seen_queue = false;
    loop {
        let st =
            cluster.cmd(bin).args(["sweep", "--status", out.to_str().unwrap()]).output().unwrap();
        assert!(st.status.success(), "{}", text(&st));
        let s = text(&st);
        seen_queue |= s.contains("[slurm: ");
        if s.contains("4 runs: 4 finished") {
            break;
        }
        assert!(!s.contains("failed"), "{s}\n{}", cluster.logs());
        assert!(
            t0.elapsed() < Duration::from_secs(90),
            "not finished in 90 s:\n{s}\n{}",
            cluster.logs()
        );
        std::thread::sleep(Duration::from_millis(300));
    }
    assert!(seen_queue, "--status never showed the queue's state of a run");
    // One array task per run, each with its log, and every run's files.
    let jobs = std::fs::read_to_string(out.join("slurm/jobs.tsv")).unwrap();
    assert_eq!(jobs.lines().count(), 4, "{jobs}");
    let job_ids: std::collections::BTreeSet<&str> =
        jobs.lines().map(|l| l.split('\t').next().unwrap()).collect();
    assert_eq!(job_ids.len(), 2, "{jobs}");
    let logs = std::fs::read_dir(out.join("slurm/logs")).unwrap().count();
    assert_eq!(logs, 4);
    for e in std::fs::read_dir(out.join("runs")).unwrap() {
        let r = e.unwrap().path();
        let csv = std::fs::read_to_string(r.join("metrics.csv")).unwrap();
        assert_eq!(csv.lines().count(), 5, "{}: {csv}", r.display());
        assert!(r.join("summary.toml").exists());
    }
    // Submitting again finds nothing to do.
    let o = cluster
        .cmd(bin)
        .args(["sweep", plan.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success() && text(&o).contains("nothing to submit"), "{}", text(&o));
    drop(cluster);
}

/// metrics.csv without the timing columns (`wall_s`, `eval_s`).
fn curve(run: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(run.join("metrics.csv")).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let timing: Vec<usize> =
        ["wall_s", "eval_s"].iter().map(|c| header.iter().position(|h| h == c).unwrap()).collect();
    text.lines()
        .map(|l| {
            let cells = l.split(',').enumerate().filter(|(i, _)| !timing.contains(i));
            cells.map(|(_, c)| c).collect::<Vec<_>>().join(",")
        })
        .collect()
}

/// Issue 19: what a time limit sends, on a real Slurm. First the early warning that the script
/// asks for (`--signal=B:USR1@MARGIN`: SIGUSR1 to the batch shell, here `scancel --batch`),
/// then the limit's SIGTERM to every process of the job (`scancel --full`), so that `train`
/// gets SIGTERM twice: directly and passed on. The run must stop once, cleanly, with a
/// checkpoint; the task requeues its job, and the second attempt resumes it to the very curve
/// of an uninterrupted run.
#[test]
fn a_time_limit_stops_requeues_and_resumes_the_run_exactly() {
    let _one = ONE_CLUSTER.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    let cluster = Cluster::start("limit");
    let work = cluster.dir.join("work");
    std::fs::create_dir_all(&work).unwrap();
    let plan = work.join("plan.toml");
    std::fs::write(
        &plan,
        "name = \"limit\"\nexecutor = \"slurm\"\n[grid]\ntask = [\"halfcheetah\"]\nseed = [3]\n[fixed]\n\
         steps = 8000\nstart_steps = 200\neval_every = 1000\neval_episodes = 1\nhidden = \"64,64\"\n\
         batch_size = 128\nbuffer_size = 10000\ncheckpoint_every = 1000000\nquiet = true\n\
         [slurm]\ntime = \"00:10:00\"\ncpus-per-task = 1\nmem = \"500M\"\nsignal-margin = 120\nmax-requeues = 2\n",
    )
    .unwrap();
    let out = work.join("out");
    let bin = env!("CARGO_BIN_EXE_rrs-sim");
    let o = cluster
        .cmd(bin)
        .args(["sweep", plan.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}\n{}", text(&o), cluster.logs());
    let script = std::fs::read_to_string(out.join("slurm/limit.sbatch")).unwrap();
    for line in ["#SBATCH --signal=B:USR1@120", "#SBATCH --requeue", "#SBATCH --open-mode=append"] {
        assert!(script.lines().any(|l| l == line), "{line} missing:\n{script}");
    }
    let jobs = std::fs::read_to_string(out.join("slurm/jobs.tsv")).unwrap();
    let job = jobs.split('\t').next().unwrap().to_string();
    let task = format!("{job}_0");
    let run = std::fs::read_dir(out.join("runs")).unwrap().next().unwrap().unwrap().path();

    // Once the run has evaluated at step 1000, at the start of its second episode (HalfCheetah's
    // are 1000 steps, about a second here with these networks): the limit's signals, both
    // within that episode.
    let t0 = Instant::now();
    while std::fs::read_to_string(run.join("metrics.csv")).map_or(0, |t| t.lines().count()) < 3 {
        assert!(!run.join("summary.toml").exists(), "the run ended before the signals");
        assert!(
            t0.elapsed() < Duration::from_secs(90),
            "the run did not start\n{}",
            cluster.logs()
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    for args in [["--batch", "--signal=USR1"], ["--full", "--signal=TERM"]] {
        let o = cluster.cmd("scancel").args(args).arg(&task).output().unwrap();
        assert!(o.status.success(), "scancel {args:?}: {}", text(&o));
    }
    let t0 = Instant::now();
    let mut hurried = false;
    while !run.join("summary.toml").exists() {
        let st = cluster.cmd(bin).args(["sweep", "--status", out.to_str().unwrap()]).output();
        let st = text(&st.unwrap());
        // Slurm makes a requeued job wait about two minutes (its EligibleTime): start it in 3 s
        // instead (not at once: a start within the second of the requeue finds the job's
        // credential revoked, and slurmd refuses it).
        let show = cluster.cmd("scontrol").args(["show", "job", &task]).output().unwrap();
        if !hurried && text(&show).contains("Reason=BeginTime") {
            let soon = ["update", &format!("JobId={task}"), "StartTime=now+3"];
            let o = cluster.cmd("scontrol").args(soon).output().unwrap();
            assert!(o.status.success(), "scontrol update: {}", text(&o));
            hurried = true;
        }
        assert!(!st.contains("failed") && !st.contains("died"), "{st}\n{}", cluster.logs());
        assert!(
            t0.elapsed() < Duration::from_secs(120),
            "not finished after the requeue:\n{st}\n{}",
            cluster.logs()
        );
        std::thread::sleep(Duration::from_millis(300));
    }
    let log = std::fs::read_to_string(run.join("train.log")).unwrap();
    let attempts: Vec<&str> =
        log.lines().filter(|l| l.starts_with("== rrs-sim sweep: attempt")).collect();
    assert_eq!(attempts.len(), 2, "{log}");
    assert!(attempts[1].contains("\"--resume\""), "{log}");
    // train got SIGTERM (directly and passed on: the kernel may merge the two) and stopped
    // once, at the end of its episode, with a checkpoint that the second attempt resumed from
    // (a run without one starts again from step 0, to the same curve).
    assert!(log.contains("stopping at the end of this episode"), "{log}");
    let from = log.split("(from step ").nth(1).and_then(|r| r.split(')').next());
    let from: u64 = from.and_then(|s| s.parse().ok()).unwrap_or(0);
    assert!(from > 0 && from < 8000, "the second attempt did not resume a checkpoint:\n{log}");
    let slurm_log = std::fs::read_to_string(out.join(format!("slurm/logs/{task}.out"))).unwrap();
    assert!(slurm_log.contains("requeueing job"), "{slurm_log}");
    // Each attempt recorded where it ran: this node, the same array task, requeued once.
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname").unwrap();
    let a = std::fs::read_to_string(run.join("attempts.tsv")).unwrap();
    let rows: Vec<Vec<&str>> = a.lines().skip(1).map(|l| l.split('\t').collect()).collect();
    assert_eq!(rows.len(), 2, "{a}");
    for (row, restarts) in rows.iter().zip([["-", "0"], ["1", "1"]]) {
        assert_eq!((row[1], row[3]), (host.trim(), task.as_str()), "{a}");
        assert!(restarts.contains(&row[4]), "{a}");
    }
    // The reference: the same flags, uninterrupted, outside Slurm.
    let manifest = rrs_sim::sweep::layout::Manifest::load(&out).unwrap();
    let reference = work.join("reference");
    let o = Command::new(bin)
        .arg("train")
        .args(manifest.runs[0].argv())
        .arg("--out")
        .arg(&reference)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));

    assert_eq!(curve(&run), curve(&reference), "the resumed run differs from the reference");
    drop(cluster);
}
