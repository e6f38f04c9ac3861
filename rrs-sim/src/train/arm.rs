//! What each shaping arm computes, and the state it carries through a run (part of a
//! checkpoint).
//!
//! Every arm maps the raw rewards of a sampled batch just before the critic update; the shaped
//! values enter the critic target and nothing else (docs/algorithm.md §8). Per arm:
//!
//! | arm | shaped reward | state |
//! |---|---|---|
//! | `none` | `r` | - |
//! | `center:buffer` | `r - mean_D` (buffer statistics now) | - |
//! | `rc:simple` | `r - rbar` | `rbar <- rbar + beta_c (r_t - rbar)` on each reward stored |
//! | `rc:value` | `r - rbar` | `rbar <- rbar + eta_v * mean_batch(delta)` after each update |
//! | `nrs` | `(r - mean_D) / scale_D` | - |
//! | `affine` | `a r + b` | `a`, `b` fixed at the end of the random phase |
//! | `rrs:V` | `f_alpha((r - mean_D) / scale_D)` | alpha (rule of `rrs:auto`) |
//! | `rrs:V:frozen` | as `rrs:V`, with `D`'s summary frozen at the end of the random phase | the frozen summary, alpha |
//!
//! Reward Centering (Naik, Wan, Tomar and Sutton 2024): the critic learns from `r - rbar`, with
//! `rbar` an estimate of the average reward. `rc:simple` is their simple estimator, a running
//! average with step size `beta_c` (`--rc-simple-step`) over the rewards as they are observed
//! (every environment step, the random phase included, so that the estimate has settled when
//! learning starts). `rc:value` is the value-based estimator they propose for off-policy
//! learning: `rbar <- rbar + eta * alpha_v * delta`, `delta = r - rbar + gamma V'(s') - Q(s, a)`
//! the TD error with the centered reward; with minibatches, the batch mean of `delta` (here the
//! first critic's, before its step), one update per gradient step. `--rc-value-step` is the
//! product `eta * alpha_v`. Both start at `rbar = 0`.
//!
//! `affine` and `rrs:V:frozen` attribute an effect of RRS: the end of the random phase (just
//! before the first learning step) is the switch point. There `affine` fixes `a`, `b` so that
//! `a r + b` over the rewards in the buffer has the mean and population standard deviation that
//! RRS(1) gives them with the buffer's statistics then (`a = std(RRS(1)) / std(r)`,
//! `b = mean(RRS(1)) - a mean(r)`): the same location and spread at the start, no curvature and
//! no moving statistics. The whole buffer rather than one batch, because the batches are drawn
//! from it and a single batch's std is noisy. `rrs:V:frozen` keeps RRS(V) but shapes (and steps
//! the alpha rule of `rrs:auto`) with the summary `D` had then: the curvature without the
//! moving statistics.
use rrs_std::rrs_core::{Error, Statistics, Summary};
use rrs_std::{BatchShaper, ReplayStats, Variant};
use serde::{Deserialize, Serialize};

/// A summary of the buffer's statistics kept fixed: a population that no longer changes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FrozenStats {
    /// Rewards in the buffer then.
    pub count: u64,
    /// Their mean.
    pub mean: f32,
    /// Their population standard deviation.
    pub std: f32,
    /// The smallest.
    pub min: f32,
    /// The largest.
    pub max: f32,
}

impl FrozenStats {
    /// The summary of `stats` now (`None` when empty).
    pub fn of<S: Statistics<f32>>(stats: &S) -> Option<Self> {
        stats.summary().map(|s| Self {
            count: s.count,
            mean: s.mean,
            std: s.std,
            min: s.min,
            max: s.max,
        })
    }
}

/// Frozen statistics ignore new rewards: that is what frozen means.
impl Statistics<f32> for FrozenStats {
    fn push(&mut self, _x: f32) -> Result<(), Error> {
        Ok(())
    }
    fn count(&self) -> u64 {
        self.count
    }
    fn summary(&self) -> Option<Summary<f32>> {
        let Self { count, mean, std, min, max } = *self;
        Some(Summary { count, mean, std, min, max })
    }
    fn std(&self) -> Option<f32> {
        Some(self.std)
    }
    fn clear(&mut self) {}
}

