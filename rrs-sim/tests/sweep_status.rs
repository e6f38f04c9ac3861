//! `rrs-sim sweep --status` and resubmission of a Slurm sweep against stand-ins for `sacct`,
//! `squeue` and `sbatch` (shell scripts first on PATH), for the cases a real single-node Slurm
//! cannot show: an outage, accounting states (TIMEOUT, OUT_OF_MEMORY, NODE_FAIL), a task whose
//! binary cannot start, a run killed without a trace; and a second sweep while runs are queued.
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use rrs_sim::sweep::layout::Manifest;

/// A fresh folder (not under /tmp, which a Slurm sweep refuses: compute nodes do not share it).
fn tmp(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("rrs-status-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(d.join("bin")).unwrap();
    // A cluster without accounting, unless a test says otherwise.
    fake(&d, &[("sacctmgr", &NO_ACCOUNTING.replace("sacct:", "sacctmgr:"))]);
    d
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

/// The stand-in programs `scripts` in `d/bin`: each a name and the body of its bash script.
fn fake(d: &Path, scripts: &[(&str, &str)]) {
    for (name, body) in scripts {
        let p = d.join("bin").join(name);
        std::fs::write(&p, format!("#!/bin/bash\n{body}\n")).unwrap();
        assert!(Command::new("chmod").arg("755").arg(&p).status().unwrap().success());
    }
}

/// A stand-in sbatch that keeps the script it is given as `submitted.sbatch` in the test's
/// folder (the parent of the stand-ins' `bin`) and answers job 99.
const SBATCH: (&str, &str) =
    ("sbatch", "cp \"${@: -1}\" \"$(dirname \"$0\")/../submitted.sbatch\"\necho 99");

/// A stand-in sbatch that keeps each script as `submitted-N.sbatch` in the test's folder and
/// answers job 100 + N (N counted in the folder's file `n`).
const COUNTING_SBATCH: (&str, &str) = (
    "sbatch",
    "d=\"$(dirname \"$0\")/..\"\n\
     n=$(cat \"$d/n\" 2>/dev/null || echo 0)\n\
     echo $((n + 1)) > \"$d/n\"\n\
     cp \"${@: -1}\" \"$d/submitted-$n.sbatch\"\n\
     echo $((100 + n))",
);

/// A stand-in sacct of a cluster without accounting.
const NO_SACCT: (&str, &str) = ("sacct", NO_ACCOUNTING);

/// `rrs-sim sweep ARGS` with the stand-ins first on PATH, on a "cluster" whose /tmp is shared
/// (the test folders are under the target folder, which may itself be under /tmp).
fn sweep(d: &Path, args: &[&str]) -> Output {
    sweep_with(d, args, true)
}

/// [`sweep`], telling it (`shared_tmp`) whether /tmp is shared.
fn sweep_with(d: &Path, args: &[&str], shared_tmp: bool) -> Output {
    let path = format!("{}:{}", d.join("bin").display(), std::env::var("PATH").unwrap());
    Command::new(env!("CARGO_BIN_EXE_rrs-sim"))
        .arg("sweep")
        .args(args)
        .env("PATH", path)
        .env("USER", "tester")
        .env("RRS_SIM_SHARED_TMP", if shared_tmp { "1" } else { "0" })
        .stdin(Stdio::null())
        .output()
        .unwrap()
}

/// A Slurm sweep of 4 stand-in runs, prepared (not submitted) in `d/out`, with its tasks
/// recorded as array job 7 (task i runs the i-th run); returns the plan and the run ids.
fn prepared(d: &Path) -> (PathBuf, Vec<String>) {
    let stand_in = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/stand-in-train.sh");
    let plan = d.join("plan.toml");
    std::fs::write(
        &plan,
        format!(
            "name = \"fake\"\nexecutor = \"slurm\"\ntrain = [\"bash\", {:?}]\n[grid]\n\
             seed = [0, 1, 2, 3]\n[fixed]\nsteps = 1000\n",
            stand_in.display().to_string()
        ),
    )
    .unwrap();
    let out = d.join("out");
    let o = sweep(d, &[plan.to_str().unwrap(), "--out", out.to_str().unwrap(), "--no-submit"]);
    assert!(o.status.success(), "{}", text(&o));
    let ids: Vec<String> = Manifest::load(&out).unwrap().runs.into_iter().map(|r| r.id).collect();
    let jobs: String = ids.iter().enumerate().map(|(i, id)| format!("7\t{i}\t{id}\n")).collect();
    std::fs::write(out.join("slurm/jobs.tsv"), jobs).unwrap();
    (plan, ids)
}

fn line_of<'a>(status: &'a str, id: &str) -> &'a str {
    status.lines().find(|l| l.contains(id)).unwrap_or_else(|| panic!("no line of {id}:\n{status}"))
}

