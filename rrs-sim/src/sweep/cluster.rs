//! What the cluster allows one submission: array sizes (`MaxArraySize`) and the number of jobs
//! (each array task counts as one) that a user may have queued or running (`MaxSubmitJobs` of
//! the user's association in `sacctmgr`, less the user's jobs in `squeue`; and `MaxJobCount`,
//! the most jobs the controller holds). Each is read where the cluster tells it, and a line
//! says so where it does not.
use std::process::Command;

/// Slurm's default `MaxArraySize`: array indices 0 to 1000.
pub const DEFAULT_MAX_ARRAY_SIZE: usize = 1001;

/// The value of `key` in the text of `scontrol show config` (`Key = value` lines).
pub fn config_value(config: &str, key: &str) -> Option<usize> {
    config.lines().find_map(|l| {
        let (k, value) = l.split_once('=')?;
        (k.trim() == key).then(|| value.trim().parse().ok())?
    })
}

/// `MaxArraySize` from the text of `scontrol show config`, if it is there.
pub fn parse_max_array_size(config: &str) -> Option<usize> {
    config_value(config, "MaxArraySize")
}

/// The smallest `MaxSubmitJobs` of the lines of `sacctmgr show assoc ... -P -n` (one per
/// association of the user; an empty line is an association without that limit).
pub fn parse_max_submit_jobs(text: &str) -> Option<usize> {
    text.lines().filter_map(|l| l.trim().split('|').next()?.trim().parse().ok()).min()
}

/// The output of a command that succeeded, or why not.
fn output(program: &str, args: &[&str]) -> Result<String, String> {
    match Command::new(program).args(args).output() {
        Ok(o) if o.status.success() => Ok(String::from_utf8_lossy(&o.stdout).into_owned()),
        Ok(o) => {
            let err = String::from_utf8_lossy(&o.stderr);
            let line = err.lines().rev().find(|l| !l.trim().is_empty()).unwrap_or("").trim();
            Err(format!("`{program} {}` {}: {line}", args.join(" "), o.status))
        }
        Err(e) => Err(format!("cannot run `{program}`: {e}")),
    }
}

/// `scontrol show config`, or why it did not answer.
pub fn show_config() -> Result<String, String> {
    output("scontrol", &["show", "config"])
}

/// The cluster's `MaxArraySize` (from `config`, the output of [`show_config`]), else Slurm's
/// default, with a line.
pub fn max_array_size(config: &Result<String, String>) -> usize {
    match config {
        Ok(c) => parse_max_array_size(c).unwrap_or(DEFAULT_MAX_ARRAY_SIZE),
        Err(e) => {
            eprintln!(
                "rrs-sim sweep: {e}; arrays of at most {DEFAULT_MAX_ARRAY_SIZE} tasks (Slurm's \
                 default MaxArraySize)"
            );
            DEFAULT_MAX_ARRAY_SIZE
        }
    }
}

/// The user that submits: `$USER`, else `id -un`.
fn user() -> Option<String> {
    std::env::var("USER")
        .ok()
        .filter(|u| !u.is_empty())
        .or_else(|| output("id", &["-un"]).ok().map(|u| u.trim().to_string()))
        .filter(|u| !u.is_empty())
}

/// A limit on how many jobs (array tasks) this submission may add, and why.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SubmitLimit {
    /// At most this many.
    pub jobs: usize,
    /// Where the number came from, for the output.
    pub why: String,
}

/// The cluster's limits on this submission (`config` as in [`max_array_size`]): the user's
/// `MaxSubmitJobs` less their jobs in the queue, and `MaxJobCount`. A line says when the
/// per-user limit cannot be read, and the sweep goes on without it.
pub fn submit_limits(config: &Result<String, String>) -> Vec<SubmitLimit> {
    let mut limits = Vec::new();
    if let Some(n) = config.as_ref().ok().and_then(|c| config_value(c, "MaxJobCount")) {
        limits.push(SubmitLimit { jobs: n, why: format!("the cluster's MaxJobCount {n}") });
    }
    let Some(user) = user() else {
        eprintln!("rrs-sim sweep: cannot tell the user ($USER), so not their MaxSubmitJobs");
        return limits;
    };
    let who = format!("user={user}");
    let assoc = output("sacctmgr", &["show", "assoc", &who, "format=MaxSubmitJobs", "-P", "-n"]);
    let max = match assoc {
        Ok(text) => match parse_max_submit_jobs(&text) {
            Some(n) => n,
            None => return limits,
        },
        Err(e) => {
            eprintln!(
                "rrs-sim sweep: the per-user submit limit (MaxSubmitJobs) is unknown: {e}; going \
                 on without it (the plan's `max-submit` sets one)"
            );
            return limits;
        }
    };
    // Every queued or running job of the user counts, array tasks one by one (`-r`).
    match output("squeue", &["-h", "-r", "-u", &user, "-o", "%i"]) {
        Ok(text) => {
            let queued = text.lines().filter(|l| !l.trim().is_empty()).count();
            limits.push(SubmitLimit {
                jobs: max.saturating_sub(queued),
                why: format!(
                    "MaxSubmitJobs {max} of user {user}, {queued} of them queued or running"
                ),
            });
        }
        Err(e) => {
            eprintln!("rrs-sim sweep: cannot count {user}'s jobs in the queue ({e}): taken as 0");
            limits.push(SubmitLimit {
                jobs: max,
                why: format!("MaxSubmitJobs {max} of user {user}"),
            });
        }
    }
    limits
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_from_the_config_and_sacctmgr() {
        let config = "Configuration data as of 2026-12-17T21:00:00\nMaxArraySize            = 3\nMaxJobCount = 10000\n";
        assert_eq!(parse_max_array_size(config), Some(3));
        assert_eq!(config_value(config, "MaxJobCount"), Some(10000));
        assert_eq!(parse_max_array_size("MaxJobCount = 10\n"), None);
        // One line per association; empty: no limit there.
        assert_eq!(parse_max_submit_jobs("\n500\n200\n"), Some(200));
        assert_eq!(parse_max_submit_jobs("\n\n"), None);
        assert_eq!(parse_max_submit_jobs(""), None);
    }
}
