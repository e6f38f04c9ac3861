//! Independent references for the long-stream tests: exact integer statistics of values on a
//! grid of `2^-GRID` and an `f64` shaper written from the algorithm's description
//! (docs/algorithm.md §2-§7), sharing no code with the rrs-core library (the seeded draws are
//! its tests' own).
#![allow(dead_code)]

use std::collections::VecDeque;

// The seeded inputs come from rrs-core's tests (test code, no part of the library).
#[path = "../../../rrs-core/tests/common/draws.rs"]
mod draws;
pub use draws::Draws;

/// Exact count, sum and sum of squares of integers `k` (values `k 2^-grid`).
#[derive(Clone, Copy, Debug, Default)]
pub struct GridSums {
    pub n: u64,
    sum: i128,
    sum_sq: i128,
}

impl GridSums {
    pub fn push(&mut self, k: i64) {
        self.n += 1;
        self.sum += i128::from(k);
        self.sum_sq += i128::from(k) * i128::from(k);
    }

    pub fn pop(&mut self, k: i64) {
        self.n -= 1;
        self.sum -= i128::from(k);
        self.sum_sq -= i128::from(k) * i128::from(k);
    }

    /// The mean, `S / (n 2^grid)`, rounded to `f64` (two roundings).
    pub fn mean(&self, grid: i32) -> f64 {
        self.sum as f64 / self.n as f64 * 2f64.powi(-grid)
    }

    /// The population standard deviation, `sqrt(n Q - S^2) / (n 2^grid)`, from the exact
    /// integer `n Q - S^2` (a few roundings of `f64`).
    pub fn std(&self, grid: i32) -> f64 {
        let n = i128::from(self.n);
        let num = n * self.sum_sq - self.sum * self.sum;
        (num as f64).sqrt() / self.n as f64 * 2f64.powi(-grid)
    }
}

/// `g(u) = sigmoid(u) softplus(u)` in `f64`, in the stable form.
pub fn g(u: f64) -> f64 {
    let e = (-u.abs()).exp();
    let softplus = u.max(0.0) + e.ln_1p();
    let sigmoid = if u >= 0.0 { 1.0 / (1.0 + e) } else { e / (1.0 + e) };
    sigmoid * softplus
}

/// The reference shaper: statistics of every reward or of the last `window` ones, exact; scale
/// `max_D` (or `max(|min_D|, |max_D|)` when `max_D <= 0`), floored at `eps`; the adaptive
/// rule `alpha = min + (max - min) sigmoid(mean of 1 / std_D over its window)`, skipping steps
/// with `std_D = 0`; observe `r_t`, then shape it.
pub struct ReferenceShaper {
    grid: i32,
    window: Option<usize>,
    values: VecDeque<i64>,
    sums: GridSums,
    max_all: i64,
    min_all: i64,
    eps: f64,
    alpha: f64,
    alpha_min: f64,
    alpha_max: f64,
    alpha_window: u32,
    xi: f64,
    steps: u32,
}

impl ReferenceShaper {
    pub fn new(
        grid: i32,
        window: Option<usize>,
        eps: f64,
        alpha_window: u32,
        min: f64,
        max: f64,
    ) -> Self {
        Self {
            grid,
            window,
            values: VecDeque::new(),
            sums: GridSums::default(),
            max_all: i64::MIN,
            min_all: i64::MAX,
            eps,
            alpha: max,
            alpha_min: min,
            alpha_max: max,
            alpha_window,
            xi: 0.0,
            steps: 0,
        }
    }

    pub fn alpha(&self) -> f64 {
        self.alpha
    }

    /// One step on the reward `k 2^-grid`: the shaped reward.
    pub fn step(&mut self, k: i64) -> f64 {
        if let Some(w) = self.window {
            if self.values.len() == w {
                let old = self.values.pop_front().unwrap();
                self.sums.pop(old);
            }
            self.values.push_back(k);
        } else {
            self.max_all = self.max_all.max(k);
            self.min_all = self.min_all.min(k);
        }
        self.sums.push(k);
        let (min, max) = match self.window {
            Some(_) => (*self.values.iter().min().unwrap(), *self.values.iter().max().unwrap()),
            None => (self.min_all, self.max_all),
        };
        let unit = 2f64.powi(-self.grid);
        let (min, max) = (min as f64 * unit, max as f64 * unit);
        let (mean, std) = (self.sums.mean(self.grid), self.sums.std(self.grid));
        if std > 0.0 {
            self.xi += 1.0 / std;
        }
        self.steps += 1;
        if self.steps == self.alpha_window {
            let mean_inv = self.xi / f64::from(self.alpha_window);
            self.alpha =
                self.alpha_min + (self.alpha_max - self.alpha_min) / (1.0 + (-mean_inv).exp());
            self.xi = 0.0;
            self.steps = 0;
        }
        let scale = if max > 0.0 { max } else { min.abs().max(max.abs()) }.max(self.eps);
        let x = (k as f64 * unit - mean) / scale;
        g(self.alpha * x) / self.alpha
    }
}