const NO_ACCOUNTING: &str = "echo 'sacct: error: Slurm accounting storage is disabled' >&2; exit 1";

#[test]
fn an_outage_is_reported_and_stops_a_resubmission() {
    let d = tmp("outage");
    let (plan, _) = prepared(&d);
    let out = d.join("out");
    let squeue = "echo 'squeue: error: slurm_load_jobs error: Unable to contact slurm controller \
                  (connect failure)' >&2; exit 1";
    fake(&d, &[NO_SACCT, ("squeue", squeue), SBATCH]);
    let st = sweep(&d, &["--status", out.to_str().unwrap()]);
    assert!(st.status.success(), "{}", text(&st));
    let s = text(&st);
    assert!(
        s.contains("slurm: UNKNOWN") && s.contains("Unable to contact slurm controller"),
        "{s}"
    );
    assert!(s.contains("accounting storage is disabled"), "{s}");
    // Submitting again could run the queued runs twice: refused, and nothing submitted.
    let o = sweep(&d, &[plan.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(!o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("cannot tell which runs are queued"), "{}", text(&o));
    assert!(!d.join("submitted.sbatch").exists());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn accounting_states_steps_attempts_and_errors_are_shown() {
    let d = tmp("sacct");
    let (plan, ids) = prepared(&d);
    let out = d.join("out");
    let sacct = "printf '7_0|TIMEOUT|0:0\\n7_1|OUT_OF_MEMORY|0:125\\n\
                 7_2|NODE_FAIL|0:0\\n7_3|FAILED|127:0\\n'";
    fake(&d, &[("sacct", sacct), SBATCH]);
    // Run 0 got to step 500 in two attempts, the second one's log ending in an error.
    let r0 = out.join("runs").join(&ids[0]);
    std::fs::write(r0.join("config.bin"), "").unwrap();
    std::fs::write(r0.join("metrics.csv"), "step,eval_mean\n0,1\n250,2\n500,3\n").unwrap();
    std::fs::write(
        r0.join("train.log"),
        "== rrs-sim sweep: attempt at unix time 1: x\nok\n== rrs-sim sweep: attempt at unix time 2: x\nrrs-sim: error: disk quota exceeded\n",
    )
    .unwrap();
    // Run 3's binary could not start on its node: only the task's Slurm log says so.
    let missing = "/shared/rrs-sim: error while loading shared libraries: libmujoco.so.3.17.0: \
                   cannot open shared object file: No such file or directory";
    std::fs::write(out.join("slurm/logs/7_3.out"), format!("{missing}\n")).unwrap();

    let st = sweep(&d, &["--status", out.to_str().unwrap()]);
    let s = text(&st);
    assert!(st.status.success() && !s.contains("squeue only"), "{s}");
    let l0 = line_of(&s, &ids[0]);
    assert!(l0.starts_with("failed") && l0.contains("at step 500, 2 attempt(s)"), "{l0}");
    assert!(l0.contains("[slurm: TIMEOUT 0:0]") && l0.contains("disk quota exceeded"), "{l0}");
    assert!(line_of(&s, &ids[1]).contains("[slurm: OUT_OF_MEMORY 0:125]"), "{s}");
    assert!(line_of(&s, &ids[2]).contains("[slurm: NODE_FAIL 0:0]"), "{s}");
    let l3 = line_of(&s, &ids[3]);
    assert!(
        l3.starts_with("failed") && l3.contains("FAILED 127:0") && l3.contains(missing),
        "{l3}"
    );
    assert!(s.contains("4 runs: 4 failed"), "{s}");
    // None of them is queued: all are submitted again, as job 99 after job 7.
    let o = sweep(&d, &[plan.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    let jobs = std::fs::read_to_string(out.join("slurm/jobs.tsv")).unwrap();
    assert_eq!(jobs.lines().filter(|l| l.starts_with("99\t")).count(), 4, "{jobs}");
    assert_eq!(jobs.lines().count(), 8, "{jobs}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn queued_runs_are_not_submitted_twice_and_lost_ones_are_told() {
    let d = tmp("squeue");
    let (plan, ids) = prepared(&d);
    let out = d.join("out");
    fake(&d, &[NO_SACCT, ("squeue", "printf '7_0|RUNNING\\n7_1|PENDING\\n'"), SBATCH]);
    // Run 2 was killed with its task (SIGKILL, out of memory): its lock names a process that
    // has exited, on this host.
    let r2 = out.join("runs").join(&ids[2]);
    std::fs::write(r2.join("config.bin"), "").unwrap();
    std::fs::write(r2.join("metrics.csv"), "step,eval_mean\n0,1\n250,2\n").unwrap();
    let mut gone = Command::new("true").spawn().unwrap();
    let pid = gone.id();
    gone.wait().unwrap();
    let read = |p: &str| std::fs::read_to_string(p).unwrap().trim().to_string();
    let lock = format!(
        "host={}\nboot={}\npid={pid}\nstart=1\nslurm_job=\n",
        read("/proc/sys/kernel/hostname"),
        read("/proc/sys/kernel/random/boot_id")
    );
    std::fs::write(r2.join("run.lock"), lock).unwrap();
    // Run 3's task ended before train started (its binary is missing on the node).
    std::fs::write(
        out.join("slurm/logs/7_3.out"),
        "/slurm/spool/job00007/slurm_script: line 9: /shared/rrs-sim: No such file or directory\n",
    )
    .unwrap();

    let st = sweep(&d, &["--status", out.to_str().unwrap()]);
    let s = text(&st);
    assert!(s.contains("from squeue only") && s.contains("accounting storage is disabled"), "{s}");
    assert!(line_of(&s, &ids[0]).starts_with("running"), "{s}");
    assert!(line_of(&s, &ids[1]).starts_with("queued"), "{s}");
    let l2 = line_of(&s, &ids[2]);
    assert!(l2.starts_with("died") && l2.contains(&format!("process {pid}")), "{l2}");
    assert!(l2.contains("at step 250"), "{l2}");
    let l3 = line_of(&s, &ids[3]);
    assert!(l3.starts_with("failed") && l3.contains("ended before train"), "{l3}");
    assert!(l3.contains("No such file or directory"), "{l3}");

    let o = sweep(&d, &[plan.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("not submitted again"), "{}", text(&o));
    let script = std::fs::read_to_string(d.join("submitted.sbatch")).unwrap();
    let listed = |id: &String| script.lines().any(|l| l.trim() == format!("'{id}'"));
    assert!(!listed(&ids[0]) && !listed(&ids[1]), "{script}");
    assert!(listed(&ids[2]) && listed(&ids[3]), "{script}");
    assert!(script.contains("#SBATCH --array=0-1\n"), "{script}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn plans_above_max_array_size_are_split_and_the_binary_is_staged() {
    let d = tmp("split");
    let (plan, ids) = prepared(&d);
    let out = d.join("out");
    std::fs::remove_file(out.join("slurm/jobs.tsv")).unwrap();
    let scontrol = "printf 'Configuration data as of today\\nMaxArraySize            = 3\\n'";
    fake(&d, &[("scontrol", scontrol), COUNTING_SBATCH]);
    let o = sweep(
        &d,
        &[plan.to_str().unwrap(), "--out", out.to_str().unwrap(), "--sbatch-arg=--account=rl"],
    );
    assert!(o.status.success(), "{}", text(&o));
    let jobs = std::fs::read_to_string(out.join("slurm/jobs.tsv")).unwrap();
    let expected: String = ids
        .iter()
        .enumerate()
        .map(|(i, id)| format!("{}\t{}\t{id}\n", 100 + i / 3, i % 3))
        .collect();
    assert_eq!(jobs, expected);
    let first = std::fs::read_to_string(d.join("submitted-0.sbatch")).unwrap();
    let second = std::fs::read_to_string(d.join("submitted-1.sbatch")).unwrap();
    assert!(first.contains("#SBATCH --array=0-2\n") && second.contains("#SBATCH --array=0-0\n"));
    assert!(first.contains("#SBATCH --account=rl\n"), "{first}");
    // The tasks run a copy of the binary in the sweep folder, named by its hash.
    let exec = first.lines().last().unwrap();
    let copy = exec.split('\'').nth(1).unwrap();
    assert!(Path::new(copy).starts_with(out.join("slurm/bin")), "{exec}");
    let hash = copy.rsplit('-').next().unwrap();
    assert!(hash.len() == 16 && hash.chars().all(|c| c.is_ascii_hexdigit()), "{copy}");
    let original = std::fs::read(env!("CARGO_BIN_EXE_rrs-sim")).unwrap();
    assert!(std::fs::read(copy).unwrap() == original, "the copy differs from the binary");
    let _ = std::fs::remove_dir_all(&d);
}

/// Every file under `dir` with its contents, sorted.
fn tree(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut files = Vec::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                todo.push(p);
            } else {
                let bytes = std::fs::read(&p).unwrap();
                files.push((p, bytes));
            }
        }
    }
    files.sort();
    files
}

#[test]
fn max_submit_dry_run_and_tmp() {
    let d = tmp("limits");
    let (plan, ids) = prepared(&d);
    let out = d.join("out");
    std::fs::remove_file(out.join("slurm/jobs.tsv")).unwrap();
    fake(&d, &[("scontrol", "exit 1"), SBATCH]);
    let capped = d.join("capped.toml");
    let original = std::fs::read_to_string(&plan).unwrap();
    std::fs::write(&capped, original.replace("[grid]", "[slurm]\nmax-submit = 3\n[grid]")).unwrap();
    // A dry run prints the script and writes nothing.
    let before = tree(&out);
    let o = sweep(&d, &[capped.to_str().unwrap(), "--out", out.to_str().unwrap(), "--dry-run"]);
    assert!(o.status.success(), "{}", text(&o));
    let printed = String::from_utf8_lossy(&o.stdout);
    assert!(printed.contains("#SBATCH --array=0-2\n") && printed.contains("dry run"), "{printed}");
    assert_eq!(tree(&out), before, "the dry run changed the folder");
    assert!(!d.join("submitted.sbatch").exists());
    // Submitted: 3 of the 4 runs (the cap), then the 4th at the next call.
    let o = sweep(&d, &[capped.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success() && text(&o).contains("submitting 3 of 4"), "{}", text(&o));
    let jobs = std::fs::read_to_string(out.join("slurm/jobs.tsv")).unwrap();
    let submitted: Vec<&str> = jobs.lines().map(|l| l.rsplit('\t').next().unwrap()).collect();
    assert_eq!(submitted, ids[..3]);
    // A folder under /tmp is each node's own: refused.
    let o = sweep_with(&d, &[plan.to_str().unwrap(), "--out", "/tmp/rrs-sweep-refused"], false);
    assert!(!o.status.success() && text(&o).contains("/tmp/rrs-sweep-refused"), "{}", text(&o));
    assert!(text(&o).contains("share"), "{}", text(&o));
    let _ = std::fs::remove_dir_all(&d);
    let _ = std::fs::remove_dir_all("/tmp/rrs-sweep-refused");
}

/// Issue 19: memory per run from its task and replay (one array per distinct time and memory),
/// and `[[slurm.override]]` groups. Before, every run asked for the same 4G, which Humanoid at
/// 10^6 transitions overflows (it peaked at 5.37 GiB here, twice its 2.66 GiB replay).
#[test]
fn memory_from_the_task_and_overrides_make_one_array_per_resources() {
    use rrs_sim::TaskName;
    use rrs_sim::sweep::resources::MemoryEstimate;
    let d = tmp("memory");
    let stand_in = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/stand-in-train.sh");
    let plan = d.join("plan.toml");
    let body = format!(
        "name = \"mem\"\nexecutor = \"slurm\"\ntrain = [\"bash\", {:?}]\n[grid]\n\
         task = [\"hopper\", \"humanoid\"]\nseed = [0, 1]\n[fixed]\nsteps = 1000000\n\
         [slurm]\ntime = \"01:00:00\"\n",
        stand_in.display().to_string()
    );
    std::fs::write(&plan, &body).unwrap();
    fake(&d, &[("scontrol", "printf 'MaxArraySize = 1001\\n'"), COUNTING_SBATCH]);
    let out = d.join("out");
    let o = sweep(&d, &[plan.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    let ids: Vec<String> = Manifest::load(&out).unwrap().runs.into_iter().map(|r| r.id).collect();
    let script =
        |n: usize| std::fs::read_to_string(d.join(format!("submitted-{n}.sbatch"))).unwrap();
    let listed = |s: &str| -> Vec<String> {
        s.lines()
            .filter_map(|l| l.strip_prefix("  '")?.strip_suffix('\'').map(String::from))
            .collect()
    };
    let (hopper, humanoid) = (script(0), script(1));
    assert_eq!(listed(&hopper), ids[..2]);
    assert_eq!(listed(&humanoid), ids[2..]);
    let mem_of = |s: &str| -> u64 {
        let m = s.lines().find_map(|l| l.strip_prefix("#SBATCH --mem=")).unwrap();
        m.strip_suffix('M').unwrap().parse().unwrap()
    };
    // Humanoid: 10^6 transitions of 2,857 bytes, twice at a checkpoint: above 5.3 GiB, so above
    // the old 4G; Hopper's runs need far less.
    assert!(mem_of(&humanoid) << 20 > 2 * 2_857_000_000, "{humanoid}");
    assert!(mem_of(&hopper) < 1024, "{hopper}");
    for (s, task) in [(&hopper, TaskName::Hopper), (&humanoid, TaskName::Humanoid)] {
        let want = MemoryEstimate::new(task, 1_000_000, 1_000_000).slurm_mem();
        assert!(s.contains(&format!("#SBATCH --mem={want}\n")), "{s}");
        assert!(s.contains("#SBATCH --time=01:00:00\n"), "{s}");
    }
    assert!(text(&o).contains("Humanoid: 1000000 transitions of 2857 B"), "{}", text(&o));
    assert!(text(&o).contains("MaxSubmitJobs) is unknown"), "{}", text(&o));

    // An override for humanoid's seed 1, and the plan's mem for the others.
    let over = d.join("over.toml");
    let with = body.replace("[slurm]\n", "[slurm]\nmem = \"3G\"\n")
        + "[[slurm.override]]\nmatch = { task = \"humanoid\", seed = 1 }\ntime = \"10:00:00\"\nmem = \"9G\"\n";
    std::fs::write(&over, with).unwrap();
    let out2 = d.join("out2");
    let o = sweep(&d, &[over.to_str().unwrap(), "--out", out2.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    let (a, b) = (script(2), script(3));
    assert_eq!(listed(&a), ids[..3]);
    assert!(a.contains("#SBATCH --mem=3G\n") && a.contains("#SBATCH --time=01:00:00\n"), "{a}");
    assert_eq!(listed(&b), ids[3..]);
    assert!(b.contains("#SBATCH --mem=9G\n") && b.contains("#SBATCH --time=10:00:00\n"), "{b}");
    assert!(!d.join("submitted-4.sbatch").exists());
    // One line per task in jobs.tsv, job 102 for the first three, 103 for the last.
    let jobs = std::fs::read_to_string(out2.join("slurm/jobs.tsv")).unwrap();
    let expected: String = ids
        .iter()
        .enumerate()
        .map(|(i, id)| if i < 3 { format!("102\t{i}\t{id}\n") } else { format!("103\t0\t{id}\n") })
        .collect();
    assert_eq!(jobs, expected);
    // An override that matches nothing is refused before anything is submitted.
    let bad = d.join("bad.toml");
    std::fs::write(&bad, body + "[[slurm.override]]\nmatch = { task = \"ant\" }\nmem = \"9G\"\n")
        .unwrap();
    let o = sweep(&d, &[bad.to_str().unwrap(), "--out", d.join("out3").to_str().unwrap()]);
    assert!(!o.status.success() && text(&o).contains("matches no run"), "{}", text(&o));
    assert!(!d.join("submitted-4.sbatch").exists());
    let _ = std::fs::remove_dir_all(&d);
}

/// Issue 19: the cluster's per-user submit limit (MaxSubmitJobs, less the user's jobs in the
/// queue) caps a submission as `max-submit` does, and the smaller of the two wins.
#[test]
fn the_users_max_submit_jobs_caps_a_submission() {
    let d = tmp("maxsubmit");
    let (plan, ids) = prepared(&d);
    let out = d.join("out");
    std::fs::remove_file(out.join("slurm/jobs.tsv")).unwrap();
    let scontrol = "printf 'MaxArraySize = 1001\\nMaxJobCount = 10000\\n'";
    // Two associations, limits 5 and 3; only for user tester.
    let sacctmgr = "[[ \" $* \" == *' user=tester '* && \" $* \" == *' format=MaxSubmitJobs '* ]] \
                    || exit 1\nprintf '5\\n\\n3\\n'";
    // One of tester's jobs is queued already (the user's jobs, array tasks one a line).
    let squeue = "[[ \" $* \" == *' -u tester '* ]] || exit 1\necho 41_0";
    fake(
        &d,
        &[("scontrol", scontrol), ("sacctmgr", sacctmgr), ("squeue", squeue), COUNTING_SBATCH],
    );
    let o = sweep(&d, &[plan.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    let t = text(&o);
    assert!(
        t.contains(
            "submitting 2 of 4 runs (MaxSubmitJobs 3 of user tester, 1 of them queued or running)"
        ),
        "{t}"
    );
    let jobs = std::fs::read_to_string(out.join("slurm/jobs.tsv")).unwrap();
    let submitted: Vec<&str> = jobs.lines().map(|l| l.rsplit('\t').next().unwrap()).collect();
    assert_eq!(submitted, ids[..2]);
    // The plan's max-submit, when smaller, wins (and the runs submitted are not again).
    std::fs::remove_file(out.join("slurm/jobs.tsv")).unwrap();
    let capped = d.join("capped.toml");
    let original = std::fs::read_to_string(&plan).unwrap();
    std::fs::write(&capped, original.replace("[grid]", "[slurm]\nmax-submit = 1\n[grid]")).unwrap();
    let o = sweep(&d, &[capped.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(text(&o).contains("submitting 1 of 4 runs (the plan's max-submit)"), "{}", text(&o));
    // At the limit: nothing is submitted, and the output says why.
    std::fs::remove_file(out.join("slurm/jobs.tsv")).unwrap();
    let squeue = "[[ \" $* \" == *' -u tester '* ]] || exit 1\nprintf '41_0\\n41_1\\n41_2\\n'";
    fake(&d, &[("squeue", squeue)]);
    let before = std::fs::read_to_string(d.join("n")).unwrap();
    let o = sweep(&d, &[plan.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("submitting none of 4 runs (MaxSubmitJobs 3"), "{}", text(&o));
    assert_eq!(std::fs::read_to_string(d.join("n")).unwrap(), before, "sbatch was called");
    let _ = std::fs::remove_dir_all(&d);
}

/// Issue 19: a run requeued onto nodes of different CPU types says so in `--status` (its
/// results are bit-identical to no single-CPU run).
#[test]
fn status_shows_the_hosts_and_mixed_cpus_of_a_runs_attempts() {
    let d = tmp("hosts");
    let (_, ids) = prepared(&d);
    let out = d.join("out");
    fake(&d, &[("sacct", "printf '7_0|RUNNING|0:0\\n7_1|PENDING|0:0\\n'")]);
    let r0 = out.join("runs").join(&ids[0]);
    std::fs::write(
        r0.join("attempts.tsv"),
        "unix_time\thost\tcpu\tslurm_task\tslurm_restarts\n\
         1\tnode1\tIntel Xeon Gold 6248\t7_0\t0\n2\tnode7\tAMD EPYC 7742\t7_0\t1\n\
         3\tnode1\tIntel Xeon Gold 6248\t7_0\t2\n",
    )
    .unwrap();
    let r1 = out.join("runs").join(&ids[1]);
    std::fs::write(r1.join("attempts.tsv"), "unix_time\thost\tcpu\tslurm_task\tslurm_restarts\n1\tnode2\tIntel Xeon Gold 6248\t7_1\t0\n").unwrap();
    let st = sweep(&d, &["--status", out.to_str().unwrap()]);
    let s = text(&st);
    let l0 = line_of(&s, &ids[0]);
    assert!(
        l0.contains(" on node1, node7 (mixed CPU types: Intel Xeon Gold 6248; AMD EPYC 7742)"),
        "{l0}"
    );
    let l1 = line_of(&s, &ids[1]);
    assert!(l1.contains(" on node2") && !l1.contains("mixed"), "{l1}");
    let _ = std::fs::remove_dir_all(&d);
}
