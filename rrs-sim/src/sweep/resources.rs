//! The time limit and memory of each run of a Slurm sweep, and the job arrays that they make.
//!
//! Memory, from the first that applies: the last `[[slurm.override]]` that matches the run and
//! sets `mem`, the plan's `[slurm] mem`, else an estimate from the run's own flags
//! ([`MemoryEstimate`]): its replay buffer holds `min(steps, buffer-size)` transitions of
//! [`bytes_per_transition`] bytes, and a checkpoint save holds the buffer twice (the state and
//! its encoded bytes; resuming reads the file and decodes it, twice again), plus the process's
//! base ([`BASE_MIB`]: networks, optimiser, MuJoCo, measured), with a margin of
//! [`MARGIN_PERCENT`], rounded up to [`ROUND_MIB`]. A run whose flags are not `train`'s (a plan
//! with its own `train` command) gets [`FALLBACK_MEM`]. The time: the last matching override
//! that sets `time`, else `[slurm] time`.
//!
//! One array has one `--time` and one `--mem`, so the runs are grouped by their resources into
//! separate arrays (in the order of each group's first run), rather than asking every run for
//! the largest: Hopper's runs need a tenth of Humanoid's memory, and a cluster schedules small
//! requests sooner.
use crate::tasks::TaskName;

use super::plan::{Plan, Run};

/// The memory of a run whose flags tell nothing (not `train`'s).
pub const FALLBACK_MEM: &str = "4G";

/// The resident memory of `rrs-sim train` apart from its replay buffer, MiB: measured
/// (README, cluster section) as the peak less twice the buffer, 54 to 58 MiB for Humanoid (the
/// largest model and networks of the six) with the default `256,256` networks, rounded up.
/// Much wider networks need an explicit `mem`.
pub const BASE_MIB: u64 = 64;

/// The margin over the estimated peak, percent.
pub const MARGIN_PERCENT: u64 = 25;

/// Estimates are rounded up to a multiple of this many MiB.
pub const ROUND_MIB: u64 = 256;

/// Bytes of one stored transition, as `rrs_std::ReplayBuffer` stores them (and a checkpoint
/// encodes them): `f32` observation, next observation and action, a `bool` for termination,
/// and the `f32` reward in the statistics' ring.
pub const fn bytes_per_transition(obs_dim: usize, act_dim: usize) -> u64 {
    (4 * (2 * obs_dim + act_dim) + 1 + 4) as u64
}

/// The estimated peak memory of one run: see the [module docs](self).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MemoryEstimate {
    /// The task.
    pub task: TaskName,
    /// Transitions the buffer holds at the end: `min(steps, buffer_size)`.
    pub transitions: u64,
    /// Bytes of each.
    pub bytes_per_transition: u64,
}

impl MemoryEstimate {
    /// The estimate for a run of `task` with `steps` steps and a buffer of `buffer_size`.
    pub fn new(task: TaskName, steps: u64, buffer_size: usize) -> Self {
        let (obs, act) = task.spaces();
        Self {
            task,
            transitions: steps.min(buffer_size as u64),
            bytes_per_transition: bytes_per_transition(obs, act),
        }
    }

    /// The replay buffer's bytes when full.
    pub fn replay_bytes(&self) -> u64 {
        self.transitions * self.bytes_per_transition
    }

    /// The expected peak, bytes: base plus the buffer twice.
    pub fn peak_bytes(&self) -> u64 {
        (BASE_MIB << 20) + 2 * self.replay_bytes()
    }

    /// What to ask Slurm for, MiB: the peak with the margin, rounded up.
    pub fn mib(&self) -> u64 {
        let with_margin = self.peak_bytes().div_ceil(100) * (100 + MARGIN_PERCENT);
        with_margin.div_ceil(ROUND_MIB << 20) * ROUND_MIB
    }

    /// As `sbatch --mem` takes it (`"6912M"`; Slurm's M is MiB).
    pub fn slurm_mem(&self) -> String {
        format!("{}M", self.mib())
    }

    /// How it was found, for the sweep's output.
    pub fn describe(&self) -> String {
        format!(
            "{}: {} transitions of {} B, twice for a checkpoint, + {BASE_MIB} MiB, + \
             {MARGIN_PERCENT}%",
            self.task, self.transitions, self.bytes_per_transition
        )
    }
}

/// A run's time limit and memory, as `sbatch` takes them.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Resources {
    /// `--time`.
    pub time: String,
    /// `--mem`.
    pub mem: String,
}

/// Where a run's memory came from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum MemFrom {
    /// `[slurm] mem`.
    Plan,
    /// The `[[slurm.override]]` of this number (from 1).
    Override(usize),
    /// Estimated from the run's flags.
    Estimate(MemoryEstimate),
    /// [`FALLBACK_MEM`]: the flags are not `train`'s.
    Fallback,
}

