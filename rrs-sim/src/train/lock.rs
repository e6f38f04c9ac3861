//! The lock of a run's folder: one writer at a time.
//!
//! The writer (`rrs-sim train`, or the sweep's attempt that starts it) creates `DIR/run.lock`
//! with `O_EXCL`, holding who it is: host, boot, process id and start time, and the Slurm job
//! when there is one. A second writer finds the file and refuses, naming the holder, unless the
//! holder is gone: a lock is stale when its host is this host and the machine has rebooted
//! since, or its process has exited (or the process id now belongs to a later process), or when
//! it was taken by an earlier attempt of the very Slurm job that is now running (requeued after
//! a node failure: a job runs in one place at a time). A lock of another host that is not of
//! this job cannot be checked from here; the message says which file to delete once that
//! process is known to be gone.
//!
//! A process that starts the writer on its behalf (the sweep's attempt starting `train`) passes
//! its lock's text in [`INHERIT_ENV`]; the child then works under that lock and leaves it.
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// The lock's file, inside the run's folder.
pub const LOCK: &str = "run.lock";

/// The environment variable by which a lock is handed to a child process: the lock's text.
pub const INHERIT_ENV: &str = "RRS_SIM_RUN_LOCK";

/// Who holds a lock.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Holder {
    /// Host name.
    pub host: String,
    /// `/proc/sys/kernel/random/boot_id` of that host when it was taken.
    pub boot: String,
    /// Process id.
    pub pid: u32,
    /// The process's start time (field 22 of `/proc/PID/stat`, clock ticks since boot).
    pub start: u64,
    /// `SLURM_JOB_ID` of the process, when it ran in a Slurm job.
    pub slurm_job: Option<String>,
}

fn read_trim(path: &str) -> String {
    std::fs::read_to_string(path).map(|s| s.trim().to_string()).unwrap_or_default()
}

/// The start time of process `pid` (clock ticks since boot), if it exists.
fn start_time(pid: u32) -> Option<u64> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // The command name (field 2) is in parentheses and may hold spaces: count after its end.
    let rest = &stat[stat.rfind(')')? + 1..];
    rest.split_whitespace().nth(19)?.parse().ok()
}

/// This machine's host name.
pub fn host_name() -> String {
    read_trim("/proc/sys/kernel/hostname")
}

impl Holder {
    /// This process.
    pub fn me() -> Self {
        let pid = std::process::id();
        Self {
            host: host_name(),
            boot: read_trim("/proc/sys/kernel/random/boot_id"),
            pid,
            start: start_time(pid).unwrap_or(0),
            slurm_job: std::env::var("SLURM_JOB_ID").ok().filter(|s| !s.is_empty()),
        }
    }

    /// The lock file's text.
    pub fn to_text(&self) -> String {
        format!(
            "host={}\nboot={}\npid={}\nstart={}\nslurm_job={}\n",
            self.host,
            self.boot,
            self.pid,
            self.start,
            self.slurm_job.as_deref().unwrap_or("")
        )
    }

    /// Reads a lock file's text; `None` when it is not one.
    pub fn parse(text: &str) -> Option<Self> {
        let get = |key: &str| {
            text.lines().find_map(|l| l.strip_prefix(key)?.strip_prefix('=')).map(str::to_string)
        };
        Some(Self {
            host: get("host")?,
            boot: get("boot")?,
            pid: get("pid")?.parse().ok()?,
            start: get("start")?.parse().ok()?,
            slurm_job: get("slurm_job").filter(|s| !s.is_empty()),
        })
    }

    /// Why the lock of this holder is stale, seen from `me`; `None` when it may be live.
    pub fn stale_because(&self, me: &Holder) -> Option<String> {
        if self.slurm_job.is_some() && self.slurm_job == me.slurm_job && *self != *me {
            return Some(format!(
                "it was taken by an earlier attempt of this Slurm job ({})",
                me.slurm_job.as_deref().unwrap_or("")
            ));
        }
        if self.host != me.host {
            return None;
        }
        if self.boot != me.boot {
            return Some(format!("{} has rebooted since", self.host));
        }
        match start_time(self.pid) {
            None => Some(format!("process {} has exited", self.pid)),
            Some(t) if t != self.start => {
                Some(format!("process {} has exited (its id is another process's now)", self.pid))
            }
            Some(_) => None,
        }
    }

    /// "pid P on host H (Slurm job J)".
    pub fn describe(&self) -> String {
        let job = self.slurm_job.as_ref().map_or(String::new(), |j| format!(" (Slurm job {j})"));
        format!("process {} on host {}{job}", self.pid, self.host)
    }
}

/// What a run folder's lock says now.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum LockState {
    /// No lock.
    Free,
    /// Held by a process that may be alive.
    Live(Holder),
    /// Left by a process that is gone; the text says why it is known to be gone.
    Stale(Holder, String),
}

/// Reads the lock of the run folder `dir`, judged from this process.
pub fn state(dir: &Path) -> LockState {
    state_of(&dir.join(LOCK))
}