/// The state of the arms that have one beyond [`BatchShaper`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
enum Extra {
    /// `none`, `center:buffer`, `nrs`, `rrs:V`: the shaper alone.
    Plain,
    /// `rc:simple`: step size and estimate.
    RcSimple { step: f64, rbar: f64 },
    /// `rc:value`: step size (`eta * alpha_v`) and estimate.
    RcValue { step: f64, rbar: f64 },
    /// `affine`: `(a, b)` once fixed.
    Affine { coef: Option<(f32, f32)> },
    /// `rrs:V:frozen`: the summary once frozen.
    Frozen { stats: Option<FrozenStats> },
}

/// The shaping of a run: an rrs-std [`BatchShaper`] (the `Variant` of the arm; `None` for the
/// arms computed here) and the state of the arms that keep one (reward centering, affine,
/// frozen statistics).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Arm {
    shaper: BatchShaper<f32>,
    extra: Extra,
}

/// What [`Arm::new`] needs to know of an arm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ArmKind {
    /// Shaped by the variant alone.
    Plain,
    /// `rc:simple` with its step size.
    RcSimple(f64),
    /// `rc:value` with its step size.
    RcValue(f64),
    /// `affine`.
    Affine,
    /// `rrs:V:frozen`.
    Frozen,
}

impl Arm {
    /// An arm shaping with `variant` (rrs-std's part) and `kind` (this module's part).
    ///
    /// # Errors
    /// For an invalid variant or a step size outside `(0, 1]`.
    pub fn new(variant: Variant<f32>, kind: ArmKind) -> Result<Self, String> {
        let shaper = BatchShaper::new(variant).map_err(|e| e.to_string())?;
        let check = |name: &str, step: f64| {
            if step.is_finite() && step > 0.0 && step <= 1.0 {
                Ok(step)
            } else {
                Err(format!("{name} must be in (0, 1], not {step}"))
            }
        };
        let extra = match kind {
            ArmKind::Plain => Extra::Plain,
            ArmKind::RcSimple(s) => {
                Extra::RcSimple { step: check("--rc-simple-step", s)?, rbar: 0.0 }
            }
            ArmKind::RcValue(s) => Extra::RcValue { step: check("--rc-value-step", s)?, rbar: 0.0 },
            ArmKind::Affine => Extra::Affine { coef: None },
            ArmKind::Frozen => Extra::Frozen { stats: None },
        };
        Ok(Self { shaper, extra })
    }

    /// Checks a loaded arm against `fresh`, the arm its run starts with: the same variant and
    /// configuration, the same kind of extra state with the same step size (its estimates and
    /// frozen figures are the loaded run's own).
    ///
    /// # Errors
    /// A message naming what differs.
    pub fn check(&self, fresh: &Arm) -> Result<(), String> {
        let (a, b) = (&self.shaper, &fresh.shaper);
        if a.variant() != b.variant() || a.config() != b.config() {
            return Err(format!(
                "a shaping arm of {:?}, the run's is {:?}",
                a.variant(),
                b.variant()
            ));
        }
        let same = match (&self.extra, &fresh.extra) {
            (Extra::RcSimple { step: s, .. }, Extra::RcSimple { step: t, .. })
            | (Extra::RcValue { step: s, .. }, Extra::RcValue { step: t, .. }) => s == t,
            (x, y) => std::mem::discriminant(x) == std::mem::discriminant(y),
        };
        if !same {
            return Err(format!(
                "a shaping arm of state {:?}, the run's is {:?}",
                self.extra, fresh.extra
            ));
        }
        Ok(())
    }

    /// One environment step: `reward` was just stored into the buffer whose statistics are
    /// `stats`. Steps the alpha rule (on the frozen summary once there is one) and `rc:simple`'s
    /// estimate.
    pub fn observe(&mut self, stats: &ReplayStats<f32>, reward: f32) {
        match &mut self.extra {
            Extra::Frozen { stats: Some(frozen) } => self.shaper.step(frozen),
            Extra::RcSimple { step, rbar } => {
                *rbar += *step * (f64::from(reward) - *rbar);
                self.shaper.step(stats);
            }
            _ => self.shaper.step(stats),
        }
    }