impl MemFrom {
    /// A short phrase.
    pub fn describe(&self) -> String {
        match self {
            Self::Plan => "the plan's [slurm] mem".into(),
            Self::Override(i) => format!("[[slurm.override]] number {i}"),
            Self::Estimate(e) => format!("estimated, {}", e.describe()),
            Self::Fallback => format!(
                "{FALLBACK_MEM}, the default for flags that are not train's (set [slurm] mem)"
            ),
        }
    }
}

/// The resources of `run` under `plan`, and where its memory came from.
pub fn of_run(plan: &Plan, run: &Run) -> (Resources, MemFrom) {
    let mut time = plan.slurm.time.clone();
    let mut mem = None;
    for (i, o) in plan.slurm.overrides.iter().enumerate() {
        if o.matches(run) {
            if let Some(t) = &o.time {
                time.clone_from(t);
            }
            if let Some(m) = &o.mem {
                mem = Some((m.clone(), MemFrom::Override(i + 1)));
            }
        }
    }
    let (mem, from) = mem
        .or_else(|| plan.slurm.mem.clone().map(|m| (m, MemFrom::Plan)))
        .unwrap_or_else(|| estimate(run));
    (Resources { time, mem }, from)
}

/// The estimate from the flags as `train` reads them, or the fallback.
fn estimate(run: &Run) -> (String, MemFrom) {
    let config = super::train_config(run).ok().flatten();
    match config.and_then(|c| Some((c.task_name().ok()?, c))) {
        Some((task, c)) => {
            let e = MemoryEstimate::new(task, c.steps, c.buffer_size);
            (e.slurm_mem(), MemFrom::Estimate(e))
        }
        None => (FALLBACK_MEM.to_string(), MemFrom::Fallback),
    }
}

/// The runs of one job array: their resources, ids (in the order given) and where their
/// memory came from (each description once).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Group {
    /// Time and memory of each of its runs.
    pub resources: Resources,
    /// The runs.
    pub ids: Vec<String>,
    /// Where their memory came from.
    pub why: Vec<String>,
}

/// Groups `runs` by their resources, in the order of each group's first run.
pub fn groups(plan: &Plan, runs: &[&Run]) -> Vec<Group> {
    let mut groups: Vec<Group> = Vec::new();
    for run in runs {
        let (resources, from) = of_run(plan, run);
        let why = from.describe();
        let g = match groups.iter().position(|g| g.resources == resources) {
            Some(i) => &mut groups[i],
            None => {
                groups.push(Group { resources, ids: Vec::new(), why: Vec::new() });
                groups.last_mut().expect("just pushed")
            }
        };
        g.ids.push(run.id.clone());
        if !g.why.contains(&why) {
            g.why.push(why);
        }
    }
    groups
}

#[cfg(test)]
mod tests {
    use rrs_std::ReplayBuffer;

    use super::*;

    /// The bytes per transition are those the buffer stores: each stored transition grows its
    /// encoding (what a checkpoint writes, field by field as in memory) by exactly that much.
    #[test]
    fn bytes_per_transition_is_what_the_buffer_stores() {
        for (obs, act) in [(11, 3), (348, 17)] {
            let encoded = |n: usize| {
                let mut b = ReplayBuffer::new(10_000, obs, act, 0).unwrap();
                for i in 0..n {
                    let o = vec![i as f32; obs];
                    b.push(&o, &vec![0.5; act], 1.0 + i as f32, &o, i % 7 == 0).unwrap();
                }
                rrs_std::checkpoint::to_bytes(&b).unwrap().len() as u64
            };
            // Lengths are varints: 200 and 400 transitions take the same number of bytes.
            let per = (encoded(400) - encoded(200)) / 200;
            assert_eq!(per, bytes_per_transition(obs, act), "({obs}, {act})");
        }
        // Hopper: 11 + 11 + 3 floats, a bool, a float reward.
        assert_eq!(bytes_per_transition(11, 3), 105);
    }

    #[test]
    fn the_estimate_is_base_plus_twice_the_replay_with_the_margin_rounded_up() {
        let h = MemoryEstimate::new(TaskName::Humanoid, 1_000_000, 1_000_000);
        assert_eq!((h.transitions, h.bytes_per_transition), (1_000_000, 2857));
        let peak = (BASE_MIB << 20) + 2 * 2_857_000_000;
        assert_eq!(h.peak_bytes(), peak);
        let mib = h.mib();
        assert_eq!(mib % ROUND_MIB, 0);
        let asked = mib << 20;
        assert!(asked >= peak * (100 + MARGIN_PERCENT) / 100, "{mib}");
        assert!(asked < peak * (100 + MARGIN_PERCENT) / 100 + (ROUND_MIB << 20), "{mib}");
        // Above the old default of 4G, which such a run overflowed, and above the peak measured
        // for it (README: 5,635,004 kB at 10^6 Humanoid transitions) by more than 20%.
        assert!(mib > 4096);
        assert!(asked > 5_635_004 * 1024 * 6 / 5, "{mib}");
        // The buffer holds min(steps, buffer-size) transitions.
        assert_eq!(MemoryEstimate::new(TaskName::Hopper, 300_000, 1_000_000).transitions, 300_000);
        assert_eq!(MemoryEstimate::new(TaskName::Hopper, 300_000, 1000).transitions, 1000);
    }

