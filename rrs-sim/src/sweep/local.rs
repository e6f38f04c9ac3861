//! The local executor: N worker processes on this machine.
//!
//! Runs that finished are skipped; unfinished ones continue with `train --resume`. Each worker
//! starts `train` in a process group of its own, so the terminal's Ctrl-C reaches only this
//! process, which then sends SIGINT to every training process, waits for them (they stop at
//! their last checkpoint) and returns; a second Ctrl-C sends SIGKILL.
use std::collections::{HashMap, VecDeque};
use std::io::IsTerminal as _;
use std::os::unix::process::CommandExt as _;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, mpsc};
use std::time::{Duration, Instant};

use anyhow::Result;
use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use nix::sys::signal::{Signal, kill};
use nix::unistd::Pid;

use super::exec::{Attempt, Busy, Outcome, RunRecord, Start, command, conclude};
use super::layout::{Manifest, RunState, last_step, run_dir};

/// How progress is shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Progress {
    /// Bars (indicatif) on stderr: chosen when stderr is a terminal.
    Bars,
    /// Plain lines on stderr: an event per line, and the steps of the running runs every
    /// `every`.
    Lines {
        /// How often the running runs' steps are printed.
        every: Duration,
    },
    /// Nothing.
    Quiet,
}

impl Progress {
    /// Bars on a terminal, plain lines (every minute) otherwise.
    pub fn auto() -> Self {
        if std::io::stderr().is_terminal() {
            Self::Bars
        } else {
            Self::Lines { every: Duration::from_secs(60) }
        }
    }
}

/// What a local sweep did.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Summary {
    /// Runs already finished before this sweep started (skipped).
    pub skipped: usize,
    /// Runs finished by this sweep.
    pub finished: Vec<String>,
    /// Runs stopped by Ctrl-C (resumable).
    pub interrupted: Vec<String>,
    /// Runs whose attempt failed, and why.
    pub failed: Vec<(String, String)>,
    /// Runs that another live process was writing (their lock's message): left to it.
    pub busy: Vec<(String, String)>,
    /// Runs not started because of Ctrl-C.
    pub not_started: usize,
}

enum Event {
    Started(String, Start),
    Ended(String, Outcome),
}

struct Shared {
    queue: VecDeque<(String, RunRecord)>,
    /// Running training processes: run id to process id.
    running: HashMap<String, u32>,
}