    /// Whether the arm waits for [`Arm::switch`] (`affine`, `rrs:V:frozen` before the learning
    /// phase).
    pub fn awaits_switch(&self) -> bool {
        matches!(self.extra, Extra::Affine { coef: None } | Extra::Frozen { stats: None })
    }

    /// The end of the random phase: `affine` fixes `a`, `b`, `rrs:V:frozen` freezes the
    /// summary. Does nothing for the other arms, nor a second time.
    ///
    /// # Errors
    /// When the buffer is empty.
    pub fn switch(&mut self, stats: &ReplayStats<f32>) -> Result<(), String> {
        let empty = || "the end of the random phase with an empty buffer".to_string();
        match &mut self.extra {
            Extra::Frozen { stats: frozen @ None } => {
                *frozen = Some(FrozenStats::of(stats).ok_or_else(empty)?)
            }
            Extra::Affine { coef: coef @ None } => *coef = Some(affine_match(stats)?),
            _ => {}
        }
        Ok(())
    }

    /// Shapes a batch of raw rewards in place, with the buffer's statistics `stats` now.
    ///
    /// # Errors
    /// For a non-finite reward or empty statistics.
    pub fn shape_batch(&self, stats: &ReplayStats<f32>, rewards: &mut [f32]) -> Result<(), String> {
        if !rewards.iter().all(|r| r.is_finite()) {
            return Err(Error::NonFinite.to_string());
        }
        let center = |rewards: &mut [f32], rbar: f64| {
            let rbar = rbar as f32;
            rewards.iter_mut().for_each(|r| *r -= rbar);
        };
        match &self.extra {
            Extra::Plain => self.shaper.shape_batch(stats, rewards).map_err(|e| e.to_string()),
            Extra::RcSimple { rbar, .. } | Extra::RcValue { rbar, .. } => {
                center(rewards, *rbar);
                Ok(())
            }
            Extra::Affine { coef } => {
                if let Some((a, b)) = *coef {
                    rewards.iter_mut().for_each(|r| *r = a * *r + b);
                }
                Ok(())
            }
            Extra::Frozen { stats: Some(frozen) } => {
                self.shaper.shape_batch(frozen, rewards).map_err(|e| e.to_string())
            }
            Extra::Frozen { stats: None } => {
                self.shaper.shape_batch(stats, rewards).map_err(|e| e.to_string())
            }
        }
    }

    /// After a gradient step whose batch had the mean TD error `td_mean`: `rc:value`'s update.
    pub fn after_update(&mut self, td_mean: f32) {
        if let Extra::RcValue { step, rbar } = &mut self.extra {
            *rbar += *step * f64::from(td_mean);
        }
    }

    /// The current alpha (arms with RRS's activation).
    pub fn alpha(&self) -> Option<f32> {
        self.shaper.alpha()
    }

    /// The centering estimate `rbar` (`rc:simple`, `rc:value`).
    pub fn rbar(&self) -> Option<f64> {
        match self.extra {
            Extra::RcSimple { rbar, .. } | Extra::RcValue { rbar, .. } => Some(rbar),
            _ => None,
        }
    }

    /// `affine`'s `(a, b)`, once fixed.
    pub fn affine(&self) -> Option<(f32, f32)> {
        match self.extra {
            Extra::Affine { coef } => coef,
            _ => None,
        }
    }

    /// `rrs:V:frozen`'s summary, once frozen.
    pub fn frozen(&self) -> Option<FrozenStats> {
        match self.extra {
            Extra::Frozen { stats } => stats,
            _ => None,
        }
    }
}

/// `(a, b)` such that `a r + b` over the rewards of `stats` has the mean and population std of
/// their RRS(1) values with `stats`' summary (rrs-std's shaper, as training computes them).
/// Moments by two passes in `f64`. Rewards all equal: `a = 1`, `b` matches the mean.
///
/// # Errors
/// When `stats` is empty.
pub fn affine_match(stats: &ReplayStats<f32>) -> Result<(f32, f32), String> {
    let raw = stats.values();
    if raw.is_empty() {
        return Err("affine: the buffer is empty at the end of the random phase".into());
    }
    let mut shaped = raw.to_vec();
    BatchShaper::new(Variant::RrsFixed { alpha: 1.0 })
        .and_then(|s| s.shape_batch(stats, &mut shaped))
        .map_err(|e| format!("affine: {e}"))?;
    let (m0, s0) = mean_std(raw);
    let (m1, s1) = mean_std(&shaped);
    let a = if s0 > 0.0 { s1 / s0 } else { 1.0 };
    Ok((a as f32, (m1 - a * m0) as f32))
}