    const PLAN: &str = "name = \"r\"\n[grid]\ntask = [\"hopper\", \"humanoid\"]\n\
                        seed = [0, 1]\n[fixed]\nsteps = 1000000\n";

    fn resolved(extra: &str) -> Vec<(String, Resources, MemFrom)> {
        let plan = Plan::parse(&format!("{PLAN}{extra}")).unwrap();
        let runs = plan.runs().unwrap();
        runs.iter()
            .map(|r| {
                let (res, from) = of_run(&plan, r);
                (r.id.clone(), res, from)
            })
            .collect()
    }

    #[test]
    fn memory_from_the_task_unless_the_plan_or_an_override_says() {
        let hopper = MemoryEstimate::new(TaskName::Hopper, 1_000_000, 1_000_000).slurm_mem();
        let humanoid = MemoryEstimate::new(TaskName::Humanoid, 1_000_000, 1_000_000).slurm_mem();
        assert_ne!(hopper, humanoid);
        let by_task = |rs: &[(String, Resources, MemFrom)]| -> Vec<(String, String, String)> {
            rs.iter()
                .map(|(id, r, _)| {
                    (id[..id.find('-').unwrap()].to_string(), r.time.clone(), r.mem.clone())
                })
                .collect()
        };
        let t = "04:00:00".to_string();
        let plain = resolved("");
        assert_eq!(
            by_task(&plain),
            [
                ("hopper".into(), t.clone(), hopper.clone()),
                ("hopper".into(), t.clone(), hopper.clone()),
                ("humanoid".into(), t.clone(), humanoid.clone()),
                ("humanoid".into(), t.clone(), humanoid.clone()),
            ]
        );
        assert!(matches!(plain[0].2, MemFrom::Estimate(_)));
        // The plan's mem for all; an override over it for humanoid, a later one for seed 1.
        let over = resolved(
            "[slurm]\nmem = \"2G\"\ntime = \"01:00:00\"\n[[slurm.override]]\n\
             match = { task = \"humanoid\" }\ntime = \"12:00:00\"\nmem = \"9G\"\n\
             [[slurm.override]]\nmatch = { seed = [1], task = [\"humanoid\", \"ant\"] }\nmem = \"10G\"\n",
        );
        let h = |s: &str| s.to_string();
        assert_eq!(
            by_task(&over),
            [
                (h("hopper"), h("01:00:00"), h("2G")),
                (h("hopper"), h("01:00:00"), h("2G")),
                (h("humanoid"), h("12:00:00"), h("9G")),
                (h("humanoid"), h("12:00:00"), h("10G")),
            ]
        );
        assert_eq!(over[0].2, MemFrom::Plan);
        assert_eq!(
            (over[2].2.clone(), over[3].2.clone()),
            (MemFrom::Override(1), MemFrom::Override(2))
        );
        // Groups: one per distinct resources, in the order of their first run.
        let plan = Plan::parse(&format!(
            "{PLAN}[[slurm.override]]\nmatch = {{ seed = 1 }}\ntime = \"9:00:00\"\n"
        ))
        .unwrap();
        let runs = plan.runs().unwrap();
        let refs: Vec<&Run> = runs.iter().collect();
        let g = groups(&plan, &refs);
        let ids = |i: &[usize]| i.iter().map(|&i| runs[i].id.clone()).collect::<Vec<_>>();
        assert_eq!(g.len(), 4);
        assert_eq!(g[0].ids, ids(&[0]));
        assert_eq!((g[1].resources.time.as_str(), g[1].ids.clone()), ("9:00:00", ids(&[1])));
        assert_eq!(g[2].resources.mem, humanoid);
        assert_eq!(g[3].ids, ids(&[3]));
        let plan = Plan::parse(PLAN).unwrap();
        let g = groups(&plan, &refs);
        assert_eq!((g.len(), g[0].ids.clone(), g[1].ids.clone()), (2, ids(&[0, 1]), ids(&[2, 3])));
        assert!(g[1].why[0].contains("Humanoid: 1000000 transitions of 2857 B"), "{:?}", g[1].why);
    }

    #[test]
    fn flags_that_are_not_trains_get_the_fallback() {
        let plan =
            Plan::parse("name = \"w\"\ntrain = [\"wrapper\"]\n[grid]\nwhatever = [1]\n").unwrap();
        let run = &plan.runs().unwrap()[0];
        let (res, from) = of_run(&plan, run);
        assert_eq!((res.mem.as_str(), from), (FALLBACK_MEM, MemFrom::Fallback));
    }
}
