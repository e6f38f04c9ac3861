//! Crashes at any instant (issue 17): `rrs-sim train` killed with SIGKILL at seeded random
//! instants, many of them while a checkpoint is being written, and resumed each time, ends
//! with the metrics, summary, learner and replay buffer of a run that was never interrupted,
//! bit for bit, with no row lost or repeated.
//!
//! Two kinds of kill, in a seeded random order: after a random delay (the process may be
//! starting, evaluating, learning or writing), or at the moment the k-th checkpoint's temporary
//! file appears (k random in 1..=3, so that the run still advances between kills), which lands
//! inside the checkpoint's write. A kill counts as one during a write when the temporary file
//! was still there after the process died.
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use rrs_sim::train::files;
use rrs_std::checkpoint;

mod common;

/// Kills at least this many.
const KILLS: usize = 100;
/// Kills that must land during a checkpoint write (the harness goes on killing at checkpoints
/// until they have).
const IN_WRITE: usize = 10;
/// The seed of the kill schedule (change it to explore; the test prints it).
const SEED: u64 = 17;

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rrs-sim-crash-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// A small run: Hopper, TD3 with `rrs:auto` and reward noise (every random source and the
/// alpha rule's state go through the checkpoint), a checkpoint at the first episode end after
/// every 100 steps.
const RUN: [&str; 26] = [
    "--task",
    "hopper",
    "--algo",
    "td3",
    "--shaping",
    "rrs:auto",
    "--reward-noise",
    "0.01",
    "--steps",
    "2500",
    "--start-steps",
    "500",
    "--eval-every",
    "250",
    "--eval-episodes",
    "1",
    "--checkpoint-every",
    "100",
    "--hidden",
    "16,16",
    "--batch-size",
    "16",
    "--buffer-size",
    "4000",
    "--rrs-window",
    "300",
];

fn spawn(dir: &Path) -> Child {
    let d = dir.to_str().unwrap();
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_rrs-sim"));
    cmd.arg("train");
    if dir.join(files::CONFIG_BIN).exists() {
        cmd.args(["--resume", d]);
    } else {
        cmd.args(RUN).args(["--out", d]);
    }
    cmd.arg("--quiet").stdout(Stdio::null()).stderr(Stdio::null()).spawn().unwrap()
}

/// splitmix64.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
}

/// The temporary checkpoint file in `dir`, if there is one now.
fn checkpoint_tmp(dir: &Path) -> Option<PathBuf> {
    let prefix = format!(".{}.tmp-", files::CHECKPOINT);
    std::fs::read_dir(dir)
        .ok()?
        .filter_map(Result::ok)
        .find_map(|e| e.file_name().to_string_lossy().starts_with(&prefix).then(|| e.path()))
}

fn sigkill(child: &mut Child) {
    let sent = Command::new("kill").args(["-KILL", &child.id().to_string()]).status().unwrap();
    assert!(sent.success());
    child.wait().unwrap();
}

/// [`common::curve`], checking too that the file ends with a whole line.
fn curve(dir: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(dir.join(files::METRICS_CSV)).unwrap();
    assert!(text.ends_with('\n'));
    common::curve(dir)
}

/// The learner, the replay buffer and the arm of the final checkpoint, and where the run
/// stands (step, episode, random stream, recent returns), as bytes.
fn learner_bytes(dir: &Path) -> Vec<u8> {
    let st = common::checkpoint_state(dir);
    let mut bytes = common::learner_bytes(&st);
    bytes.extend(checkpoint::to_bytes(&(st.step, st.episode, st.rng, st.recent)).unwrap());
    bytes
}

#[test]
fn sigkill_at_random_instants_and_during_checkpoints_changes_nothing() {
    let whole = tmp("whole");
    let t = Instant::now();
    let status = spawn(&whole).wait().unwrap();
    assert!(status.success(), "the uninterrupted run failed");
    let run_s = t.elapsed().as_secs_f64();

    let dir = tmp("killed");
    let mut rng = Rng(SEED);
    let (mut kills, mut in_write, mut starts) = (0, 0, 0);
    let deadline = Instant::now() + Duration::from_secs(600);
    loop {
        assert!(Instant::now() < deadline, "no end after {starts} starts, {kills} kills");
        let mut child = spawn(&dir);
        starts += 1;
        if kills >= KILLS && in_write >= IN_WRITE {
            let status = child.wait().unwrap();
            assert!(status.success(), "the last resume failed: {status}");
            break;
        }
        // Once KILLS are made, only kills at a checkpoint until IN_WRITE landed in a write (on a
        // quiet machine a write is over in a millisecond, so fewer random kills land in one).
        let at_checkpoint = rng.below(2) == 0 || kills >= KILLS;
        let killed = if at_checkpoint {
            // Kill when the k-th checkpoint's temporary file appears.
            let k = 1 + rng.below(3);
            let (mut seen, mut was_there) = (0, false);
            loop {
                if let Some(status) = child.try_wait().unwrap() {
                    assert!(status.success(), "train failed: {status}");
                    break None;
                }
                // One process writes each checkpoint through the same temporary name: a new
                // checkpoint is the file appearing again.
                let there = checkpoint_tmp(&dir);
                if let Some(p) = &there
                    && !was_there
                {
                    seen += 1;
                    if seen == k {
                        sigkill(&mut child);
                        break Some(p.exists());
                    }
                }
                was_there = there.is_some();
                // No sleep: a checkpoint write of this run lasts about a millisecond.
            }
        } else {
            // A random instant within the uninterrupted run's duration.
            let delay = Duration::from_micros(rng.below((run_s * 1e6) as u64 + 1));
            let t = Instant::now();
            loop {
                if let Some(status) = child.try_wait().unwrap() {
                    assert!(status.success(), "train failed: {status}");
                    break None;
                }
                if t.elapsed() >= delay {
                    sigkill(&mut child);
                    break Some(checkpoint_tmp(&dir).is_some());
                }
                std::thread::sleep(Duration::from_micros(500));
            }
        };
        match killed {
            Some(during_write) => {
                kills += 1;
                in_write += usize::from(during_write);
            }
            // It finished before the kill: start over, for the kills still to make.
            None => {
                let _ = std::fs::remove_dir_all(&dir);
            }
        }
    }
    eprintln!(
        "crash harness (seed {SEED}): {kills} SIGKILLs survived ({in_write} during a checkpoint \
         write), {starts} processes, uninterrupted run {run_s:.1} s"
    );
    assert!(kills >= KILLS);
    assert!(in_write >= IN_WRITE, "only {in_write} kills landed in a checkpoint write");
    let (a, b) = (curve(&whole), curve(&dir));
    assert_eq!(a.len(), 2 + 2500 / 250, "header, step 0 and every 250 steps");
    assert_eq!(a, b, "the metrics differ");
    assert_eq!(common::summary(&whole), common::summary(&dir), "the summaries differ");
    assert!(learner_bytes(&whole) == learner_bytes(&dir), "the final states differ");
    // No temporary file and no lock is left behind.
    let left: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.') || n == "run.lock")
        .collect();
    assert!(left.is_empty(), "left behind: {left:?}");
    for d in [whole, dir] {
        let _ = std::fs::remove_dir_all(d);
    }
}
