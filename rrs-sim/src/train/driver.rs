//! Starting, resuming and driving a run: the loop of collect, update, evaluate, log and
//! checkpoint.
use std::io::Write as _;
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use rand::RngExt;
use rrs_std::{Batch, checkpoint};

use super::config::TrainConfig;
use super::eval::{evaluate, metrics_row, to_f32};
use super::files::{self, io_err, metrics_header, write_atomic};
use super::progress::{Eta, evals_left, fmt_duration};
use super::state::{STREAM_TRAIN_ENV, TrainState, derive_seed};
use super::summary::Summary;
use crate::algo::to_env_action;
use crate::{Env, SimError, make};

/// How a run is driven (not part of its configuration: none of this changes its numbers).
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Set by a Ctrl-C handler: finish the episode, checkpoint, stop.
    pub interrupt: Option<Arc<AtomicBool>>,
    /// Stop (with a checkpoint) at the first episode boundary at or after this step, as if
    /// interrupted there. For tests of `--resume`.
    pub stop_after: Option<u64>,
    /// Draw a progress bar on stderr (otherwise plain log lines on stdout).
    pub progress: bool,
    /// No log lines at all.
    pub quiet: bool,
}

/// How [`start`] or [`resume`] ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// All steps done; `summary.toml` written.
    Finished(Box<Summary>),
    /// Stopped early with a checkpoint at this step; `--resume` continues.
    Stopped(u64),
}

/// The configuration file: the configuration, then `[build]`, the build that started the run.
fn config_toml(config: &TrainConfig) -> Result<String, String> {
    let mut text = config.to_toml()?;
    let build = toml::to_string(super::provenance::current()).map_err(|e| e.to_string())?;
    text.push_str("\n[build]\n");
    text.push_str(&build);
    Ok(text)
}

/// Starts a run in `dir` (created if needed), writing its configuration first.
///
/// # Errors
/// For an invalid configuration, an existing run in `dir`, or a file that cannot be written.
pub fn start(config: &TrainConfig, dir: &Path, opts: &RunOptions) -> Result<Outcome, String> {
    config.validate()?;
    std::fs::create_dir_all(dir).map_err(io_err(dir))?;
    if dir.join(files::CONFIG_BIN).exists() {
        return Err(format!(
            "{} already holds a run; continue it with --resume {0}, or choose another --out",
            dir.display()
        ));
    }
    // What a start killed before its config.bin left.
    files::remove_temporaries(dir);
    let bin = checkpoint::to_bytes(config).map_err(|e| e.to_string())?;
    // config.bin last: it marks the folder as a run's, so a process killed before it leaves a
    // folder that `start` takes again, never a run without its config.toml.
    write_atomic(&dir.join(files::CONFIG), config_toml(config)?.as_bytes())?;
    write_atomic(&dir.join(files::METRICS_CSV), format!("{}\n", metrics_header()).as_bytes())?;
    write_atomic(&dir.join(files::CONFIG_BIN), &bin)?;
    let mut env = make(config.task_name()?).map_err(|e| e.to_string())?;
    let state = TrainState::fresh(config, env.observation_dim(), env.action_dim())?;
    drive(state, env.as_mut(), dir, opts)
}

/// Continues the run in `dir` from its checkpoint (or from the start, when it stopped before
/// its first one).
///
/// # Errors
/// When `dir` holds no run, or its files are damaged or of an earlier version of this program.
pub fn resume(dir: &Path, opts: &RunOptions) -> Result<Outcome, String> {
    let config_path = dir.join(files::CONFIG_BIN);
    if !config_path.exists() {
        return Err(format!("{} holds no run (no {})", dir.display(), files::CONFIG_BIN));
    }
    let config: TrainConfig = checkpoint::load(&config_path).map_err(|e| {
        format!("{}: {e} (a run of an earlier version cannot be resumed)", config_path.display())
    })?;
    let mut env = make(config.task_name()?).map_err(|e| e.to_string())?;
    let ckpt = dir.join(files::CHECKPOINT);
    let state = if ckpt.exists() {
        let state: TrainState = checkpoint::load(&ckpt).map_err(|e| e.to_string())?;
        if state.config != config {
            return Err(format!(
                "{} is of another run than {}",
                ckpt.display(),
                config_path.display()
            ));
        }
        state
            .check(env.observation_dim(), env.action_dim())
            .map_err(|e| format!("{}: {e}", ckpt.display()))?;
        state
    } else {
        TrainState::fresh(&config, env.observation_dim(), env.action_dim())?
    };
    files::remove_temporaries(dir);
    // Rows of evaluations the state has not seen are recomputed: drop them.
    let csv_path = dir.join(files::METRICS_CSV);
    let text = match std::fs::read(&csv_path) {
        Ok(bytes) => String::from_utf8_lossy(&bytes).into_owned(),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => String::new(),
        Err(e) => return Err(format!("cannot read {}: {e}", csv_path.display())),
    };
    let kept = files::kept_metrics_rows(&text, state.last_eval.map(|e| e.0));
    write_atomic(&csv_path, kept.as_bytes())?;
    drive(state, env.as_mut(), dir, opts)
}