/// Mean and population standard deviation, two passes in `f64` (`(NaN, NaN)` when empty).
pub fn mean_std(xs: &[f32]) -> (f64, f64) {
    let n = xs.len() as f64;
    let mean = xs.iter().map(|&x| f64::from(x)).sum::<f64>() / n;
    let var = xs.iter().map(|&x| (f64::from(x) - mean).powi(2)).sum::<f64>() / n;
    (mean, var.sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stats_of(rewards: &[f32]) -> ReplayStats<f32> {
        let mut s = ReplayStats::new(100).unwrap();
        for &r in rewards {
            s.push(r).unwrap();
        }
        s
    }

    #[test]
    fn rc_simple_follows_its_running_average_by_hand() {
        // beta_c = 0.5 over the rewards 1, 2, 4, -1, from rbar = 0:
        // 0.5, 1.25, 2.625, 0.8125 (by hand: rbar + 0.5 (r - rbar)).
        let mut arm = Arm::new(Variant::None, ArmKind::RcSimple(0.5)).unwrap();
        let mut stats = ReplayStats::new(10).unwrap();
        let expected = [0.5, 1.25, 2.625, 0.8125];
        for (r, e) in [1.0f32, 2.0, 4.0, -1.0].into_iter().zip(expected) {
            stats.push(r).unwrap();
            arm.observe(&stats, r);
            assert_eq!(arm.rbar(), Some(e));
        }
        // Updates do not move it; the batch is centered by it.
        arm.after_update(100.0);
        let mut batch = [3.0f32, -2.0];
        arm.shape_batch(&stats, &mut batch).unwrap();
        assert_eq!(batch, [2.1875, -2.8125]);
        assert!(Arm::new(Variant::None, ArmKind::RcSimple(0.0)).is_err());
        assert!(Arm::new(Variant::None, ArmKind::RcValue(1.5)).is_err());
    }

    #[test]
    fn rc_value_follows_the_mean_td_error_by_hand() {
        // eta * alpha_v = 0.25, mean TD errors 2, -1, 0.5, from rbar = 0: 0.5, 0.25, 0.375.
        let mut arm = Arm::new(Variant::None, ArmKind::RcValue(0.25)).unwrap();
        let stats = stats_of(&[5.0, 7.0]);
        arm.observe(&stats, 7.0); // observed rewards do not move it
        assert_eq!(arm.rbar(), Some(0.0));
        for (td, e) in [(2.0f32, 0.5), (-1.0, 0.25), (0.5, 0.375)] {
            arm.after_update(td);
            assert_eq!(arm.rbar(), Some(e));
        }
        let mut batch = [1.0f32];
        arm.shape_batch(&stats, &mut batch).unwrap();
        assert_eq!(batch, [0.625]);
    }

    #[test]
    fn frozen_stats_ignore_later_rewards() {
        let mut stats = stats_of(&[1.0, 2.0, 3.0, 4.0]);
        let mut arm = Arm::new(Variant::RrsFixed { alpha: 1.0 }, ArmKind::Frozen).unwrap();
        assert!(arm.awaits_switch());
        arm.switch(&stats).unwrap();
        let frozen = arm.frozen().unwrap();
        assert_eq!((frozen.count, frozen.mean, frozen.min, frozen.max), (4, 2.5, 1.0, 4.0));
        assert!((frozen.std - 1.25f32.sqrt()).abs() < 1e-6);
        let mut before = [2.0f32, 3.5];
        arm.shape_batch(&stats, &mut before).unwrap();
        for r in [100.0, -50.0, 7.0] {
            stats.push(r).unwrap();
            arm.observe(&stats, r);
            arm.switch(&stats).unwrap(); // a second switch changes nothing
        }
        assert_eq!(arm.frozen(), Some(frozen));
        let mut after = [2.0f32, 3.5];
        arm.shape_batch(&stats, &mut after).unwrap();
        assert_eq!(before, after);
    }
}