/// Reads the lock file `path`, judged from this process.
pub fn state_of(path: &Path) -> LockState {
    let Ok(text) = std::fs::read_to_string(path) else { return LockState::Free };
    match Holder::parse(&text) {
        None => LockState::Stale(
            Holder { host: String::new(), boot: String::new(), pid: 0, start: 0, slurm_job: None },
            "it is not a lock file".into(),
        ),
        Some(h) => match h.stale_because(&Holder::me()) {
            Some(why) => LockState::Stale(h, why),
            None => LockState::Live(h),
        },
    }
}

/// A held lock; dropping it removes the file (if it is still this lock's).
#[derive(Debug)]
pub struct RunLock {
    path: PathBuf,
    text: String,
    owned: bool,
}

impl RunLock {
    /// Takes the lock of the run folder `dir` (which must exist), replacing a stale one (a line
    /// on stderr says so); or, when [`INHERIT_ENV`] holds the text of the lock that is there,
    /// works under it.
    ///
    /// # Errors
    /// When another writer holds it, naming it and the file; or the file cannot be written.
    pub fn acquire(dir: &Path) -> Result<Self, String> {
        Self::acquire_file(dir, LOCK)
    }

    /// [`Self::acquire`] with the lock file `dir/name` (a sweep folder's lock, for example).
    ///
    /// # Errors
    /// As [`Self::acquire`].
    pub fn acquire_file(dir: &Path, name: &str) -> Result<Self, String> {
        let path = dir.join(name);
        if let Ok(inherited) = std::env::var(INHERIT_ENV)
            && std::fs::read_to_string(&path).is_ok_and(|t| t == inherited)
        {
            return Ok(Self { path, text: inherited, owned: false });
        }
        let text = Holder::me().to_text();
        for _ in 0..3 {
            match std::fs::OpenOptions::new().write(true).create_new(true).open(&path) {
                Ok(mut f) => {
                    f.write_all(text.as_bytes())
                        .and_then(|()| f.sync_all())
                        .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
                    return Ok(Self { path, text, owned: true });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => match state_of(&path) {
                    LockState::Free => {}
                    LockState::Live(h) => {
                        return Err(format!(
                            "{} is being written by {} (lock {}): a second writer would \
                             corrupt it. If that process is gone (its machine crashed), delete \
                             the lock",
                            dir.display(),
                            h.describe(),
                            path.display(),
                        ));
                    }
                    LockState::Stale(h, why) => {
                        eprintln!(
                            "rrs-sim: removing the stale lock {} of {} ({why})",
                            path.display(),
                            h.describe()
                        );
                        let _ = std::fs::remove_file(&path);
                    }
                },
                Err(e) => return Err(format!("cannot create {}: {e}", path.display())),
            }
        }
        Err(format!("cannot take the lock {}: it keeps coming back", path.display()))
    }

    /// The lock's text, for [`INHERIT_ENV`].
    pub fn text(&self) -> &str {
        &self.text
    }
}

impl Drop for RunLock {
    fn drop(&mut self) {
        if self.owned && std::fs::read_to_string(&self.path).is_ok_and(|t| t == self.text) {
            let _ = std::fs::remove_file(&self.path);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("rrs-lock-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn a_second_writer_is_refused_and_the_lock_goes_with_the_first() {
        let d = tmp("second");
        let first = RunLock::acquire(&d).unwrap();
        let text = std::fs::read_to_string(d.join(LOCK)).unwrap();
        assert_eq!(Holder::parse(&text), Some(Holder::me()));
        // This process is alive, so its lock is live, also to itself as a second writer.
        let err = RunLock::acquire(&d).unwrap_err();
        assert!(err.contains("being written by") && err.contains(LOCK), "{err}");
        drop(first);
        assert!(!d.join(LOCK).exists());
        assert_eq!(state(&d), LockState::Free);
    }

    #[test]
    fn the_lock_of_an_exited_process_is_stale_and_replaced() {
        let d = tmp("stale");
        let mut child = std::process::Command::new("true").spawn().unwrap();
        let pid = child.id();
        child.wait().unwrap();
        let dead = Holder { pid, start: 1, slurm_job: None, ..Holder::me() };
        std::fs::write(d.join(LOCK), dead.to_text()).unwrap();
        assert!(matches!(state(&d), LockState::Stale(h, _) if h == dead));
        let lock = RunLock::acquire(&d).unwrap();
        assert_eq!(std::fs::read_to_string(d.join(LOCK)).unwrap(), lock.text());
    }

    #[test]
    fn staleness_by_reboot_job_and_host() {
        let outside = Holder { slurm_job: None, ..Holder::me() };
        let rebooted = Holder { boot: "another-boot".into(), ..outside.clone() };
        assert!(rebooted.stale_because(&outside).unwrap().contains("rebooted"));
        let me = Holder { slurm_job: Some("77".into()), ..Holder::me() };
        // The same Slurm job on another node: an earlier attempt of this job, so gone.
        let earlier = Holder { host: "node7".into(), pid: 1, ..me.clone() };
        assert!(earlier.stale_because(&me).unwrap().contains("earlier attempt"));
        // Another host and another job: cannot be checked, so live.
        let other = Holder { slurm_job: Some("78".into()), ..earlier };
        assert_eq!(other.stale_because(&me), None);
        // Itself: live.
        assert_eq!(me.stale_because(&me), None);
    }
}