/// Evaluates, writes the metrics row, and returns the seconds it took.
fn evaluation(
    st: &mut TrainState,
    eval_env: &mut dyn Env,
    csv: &mut std::fs::File,
    csv_path: &Path,
    wall_s: impl Fn(&TrainState) -> f64,
) -> Result<f64, String> {
    let t = Instant::now();
    let cfg = &st.config;
    let (mean, std) = evaluate(eval_env, &mut st.agent, cfg.seed, cfg.eval_episodes)?;
    st.last_eval = Some((st.step, mean, std));
    st.best_eval = Some(st.best_eval.map_or(mean, |b: f64| b.max(mean)));
    let eval_s = t.elapsed().as_secs_f64();
    let row = metrics_row(st, mean, std, wall_s(st), eval_s);
    csv.write_all(row.as_bytes()).map_err(io_err(csv_path))?;
    Ok(eval_s)
}

/// The main loop, from `state` to the end or to a stop.
fn drive(
    mut st: TrainState,
    env: &mut dyn Env,
    dir: &Path,
    opts: &RunOptions,
) -> Result<Outcome, String> {
    let cfg = st.config.clone();
    let task = cfg.task_name()?;
    st.note_build(super::provenance::current());
    let mut eval_env = make(task).map_err(|e| e.to_string())?;
    let (od, ad) = (env.observation_dim(), env.action_dim());
    let bounds = env.action_bounds().to_vec();
    let mut batch = Batch::new(cfg.hyper.batch, od, ad);
    let mut rewards = vec![0.0f32; cfg.hyper.batch];
    let (mut obs, mut next_obs) = (Vec::with_capacity(od), Vec::with_capacity(od));
    let mut action = vec![0.0f32; ad];
    let mut env_action = vec![0.0f64; ad];
    let mut in_episode = false;
    let csv_path = dir.join(files::METRICS_CSV);
    let mut csv = std::fs::OpenOptions::new()
        .append(true)
        .create(true)
        .open(&csv_path)
        .map_err(io_err(&csv_path))?;
    let t0 = Instant::now();
    let wall = |st: &TrainState| st.wall_s + t0.elapsed().as_secs_f64();
    let mut last_draw = Instant::now();
    let (mut eta, mut eval_total_s) = (Eta::default(), 0.0);
    let train_seed = derive_seed(cfg.seed, STREAM_TRAIN_ENV);
    let log = |line: &str| {
        if opts.quiet {
            return;
        }
        if opts.progress {
            eprint!("\r\x1b[K");
        }
        println!("{line}");
    };
    let status = |st: &TrainState, eta: &Eta| {
        let rate = eta.learn_rate().map_or_else(|| "-".into(), |r| format!("{r:.0}"));
        let eval = st.last_eval.map_or_else(|| "-".into(), |(_, m, s)| format!("{m:.1} +- {s:.1}"));
        let alpha = st.arm.alpha().map_or_else(|| "-".into(), |a| format!("{a}"));
        let left = eta.seconds_left(
            st.step,
            cfg.steps,
            cfg.start_steps,
            evals_left(st.step, cfg.steps, cfg.eval_every),
        );
        format!(
            "step {}/{}  {rate} learning steps/s  eval {eval}  alpha {alpha}  left {}",
            st.step,
            cfg.steps,
            fmt_duration(left)
        )
    };
    // Each checkpoint's size and time are logged: what a Slurm sweep's `signal-margin` must
    // leave room for.
    let save = |st: &mut TrainState, wall_now: f64| -> Result<(), String> {
        let saved_wall = st.wall_s;
        st.wall_s = wall_now;
        let t = Instant::now();
        let path = dir.join(files::CHECKPOINT);
        let result = checkpoint::save(&path, st).map_err(|e| {
            let kept = if path.exists() {
                format!("{} is the previous one, unchanged", path.display())
            } else {
                "the run has no checkpoint yet".to_string()
            };
            format!(
                "cannot write the checkpoint of step {}: {e}; {kept} (make room, then --resume {})",
                st.step,
                dir.display()
            )
        });
        st.wall_s = saved_wall;
        if result.is_ok() {
            let mb = std::fs::metadata(&path).map_or(0.0, |m| m.len() as f64 / 1e6);
            let secs = t.elapsed().as_secs_f64();
            log(&format!("checkpoint at step {}: {mb:.1} MB in {secs:.2} s", st.step));
        }
        result
    };
    log(&format!(
        "rrs-sim train: {} {} shaping {} noise {} seed {}, {} steps (from step {}), out {}",
        cfg.algo,
        task,
        cfg.shaping,
        cfg.reward_noise,
        cfg.seed,
        cfg.steps,
        st.step,
        dir.display()
    ));
    // The untrained policy: every curve starts at step 0.
    if st.step == 0 && st.last_eval.is_none() {
        let secs = evaluation(&mut st, eval_env.as_mut(), &mut csv, &csv_path, wall)?;
        eta.evaluation(secs);
        eval_total_s += secs;
    }

    while st.step < cfg.steps {
        if !in_episode {
            let interrupted = opts.interrupt.as_ref().is_some_and(|f| f.load(Ordering::SeqCst));
            let stop = interrupted || opts.stop_after.is_some_and(|n| st.step >= n);
            if stop || st.step >= st.next_checkpoint {
                let now = wall(&st);
                save(&mut st, now)?;
                while st.next_checkpoint <= st.step {
                    st.next_checkpoint += cfg.checkpoint_every;
                }
            }
            if stop {
                log(&format!(
                    "stopped at step {} with a checkpoint; continue with --resume {}",
                    st.step,
                    dir.display()
                ));
                return Ok(Outcome::Stopped(st.step));
            }
            let seed = train_seed.wrapping_add(st.episode);
            to_f32(env.reset(Some(seed)).map_err(|e| e.to_string())?, &mut obs);
            st.episode += 1;
            in_episode = true;
        }
        let learning = st.step >= cfg.start_steps;
        // The end of the random phase: the buffer holds exactly its rewards.
        if learning && st.arm.awaits_switch() && !st.buffer.is_empty() {
            st.arm.switch(st.buffer.stats())?;
        }
        let t_step = Instant::now();
        if learning {
            st.agent.act(&obs, true, &mut action);
        } else {
            for a in &mut action {
                *a = st.rng.random_range(-1.0f32..1.0);
            }
        }
        to_env_action(&action, &bounds, &mut env_action);
        let (reward, terminated, truncated) = match env.step(&env_action) {
            Ok(step) => {
                to_f32(step.observation, &mut next_obs);
                (step.reward as f32, step.terminated, step.truncated)
            }
            Err(e @ SimError::Unstable { .. }) => {
                log(&format!("step {}: {e}; the episode ends there", st.step));
                st.step += 1;
                in_episode = false;
                continue;
            }
            Err(e) => return Err(format!("step {}: {e}", st.step)),
        };
        let stored = match st.noise.as_mut() {
            Some(noise) => noise.apply(reward),
            None => reward,
        };
        st.buffer
            .push(&obs, &action, stored, &next_obs, terminated)
            .map_err(|e| format!("step {}: {e}", st.step))?;
        st.arm.observe(st.buffer.stats(), stored);
        if st.recent.len() == cfg.reward_std_window {
            st.recent.pop_front();
        }
        st.recent.push_back(stored);
        if learning {
            if st.arm.awaits_switch() {
                // --start-steps 0: the first reward is the whole random phase.
                st.arm.switch(st.buffer.stats())?;
            }
            st.buffer.sample(&mut batch).map_err(|e| e.to_string())?;
            rewards.copy_from_slice(&batch.rewards);
            st.arm
                .shape_batch(st.buffer.stats(), &mut rewards)
                .map_err(|e| format!("step {}: shaping: {e}", st.step))?;
            st.last_batch = Some(super::arm::mean_std(&rewards));
            let last = st
                .last_update
                .unwrap_or(crate::algo::UpdateStats { actor_loss: f32::NAN, ..Default::default() });
            let update = st.agent.update(&batch, &rewards, &last);
            st.arm.after_update(update.td_mean);
            st.last_update = Some(update);
            st.learn_steps += 1;
            st.learn_s += t_step.elapsed().as_secs_f64();
        }
        st.step += 1;
        let busy = t0.elapsed().as_secs_f64() - eval_total_s;
        eta.step(st.step, busy, learning, t_step.elapsed().as_secs_f64());
        std::mem::swap(&mut obs, &mut next_obs);
        if terminated || truncated {
            in_episode = false;
        }

        if st.step.is_multiple_of(cfg.eval_every) || st.step == cfg.steps {
            let secs = evaluation(&mut st, eval_env.as_mut(), &mut csv, &csv_path, wall)?;
            eta.evaluation(secs);
            eval_total_s += secs;
            if !opts.progress {
                log(&status(&st, &eta));
            }
        }
        if opts.progress && !opts.quiet && last_draw.elapsed().as_secs_f64() > 0.25 {
            last_draw = Instant::now();
            let frac = st.step as f64 / cfg.steps as f64;
            let filled = (frac * 24.0) as usize;
            eprint!(
                "\r\x1b[K[{}{}] {}",
                "#".repeat(filled),
                ".".repeat(24 - filled.min(24)),
                status(&st, &eta)
            );
            let _ = std::io::stderr().flush();
        }
    }

    let wall_s = wall(&st);
    save(&mut st, wall_s)?;
    let summary = Summary::of(&st, wall_s);
    write_atomic(&dir.join(files::SUMMARY), summary.to_toml()?.as_bytes())?;
    log(&format!(
        "done: {} steps, final eval {:.1} +- {:.1}, best {:.1}, {:.0} learning steps/s, {}",
        st.step,
        summary.final_eval_mean,
        summary.final_eval_std,
        summary.best_eval_mean,
        summary.learn_steps_per_s,
        fmt_duration(Some(wall_s))
    ));
    Ok(Outcome::Finished(Box::new(summary)))
}
