//! Adam (Kingma and Ba 2015) as PyTorch's `torch.optim.Adam` computes it (no weight decay, no
//! AMSGrad), on a flat parameter vector.
use serde::{Deserialize, Serialize};

/// Moments are flushed to zero below this (see [`Adam::step`]).
const TINY: f32 = 1e-30;

/// Adam's hyperparameters and moment estimates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Adam {
    /// Learning rate.
    pub lr: f32,
    /// Decay of the first moment (0.9).
    pub beta1: f32,
    /// Decay of the second moment (0.999).
    pub beta2: f32,
    /// Added to the denominator (1e-8).
    pub eps: f32,
    t: u64,
    m: Vec<f32>,
    v: Vec<f32>,
}

impl Adam {
    /// Adam for `n` parameters with learning rate `lr` and PyTorch's other defaults.
    pub fn new(n: usize, lr: f32) -> Self {
        Self { lr, beta1: 0.9, beta2: 0.999, eps: 1e-8, t: 0, m: vec![0.0; n], v: vec![0.0; n] }
    }

    /// Checks that this optimizer (a loaded one) has moments for `n` parameters.
    ///
    /// # Errors
    /// A message naming the lengths.
    pub fn check(&self, n: usize) -> Result<(), String> {
        if self.m.len() != n || self.v.len() != n {
            return Err(format!(
                "Adam moments of {} and {} parameters, not {n}",
                self.m.len(),
                self.v.len()
            ));
        }
        Ok(())
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.t
    }

    /// One update of `params` with the gradient `grad`.
    ///
    /// # Panics
    /// When the lengths differ from the optimizer's.
    pub fn step(&mut self, params: &mut [f32], grad: &[f32]) {
        assert_eq!(params.len(), self.m.len(), "adam: params have the wrong length");
        assert_eq!(grad.len(), self.m.len(), "adam: grad has the wrong length");
        self.t += 1;
        let t = self.t as i32;
        let bc1 = 1.0 - self.beta1.powi(t);
        let bc2_sqrt = (1.0 - self.beta2.powi(t)).sqrt();
        let step = self.lr / bc1;
        let (b1, b2, eps) = (self.beta1, self.beta2, self.eps);
        let inv_bc2_sqrt = 1.0 / bc2_sqrt;
        let n = params.len();
        let (m, v, grad) = (&mut self.m[..n], &mut self.v[..n], &grad[..n]);
        for i in 0..n {
            let g = grad[i];
            // Moments below 1e-30 are flushed to zero: left alone, those of parameters whose
            // gradient stays zero (dead ReLU units) decay into subnormal floats, where every
            // operation takes a slow microcode path. Their effect on the step is below 1e-22 lr.
            let mi = b1 * m[i] + (1.0 - b1) * g;
            let mi = if mi.abs() > TINY { mi } else { 0.0 };
            let vi = b2 * v[i] + (1.0 - b2) * g * g;
            let vi = if vi > TINY { vi } else { 0.0 };
            m[i] = mi;
            v[i] = vi;
            params[i] -= step * mi / (vi.sqrt() * inv_bc2_sqrt + eps);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Adam;

    #[test]
    fn first_step_moves_each_parameter_by_lr_against_the_gradient_sign() {
        // With bias correction, the first step is lr * g / (|g| + eps).
        let mut adam = Adam::new(3, 0.1);
        let mut p = vec![1.0, 1.0, 1.0];
        adam.step(&mut p, &[2.0, -0.5, 0.0]);
        assert!((p[0] - 0.9).abs() < 1e-6 && (p[1] - 1.1).abs() < 1e-6 && p[2] == 1.0);
    }

    #[test]
    fn minimises_a_quadratic() {
        let mut adam = Adam::new(2, 0.05);
        let mut p = vec![3.0f32, -2.0];
        for _ in 0..2000 {
            let g = [2.0 * (p[0] - 1.0), 2.0 * (p[1] + 0.5)];
            adam.step(&mut p, &g);
        }
        assert!((p[0] - 1.0).abs() < 1e-3 && (p[1] + 0.5).abs() < 1e-3, "{p:?}");
    }
}
