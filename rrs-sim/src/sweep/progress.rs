//! The first line of `sweep --status`: how many rounds of the plan's `[order] rounds` axis are
//! complete, and the time left at the speed the finished runs measured.
//!
//! A round is complete when every run with that value of the round axis (a seed, usually) has
//! finished; a report uses complete rounds only by default, so this is what a stopped study
//! can report. The time left is the unfinished steps of every run (its `--steps` less its last
//! evaluated step) at the seconds per step of the finished runs of its task (of all finished
//! runs for a task with none yet), in hours of one worker; with `[local] workers` in the plan,
//! also divided among them.
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use super::layout::{self, Manifest, last_step, run_dir};
use super::plan::Plan;
use crate::train::summary::Summary;

/// Seconds per step measured by finished runs: per task, and over all of them.
#[derive(Debug, Default)]
struct Speed {
    per_task: BTreeMap<String, (f64, u64)>,
    all: (f64, u64),
}

impl Speed {
    fn add(&mut self, task: &str, wall_s: f64, steps: u64) {
        let t = self.per_task.entry(task.to_string()).or_default();
        *t = (t.0 + wall_s, t.1 + steps);
        self.all = (self.all.0 + wall_s, self.all.1 + steps);
    }

    /// Seconds per step for `task`, if any run has finished.
    fn of(&self, task: &str) -> Option<f64> {
        let (s, n) = self.per_task.get(task).copied().filter(|&(_, n)| n > 0).or(
            // No finished run of this task: the mean of all.
            (self.all.1 > 0).then_some(self.all),
        )?;
        Some(s / n as f64)
    }
}