/// Runs every unfinished run of the sweep in `dir` with `workers` worker processes (a finished
/// run's checkpoint is deleted unless `keep_checkpoints`).
/// `stop` counts Ctrl-Cs (the caller's handler increments it): at 1 the training processes get
/// SIGINT and no more runs start, at 2 or more SIGKILL.
///
/// # Errors
/// When a run's record cannot be read or its log opened; the runs already started still end
/// first.
pub fn run(
    dir: &Path,
    manifest: &Manifest,
    workers: usize,
    stop: &Arc<AtomicUsize>,
    progress: Progress,
    keep_checkpoints: bool,
) -> Result<Summary> {
    let mut summary = Summary::default();
    let mut queue = VecDeque::new();
    for r in &manifest.runs {
        let rd = run_dir(dir, &r.id);
        if RunState::of(&rd) == RunState::Finished {
            summary.skipped += 1;
        } else {
            queue.push_back((r.id.clone(), RunRecord::load(&rd)?));
        }
    }
    let todo = queue.len();
    let totals: HashMap<String, Option<u64>> = queue
        .iter()
        .map(|(id, rec)| (id.clone(), rec.run.get("steps").and_then(|s| s.parse().ok())))
        .collect();
    let shared = Arc::new(Mutex::new(Shared { queue, running: HashMap::new() }));
    let (tx, rx) = mpsc::channel::<Result<Event>>();
    let mut view = View::new(progress, manifest.runs.len(), summary.skipped);

    let handles: Vec<_> = (0..workers.max(1).min(todo.max(1)))
        .map(|_| {
            let (shared, tx, stop, dir) =
                (shared.clone(), tx.clone(), stop.clone(), dir.to_owned());
            std::thread::spawn(move || worker(&dir, &shared, &tx, &stop, keep_checkpoints))
        })
        .collect();
    drop(tx);

    let mut signalled = 0;
    let mut error = None;
    loop {
        match rx.recv_timeout(Duration::from_millis(250)) {
            Ok(Ok(Event::Started(id, start))) => view.started(&id, start, totals[&id]),
            Ok(Ok(Event::Ended(id, outcome))) => {
                view.ended(&id, &outcome);
                match outcome {
                    Outcome::Finished => summary.finished.push(id),
                    Outcome::Interrupted => summary.interrupted.push(id),
                    Outcome::Failed(why) => summary.failed.push((id, why)),
                    Outcome::Busy(why) => summary.busy.push((id, why)),
                }
            }
            Ok(Err(e)) => {
                // A run that cannot start: stop the sweep as Ctrl-C would.
                stop.fetch_max(1, Ordering::SeqCst);
                error.get_or_insert(e);
            }
            Err(mpsc::RecvTimeoutError::Timeout) => {}
            Err(mpsc::RecvTimeoutError::Disconnected) => break,
        }
        let asked = stop.load(Ordering::SeqCst);
        if asked > signalled {
            let signal = if asked >= 2 { Signal::SIGKILL } else { Signal::SIGINT };
            let running = shared.lock().expect("a worker panicked").running.clone();
            view.note(&format!(
                "stopping: {signal} to {} training process(es){}",
                running.len(),
                if asked >= 2 { "" } else { "; Ctrl-C again to kill them" }
            ));
            for pid in running.values() {
                let _ = kill(Pid::from_raw(*pid as i32), signal);
            }
            signalled = asked;
        }
        let running = shared.lock().expect("a worker panicked").running.clone();
        view.tick(dir, &running, &totals);
    }
    for h in handles {
        h.join().expect("a sweep worker panicked");
    }
    summary.not_started = shared.lock().expect("a worker panicked").queue.len();
    view.finish();
    match error {
        Some(e) => Err(e),
        None => Ok(summary),
    }
}

fn worker(
    dir: &Path,
    shared: &Mutex<Shared>,
    tx: &mpsc::Sender<Result<Event>>,
    stop: &AtomicUsize,
    keep_checkpoints: bool,
) {
    loop {
        let mut guard = shared.lock().expect("the sweep's state is poisoned");
        if stop.load(Ordering::SeqCst) > 0 {
            return;
        }
        let Some((id, record)) = guard.queue.pop_front() else { return };
        let rd = run_dir(dir, &id);
        let Attempt { mut cmd, start, lock } = match command(&record, &rd) {
            Ok(c) => c,
            Err(e) => match e.downcast::<Busy>() {
                // Another process writes this run: leave it to that one, go on with the next.
                Ok(busy) => {
                    drop(guard);
                    let _ = tx.send(Ok(Event::Ended(id, Outcome::Busy(busy.0))));
                    continue;
                }
                Err(e) => {
                    let _ = tx.send(Err(e));
                    return;
                }
            },
        };
        // Its own process group: the terminal's Ctrl-C goes to the sweep only, which passes it on.
        let child = cmd.process_group(0).spawn();
        let mut child = match child {
            Ok(c) => c,
            Err(e) => {
                let _ = tx.send(Err(anyhow::anyhow!("cannot start {:?}: {e}", record.train)));
                return;
            }
        };
        guard.running.insert(id.clone(), child.id());
        drop(guard);
        let _ = tx.send(Ok(Event::Started(id.clone(), start)));
        let status = child.wait();
        shared.lock().expect("the sweep's state is poisoned").running.remove(&id);
        let stopped = stop.load(Ordering::SeqCst) > 0;
        let outcome = match status {
            Ok(status) => conclude(&rd, status, stopped, keep_checkpoints),
            Err(e) => Err(anyhow::anyhow!("cannot wait for run {id}: {e}")),
        };
        drop(lock);
        let _ = tx.send(outcome.map(|o| Event::Ended(id, o)));
    }
}

