//! The noisy-reward model of docs/algorithm.md §9 (paper Eq. 8), seeded.
//!
//! ```text
//! r_noisy = r + sign * r * xi * beta,   xi ~ U[0, 1),  sign = +1 or -1 with probability 1/2
//! ```
//!
//! `beta` is `noise_frac_max` (0.01 in the paper). Apply it to training rewards before they are
//! stored; evaluation returns stay clean. Each call draws the sign, then `xi`, from a PCG-64
//! generator seeded at construction, so a run is reproducible (and a checkpoint resumes it).

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use rrs_core::Real;
use serde::{Deserialize, Serialize};

/// The reward-noise model: a relative perturbation of at most `beta * |r|`.
///
/// # Examples
/// ```
/// use rrs_std::RewardNoise;
///
/// let mut noise = RewardNoise::new(0.01, 7).unwrap();
/// let r = noise.apply(2.0f32);
/// assert!((r - 2.0).abs() <= 0.02);
/// let mut again = RewardNoise::new(0.01, 7).unwrap();
/// assert_eq!(again.apply(2.0f32), r); // same seed, same noise
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "Unchecked")]
pub struct RewardNoise {
    beta: f64,
    rng: Pcg64,
}

/// The noise as decoded, before `beta` is checked (a checkpoint may hold any bits).
#[derive(Deserialize)]
struct Unchecked {
    beta: f64,
    rng: Pcg64,
}

impl TryFrom<Unchecked> for RewardNoise {
    type Error = String;

    fn try_from(u: Unchecked) -> Result<Self, String> {
        check_beta(u.beta)?;
        Ok(Self { beta: u.beta, rng: u.rng })
    }
}

fn check_beta(beta: f64) -> Result<(), String> {
    if !(beta.is_finite() && beta >= 0.0) {
        return Err(format!("noise beta must be finite and >= 0, got {beta}"));
    }
    Ok(())
}

/// The paper's `noise_frac_max`.
pub const PAPER_BETA: f64 = 0.01;

impl RewardNoise {
    /// Noise of relative size at most `beta`, seeded by `seed`.
    ///
    /// # Errors
    /// A message when `beta` is negative or not finite.
    pub fn new(beta: f64, seed: u64) -> Result<Self, String> {
        check_beta(beta)?;
        Ok(Self { beta, rng: Pcg64::seed_from_u64(seed) })
    }

    /// `beta` (`noise_frac_max`).
    pub fn beta(&self) -> f64 {
        self.beta
    }

    /// The factor `sign * xi * beta` of the next reward: draws the sign, then `xi`.
    #[inline]
    pub fn next_factor(&mut self) -> f64 {
        let sign = if self.rng.random::<bool>() { 1.0 } else { -1.0 };
        let xi: f64 = self.rng.random();
        sign * xi * self.beta
    }

    /// `r + sign * r * xi * beta`, computed in `f64` and rounded once to `T` (saturating in
    /// fixed point). NaN and infinities pass through (the buffer refuses them).
    #[inline]
    pub fn apply<T: Real>(&mut self, r: T) -> T {
        let k = self.next_factor();
        let x = r.to_f64();
        if !x.is_finite() {
            return r;
        }
        T::from_f64(x + x * k)
    }
}
