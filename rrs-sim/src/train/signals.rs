//! How `train` reads signals: every request to stop is one clean stop (finish the episode,
//! checkpoint, exit 130), except a second Ctrl-C, which quits at once.
//!
//! At a Slurm time limit, `scancel` or a preemption, every process of the job gets SIGTERM: the
//! training process directly and, again, from the array task that started it. Both must mean
//! the one clean stop; so SIGTERM (and SIGHUP, SIGUSR1) never escalates. Only SIGINT, what a
//! person's Ctrl-C sends, does: the second one exits at once without a checkpoint.
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM, SIGUSR1};

/// What a signal asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Action {
    /// Stop at the end of the episode, with a checkpoint (a line says so).
    Stop,
    /// Already stopping: nothing more.
    Ignore,
    /// Exit now, without a checkpoint.
    QuitNow,
}

/// What `signal` asks for when a stop has (`stopping`) or has not been asked for already.
pub fn action(signal: i32, stopping: bool) -> Action {
    match (stopping, signal) {
        (false, _) => Action::Stop,
        (true, SIGINT) => Action::QuitNow,
        (true, _) => Action::Ignore,
    }
}

/// The signals that ask `train` to stop.
pub const STOP_SIGNALS: [i32; 4] = [SIGINT, SIGTERM, SIGHUP, SIGUSR1];

/// Sets `flag` at the first of the [`STOP_SIGNALS`] (a thread reads them); a second SIGINT
/// exits with status 130.
///
/// # Errors
/// When the handlers cannot be installed.
pub fn install(flag: Arc<AtomicBool>) -> Result<(), String> {
    let mut signals =
        signal_hook::iterator::Signals::new(STOP_SIGNALS).map_err(|e| e.to_string())?;
    std::thread::spawn(move || {
        for signal in signals.forever() {
            match action(signal, flag.load(Ordering::SeqCst)) {
                Action::Stop => {
                    flag.store(true, Ordering::SeqCst);
                    let again = if signal == SIGINT { " (Ctrl-C again to quit now)" } else { "" };
                    eprintln!(
                        "\nrrs-sim: signal {signal}: stopping at the end of this episode{again}"
                    );
                }
                Action::Ignore => {
                    eprintln!("rrs-sim: signal {signal}: already stopping");
                }
                Action::QuitNow => std::process::exit(130),
            }
        }
    });
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_a_second_ctrl_c_quits() {
        for s in STOP_SIGNALS {
            assert_eq!(action(s, false), Action::Stop);
        }
        assert_eq!(action(SIGINT, true), Action::QuitNow);
        for s in [SIGTERM, SIGHUP, SIGUSR1] {
            assert_eq!(action(s, true), Action::Ignore, "signal {s}");
        }
    }
}