/// The progress line of the sweep folder `dir` (without a trailing newline), or `None` when
/// nothing can be said (no manifest).
pub fn line(dir: &Path) -> Option<String> {
    let manifest = Manifest::load(dir).ok()?;
    let plan = Plan::load(&dir.join("plan.toml")).ok();
    let axis = plan.as_ref().and_then(|p| p.order.rounds.clone());
    let workers = plan.as_ref().and_then(|p| p.local.workers);

    let mut speed = Speed::default();
    let mut finished = BTreeMap::new();
    for run in &manifest.runs {
        let rd = run_dir(dir, &run.id);
        let summary = std::fs::read_to_string(rd.join(layout::train_files::SUMMARY))
            .ok()
            .and_then(|t| toml::from_str::<Summary>(&t).ok());
        if let Some(s) = &summary {
            speed.add(run.get("task").unwrap_or(""), s.wall_s, s.steps);
        }
        finished.insert(run.id.clone(), summary.is_some());
    }

    let mut s = String::new();
    if let Some(axis) = &axis {
        // Rounds in plan order (the order in which the sweep runs them).
        let mut rounds: Vec<(String, usize, usize)> = Vec::new();
        for run in &manifest.runs {
            let value = run.get(axis).unwrap_or("-").to_string();
            let done = usize::from(finished[&run.id]);
            match rounds.iter_mut().find(|r| r.0 == value) {
                Some(r) => (r.1, r.2) = (r.1 + done, r.2 + 1),
                None => rounds.push((value, done, 1)),
            }
        }
        let complete = rounds.iter().filter(|r| r.1 == r.2).count();
        let _ = write!(s, "rounds by {axis}: {complete} of {} complete", rounds.len());
        if let Some((v, done, n)) = rounds.iter().find(|r| r.1 < r.2) {
            let _ = write!(s, " (round {axis} = {v}: {done} of {n} runs finished)");
        }
        s.push_str("; ");
    }

    let (mut left_s, mut unknown) = (0.0f64, 0usize);
    for run in manifest.runs.iter().filter(|r| !finished[&r.id]) {
        let Some(total) = run.get("steps").and_then(|v| v.parse::<u64>().ok()) else {
            unknown += 1;
            continue;
        };
        let done = last_step(&run_dir(dir, &run.id)).unwrap_or(0).min(total);
        match speed.of(run.get("task").unwrap_or("")) {
            Some(per_step) => left_s += (total - done) as f64 * per_step,
            None => unknown += 1,
        }
    }
    if speed.all.1 == 0 {
        s.push_str("time left: not yet measured (no run has finished)");
    } else {
        let hours = left_s / 3600.0;
        let _ = write!(s, "time left at the finished runs' speed: {hours:.1} h of one worker");
        if let Some(w) = workers.filter(|&w| w > 1) {
            let _ = write!(s, " ({:.1} h with {w} workers)", hours / w as f64);
        }
        if unknown > 0 {
            let _ = write!(s, ", and {unknown} run(s) without a step count");
        }
    }
    Some(s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::plan::Flag;

    fn summary(wall_s: f64, steps: u64) -> String {
        format!(
            "steps = {steps}\nfinal_eval_mean = 1.0\nfinal_eval_std = 0.0\nbest_eval_mean = 1.0\n\
             wall_s = {wall_s}\nlearn_steps = {steps}\nlearn_steps_per_s = 1.0\n\
             gflops_per_s = 1.0\ngit_commit = \"x\"\ngit_dirty = false\nbinary_hash = \"y\"\n\
             binary_hashes = [\"y\"]\n"
        )
    }

    /// Two rounds of two tasks: hopper and ant of seed 0 finished (3.6 and 7.2 s per step),
    /// hopper of seed 1 at step 400 of 1000, ant of seed 1 not started: 600 * 3.6 + 1000 * 7.2
    /// = 9360 s = 2.6 h left, 1.3 h with two workers; one round of two complete.
    #[test]
    fn rounds_done_and_time_left_from_the_finished_runs() {
        let dir = std::env::temp_dir().join(format!("rrs-progress-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            dir.join("plan.toml"),
            "name = \"p\"\n[grid]\ntask = [\"hopper\", \"ant\"]\nseed = [0, 1]\n[fixed]\n\
             steps = 1000\n[order]\nrounds = \"seed\"\n[local]\nworkers = 2\n",
        )
        .unwrap();
        let run = |task: &str, seed: u32| super::super::plan::Run {
            id: format!("{task}-s{seed}"),
            args: vec![
                Flag { flag: "seed".into(), value: Some(seed.to_string()) },
                Flag { flag: "steps".into(), value: Some("1000".into()) },
                Flag { flag: "task".into(), value: Some(task.into()) },
            ],
        };
        let runs = vec![run("hopper", 0), run("ant", 0), run("hopper", 1), run("ant", 1)];
        Manifest { name: "p".into(), train: vec!["x".into()], runs }.save(&dir).unwrap();
        for (id, wall) in [("hopper-s0", 3600.0), ("ant-s0", 7200.0)] {
            std::fs::create_dir_all(run_dir(&dir, id)).unwrap();
            std::fs::write(run_dir(&dir, id).join("summary.toml"), summary(wall, 1000)).unwrap();
        }
        let rd = run_dir(&dir, "hopper-s1");
        std::fs::create_dir_all(&rd).unwrap();
        std::fs::write(rd.join("metrics.csv"), "step,eval_mean\n0,1\n400,2\n").unwrap();
        let line = line(&dir).unwrap();
        assert_eq!(
            line,
            "rounds by seed: 1 of 2 complete (round seed = 1: 0 of 2 runs finished); time left \
             at the finished runs' speed: 2.6 h of one worker (1.3 h with 2 workers)"
        );
        // Before any run finishes, no speed to extrapolate from.
        for id in ["hopper-s0", "ant-s0"] {
            std::fs::remove_file(run_dir(&dir, id).join("summary.toml")).unwrap();
        }
        assert!(line_without_speed(&dir), "{}", super::line(&dir).unwrap());
        let _ = std::fs::remove_dir_all(&dir);
    }

    fn line_without_speed(dir: &Path) -> bool {
        super::line(dir).unwrap().ends_with("time left: not yet measured (no run has finished)")
    }
}