/// The progress view: bars or lines.
struct View {
    mode: Progress,
    total: usize,
    done: usize,
    multi: Option<MultiProgress>,
    overall: Option<ProgressBar>,
    bars: HashMap<String, ProgressBar>,
    last_lines: Instant,
}

impl View {
    fn new(mode: Progress, total: usize, done: usize) -> Self {
        let (multi, overall) = if mode == Progress::Bars {
            let multi = MultiProgress::with_draw_target(ProgressDrawTarget::stderr());
            let overall = multi.add(ProgressBar::new(total as u64));
            overall.set_style(
                ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len} runs, {elapsed}")
                    .expect("a valid template")
                    .progress_chars("=> "),
            );
            overall.set_prefix("sweep");
            overall.set_position(done as u64);
            overall.enable_steady_tick(Duration::from_secs(1));
            (Some(multi), Some(overall))
        } else {
            (None, None)
        };
        Self { mode, total, done, multi, overall, bars: HashMap::new(), last_lines: Instant::now() }
    }

    fn line(&self, text: &str) {
        match (&self.mode, &self.multi) {
            (Progress::Bars, Some(m)) => {
                let _ = m.println(text);
            }
            (Progress::Lines { .. }, _) => eprintln!("rrs-sim sweep: {text}"),
            _ => {}
        }
    }

    fn note(&self, text: &str) {
        self.line(text);
    }

    fn started(&mut self, id: &str, start: Start, total: Option<u64>) {
        let how = if start == Start::Resume { "resume" } else { "start" };
        self.line(&format!("[{}/{}] {how} {id}", self.done, self.total));
        if let Some(m) = &self.multi {
            let bar = m.add(ProgressBar::new(total.unwrap_or(0)));
            bar.set_style(
                ProgressStyle::with_template(
                    "  {prefix:40} [{bar:30}] {pos}/{len} steps, {elapsed}",
                )
                .expect("a valid template")
                .progress_chars("=> "),
            );
            bar.set_prefix(id.to_string());
            self.bars.insert(id.to_string(), bar);
        }
    }

    fn ended(&mut self, id: &str, outcome: &Outcome) {
        if *outcome == Outcome::Finished {
            self.done += 1;
        }
        let what = match outcome {
            Outcome::Finished => "finished".to_string(),
            Outcome::Interrupted => "interrupted (re-run to resume)".to_string(),
            Outcome::Failed(why) => format!("FAILED: {why}"),
            Outcome::Busy(_) => "busy (another process is writing it)".to_string(),
        };
        self.line(&format!("[{}/{}] {what} {id}", self.done, self.total));
        if let Some(bar) = self.bars.remove(id) {
            bar.finish_and_clear();
            if let Some(m) = &self.multi {
                m.remove(&bar);
            }
        }
        if let Some(o) = &self.overall {
            o.set_position(self.done as u64);
        }
    }

    fn tick(
        &mut self,
        dir: &Path,
        running: &HashMap<String, u32>,
        totals: &HashMap<String, Option<u64>>,
    ) {
        match self.mode {
            Progress::Bars => {
                for (id, bar) in &self.bars {
                    if let Some(step) = last_step(&run_dir(dir, id)) {
                        bar.set_position(step);
                    }
                }
            }
            Progress::Lines { every }
                if self.last_lines.elapsed() >= every && !running.is_empty() =>
            {
                self.last_lines = Instant::now();
                let mut ids: Vec<_> = running.keys().collect();
                ids.sort();
                let parts: Vec<String> = ids
                    .iter()
                    .map(|id| {
                        let step =
                            last_step(&run_dir(dir, id)).map_or("-".into(), |s| s.to_string());
                        let total = totals
                            .get(*id)
                            .copied()
                            .flatten()
                            .map_or("?".into(), |t| t.to_string());
                        format!("{id} {step}/{total}")
                    })
                    .collect();
                eprintln!(
                    "rrs-sim sweep: [{}/{}] running: {}",
                    self.done,
                    self.total,
                    parts.join(", ")
                );
            }
            _ => {}
        }
    }

    fn finish(&mut self) {
        if let Some(o) = &self.overall {
            o.finish();
        }
    }
}
