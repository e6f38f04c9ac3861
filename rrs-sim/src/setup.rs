//! Where the set-up (`bash scripts/setup`) put things, and the checks that it is the right one.
//!
//! The paths are recorded at build time from `build/made-by-scripts-setup/sim-env` (see
//! `build.rs`); `RRS_SIM_ASSETS` overrides the directory of the task models at run time.
use std::path::PathBuf;

use crate::SimError;

/// The MuJoCo version that mujoco-rs 7.0.0's bindings were made for, and that scripts/setup
/// installs.
pub const MUJOCO_VERSION: &str = "3.17.0";

/// The Gymnasium version whose v5 tasks (models and Python definitions) rrs-sim reproduces.
pub const GYMNASIUM_VERSION: &str = "1.4.0";

/// The Python interpreter of the venv that scripts/setup made (with Gymnasium and MuJoCo).
pub fn python() -> PathBuf {
    PathBuf::from(env!("RRS_SIM_SETUP_PYTHON"))
}

/// The directory of Gymnasium's task models (`gymnasium/envs/mujoco/assets` in the venv), or
/// the value of the environment variable `RRS_SIM_ASSETS` when set.
pub fn assets_dir() -> PathBuf {
    std::env::var_os("RRS_SIM_ASSETS")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("RRS_SIM_SETUP_ASSETS")))
}

/// Checks that the linked MuJoCo library and the recorded Gymnasium are the versions rrs-sim
/// was written for.
///
/// # Errors
/// [`SimError::Setup`], naming scripts/setup, when a version differs.
pub fn check_versions() -> Result<(), SimError> {
    let linked = mujoco_rs::mujoco_version();
    if linked != MUJOCO_VERSION {
        return Err(SimError::Setup(format!(
            "the linked MuJoCo library is version {linked}, rrs-sim needs {MUJOCO_VERSION}"
        )));
    }
    let gym = env!("RRS_SIM_SETUP_GYMNASIUM_VERSION");
    if gym != GYMNASIUM_VERSION {
        return Err(SimError::Setup(format!(
            "the set-up recorded Gymnasium {gym}, rrs-sim needs {GYMNASIUM_VERSION}"
        )));
    }
    Ok(())
}
