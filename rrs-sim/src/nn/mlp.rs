//! A multilayer perceptron on `f32`: linear layers with ReLU between them and an identity or
//! tanh output, batched forward and backward passes through [`matmul`], and all parameters in
//! one flat vector (so that [`Adam`](super::Adam) and [`soft_update`] are
//! single loops).
//!
//! Layout of layer `l` (inputs `i`, outputs `o`) inside [`Mlp::params`]: the weights `W_l`,
//! `i x o` row-major, then the bias `b_l`, `o`. A batch is `batch x width` row-major, so a
//! forward pass is `H_l = act(H_{l-1} W_l + b_l)`, one GEMM per layer plus one pass that adds
//! the bias and applies the activation together.
use rand::RngExt;
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

use super::gemm::{Op, matmul};

/// The activation of the last layer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Output {
    /// No activation (critics, Gaussian heads).
    Identity,
    /// `tanh` (deterministic policies, actions in `[-1, 1]`).
    Tanh,
}

/// The network's shape and parameters. Activations live in a [`Cache`], so one network can be
/// evaluated on several batches at once (a critic on the replay actions and on the policy's).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Mlp {
    sizes: Vec<usize>,
    output: Output,
    /// Every parameter, layer after layer (weights, then bias).
    pub params: Vec<f32>,
}

/// Activations and back-propagated deltas of one batch: reusable, allocation-free once sized.
#[derive(Debug, Clone, Default)]
pub struct Cache {
    batch: usize,
    /// Output of each layer after its activation, `batch x width`.
    h: Vec<Vec<f32>>,
    /// Gradient of the loss with respect to each layer's pre-activation.
    d: Vec<Vec<f32>>,
}

impl Cache {
    /// Sizes the buffers for `mlp` at `batch` rows (allocates only when they change).
    pub fn prepare(&mut self, mlp: &Mlp, batch: usize) {
        let layers = mlp.layers();
        if self.batch == batch && self.h.len() == layers {
            let same = (0..layers).all(|l| self.h[l].len() == batch * mlp.sizes[l + 1]);
            if same {
                return;
            }
        }
        self.batch = batch;
        self.h = (0..layers).map(|l| vec![0.0; batch * mlp.sizes[l + 1]]).collect();
        self.d = self.h.clone();
    }

    /// The network output of the last forward pass, `batch x outputs`.
    pub fn output(&self) -> &[f32] {
        self.h.last().map_or(&[], Vec::as_slice)
    }
}

impl Mlp {
    /// A network with layer widths `sizes` (`[inputs, hidden..., outputs]`), initialised as
    /// PyTorch's `nn.Linear` does: weights and biases uniform in `+-1/sqrt(fan_in)`.
    ///
    /// # Panics
    /// With fewer than two sizes or a zero width.
    pub fn new(sizes: &[usize], output: Output, rng: &mut Pcg64) -> Self {
        assert!(sizes.len() >= 2 && sizes.iter().all(|&s| s > 0), "bad layer sizes {sizes:?}");
        let count = sizes.windows(2).map(|w| w[0] * w[1] + w[1]).sum();
        let mut params = Vec::with_capacity(count);
        for w in sizes.windows(2) {
            let bound = 1.0 / (w[0] as f32).sqrt();
            for _ in 0..w[0] * w[1] + w[1] {
                params.push(rng.random_range(-bound..bound));
            }
        }
        Self { sizes: sizes.to_vec(), output, params }
    }

    /// Checks that this network (a loaded one) has the layer widths `sizes` and the output
    /// `output`, and as many parameters as they need, so that its passes cannot index out of
    /// bounds.
    ///
    /// # Errors
    /// A message naming what differs.
    pub fn check(&self, sizes: &[usize], output: Output) -> Result<(), String> {
        if self.sizes != sizes || self.output != output {
            return Err(format!(
                "a network of layers {:?} ({:?}), not {sizes:?} ({output:?})",
                self.sizes, self.output
            ));
        }
        let count = sizes
            .windows(2)
            .try_fold(0usize, |n, w| w[0].checked_mul(w[1])?.checked_add(w[1])?.checked_add(n));
        if count != Some(self.params.len()) {
            return Err(format!(
                "a network of layers {sizes:?} with {} parameters, not {count:?}",
                self.params.len()
            ));
        }
        Ok(())
    }

    /// Layer widths, inputs first.
    pub fn sizes(&self) -> &[usize] {
        &self.sizes
    }

    /// Number of inputs.
    pub fn inputs(&self) -> usize {
        self.sizes[0]
    }

    /// Number of outputs.
    pub fn outputs(&self) -> usize {
        self.sizes[self.sizes.len() - 1]
    }

    /// Number of linear layers.
    pub fn layers(&self) -> usize {
        self.sizes.len() - 1
    }

    /// Multiply-adds of one forward pass per sample (the backward pass costs twice that, less
    /// the first layer's input gradient when it is not needed).
    pub fn macs_per_sample(&self) -> usize {
        self.sizes.windows(2).map(|w| w[0] * w[1]).sum()
    }

    /// Start of layer `l`'s weights and of its bias in [`Mlp::params`].
    fn offsets(&self, l: usize) -> (usize, usize) {
        let start: usize = self.sizes.windows(2).take(l).map(|w| w[0] * w[1] + w[1]).sum();
        (start, start + self.sizes[l] * self.sizes[l + 1])
    }

    /// Runs the network on `batch` rows of `x` (`batch x inputs`) and returns the outputs
    /// (`batch x outputs`), which stay in `cache` for [`Mlp::backward`].
    ///
    /// # Panics
    /// When `x` is not `batch x inputs`.
    pub fn forward<'c>(&self, cache: &'c mut Cache, x: &[f32], batch: usize) -> &'c [f32] {
        assert_eq!(x.len(), batch * self.inputs(), "forward: input has the wrong length");
        cache.prepare(self, batch);
        let layers = self.layers();
        for l in 0..layers {
            let (i, o) = (self.sizes[l], self.sizes[l + 1]);
            let (w0, b0) = self.offsets(l);
            let (w, b) = (&self.params[w0..b0], &self.params[b0..b0 + o]);
            let (done, rest) = cache.h.split_at_mut(l);
            let input = if l == 0 { x } else { &done[l - 1] };
            let y = &mut rest[0];
            matmul(y, input, Op::N, w, Op::N, batch, i, o, false);
            let last = l + 1 == layers;
            for row in y.chunks_exact_mut(o) {
                match (last, self.output) {
                    (false, _) => {
                        for (v, &bj) in row.iter_mut().zip(b) {
                            *v = (*v + bj).max(0.0);
                        }
                    }
                    (true, Output::Identity) => {
                        for (v, &bj) in row.iter_mut().zip(b) {
                            *v += bj;
                        }
                    }
                    (true, Output::Tanh) => {
                        for (v, &bj) in row.iter_mut().zip(b) {
                            *v = (*v + bj).tanh();
                        }
                    }
                }
            }
        }
        cache.output()
    }

    /// Back-propagates `dy`, the gradient of a loss with respect to the outputs of the last
    /// [`Mlp::forward`] on `x` with this `cache`. Writes (overwrites) the parameter gradient
    /// into `grad` when given, and the input gradient (`batch x inputs`) into `dx` when given.
    ///
    /// # Panics
    /// When a length does not match the forward pass.
    pub fn backward(
        &self,
        cache: &mut Cache,
        x: &[f32],
        dy: &[f32],
        mut grad: Option<&mut [f32]>,
        dx: Option<&mut [f32]>,
    ) {
        let batch = cache.batch;
        let layers = self.layers();
        assert_eq!(x.len(), batch * self.inputs(), "backward: input has the wrong length");
        assert_eq!(dy.len(), batch * self.outputs(), "backward: dy has the wrong length");
        if let Some(g) = grad.as_deref() {
            assert_eq!(g.len(), self.params.len(), "backward: grad has the wrong length");
        }
        {
            let last = &mut cache.d[layers - 1];
            match self.output {
                Output::Identity => last.copy_from_slice(dy),
                Output::Tanh => {
                    for ((d, &g), &y) in last.iter_mut().zip(dy).zip(&cache.h[layers - 1]) {
                        *d = g * (1.0 - y * y);
                    }
                }
            }
        }
        for l in (0..layers).rev() {
            let (i, o) = (self.sizes[l], self.sizes[l + 1]);
            let (w0, b0) = self.offsets(l);
            let input = if l == 0 { x } else { &cache.h[l - 1] };
            let (before, from_l) = cache.d.split_at_mut(l);
            let delta = &from_l[0];
            if let Some(g) = grad.as_deref_mut() {
                let (gw, gb) = g[w0..b0 + o].split_at_mut(b0 - w0);
                matmul(gw, input, Op::T, delta, Op::N, i, batch, o, false);
                gb.fill(0.0);
                for row in delta.chunks_exact(o) {
                    for (s, &v) in gb.iter_mut().zip(row) {
                        *s += v;
                    }
                }
            }
            let w = &self.params[w0..b0];
            if l > 0 {
                let prev = &mut before[l - 1];
                matmul(prev, delta, Op::N, w, Op::T, batch, o, i, false);
                // ReLU': a select, not a branch, so that the loop vectorizes.
                for (d, &h) in prev.iter_mut().zip(&cache.h[l - 1]) {
                    *d = if h > 0.0 { *d } else { 0.0 };
                }
            } else if let Some(dx) = dx {
                assert_eq!(dx.len(), batch * i, "backward: dx has the wrong length");
                matmul(dx, delta, Op::N, w, Op::T, batch, o, i, false);
                return;
            }
        }
    }
}

/// Polyak averaging of a target network: `target = tau * source + (1 - tau) * target`.
///
/// # Panics
/// When the lengths differ.
pub fn soft_update(target: &mut [f32], source: &[f32], tau: f32) {
    assert_eq!(target.len(), source.len(), "soft_update: lengths differ");
    for (t, &s) in target.iter_mut().zip(source) {
        *t += tau * (s - *t);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    /// Loss `sum(c * y)` for fixed random `c`, evaluated in f64 from the f32 output.
    fn loss(mlp: &Mlp, x: &[f32], c: &[f32], batch: usize) -> f64 {
        let mut cache = Cache::default();
        let y = mlp.forward(&mut cache, x, batch);
        y.iter().zip(c).map(|(&y, &c)| f64::from(y) * f64::from(c)).sum()
    }

    fn check(output: Output, sizes: &[usize], seed: u64) {
        let mut rng = Pcg64::seed_from_u64(seed);
        let mlp = Mlp::new(sizes, output, &mut rng);
        let batch = 5;
        let x: Vec<f32> = (0..batch * sizes[0]).map(|_| rng.random_range(-1.0..1.0)).collect();
        let c: Vec<f32> = (0..batch * mlp.outputs()).map(|_| rng.random_range(-1.0..1.0)).collect();
        let mut cache = Cache::default();
        mlp.forward(&mut cache, &x, batch);
        let mut grad = vec![0.0; mlp.params.len()];
        let mut dx = vec![0.0; x.len()];
        mlp.backward(&mut cache, &x, &c, Some(&mut grad), Some(&mut dx));

        let h = 1e-3f32;
        let close = |analytic: f32, numeric: f64, what: &str| {
            let err = (f64::from(analytic) - numeric).abs();
            assert!(
                err <= 1e-3 + 1e-2 * numeric.abs(),
                "{what}: analytic {analytic} vs finite difference {numeric}"
            );
        };
        for (p, &analytic) in grad.iter().enumerate() {
            let mut plus = mlp.clone();
            plus.params[p] += h;
            let mut minus = mlp.clone();
            minus.params[p] -= h;
            let numeric =
                (loss(&plus, &x, &c, batch) - loss(&minus, &x, &c, batch)) / (2.0 * f64::from(h));
            close(analytic, numeric, &format!("param {p}"));
        }
        for (j, &analytic) in dx.iter().enumerate() {
            let mut xp = x.clone();
            xp[j] += h;
            let mut xm = x.clone();
            xm[j] -= h;
            let numeric =
                (loss(&mlp, &xp, &c, batch) - loss(&mlp, &xm, &c, batch)) / (2.0 * f64::from(h));
            close(analytic, numeric, &format!("input {j}"));
        }
    }

    #[test]
    fn gradients_match_finite_differences() {
        check(Output::Identity, &[4, 8, 7, 1], 1);
        check(Output::Tanh, &[3, 6, 2], 2);
        check(Output::Identity, &[5, 9, 8, 4], 3);
    }

    #[test]
    fn gradient_of_a_batch_of_one_equals_its_share() {
        // Writes overwrite: a second backward pass gives the same gradient, not twice it.
        let mut rng = Pcg64::seed_from_u64(9);
        let mlp = Mlp::new(&[3, 4, 2], Output::Tanh, &mut rng);
        let x = [0.1, -0.2, 0.3];
        let mut cache = Cache::default();
        mlp.forward(&mut cache, &x, 1);
        let mut g1 = vec![0.0; mlp.params.len()];
        mlp.backward(&mut cache, &x, &[1.0, -1.0], Some(&mut g1), None);
        let mut g2 = vec![7.0; mlp.params.len()];
        mlp.backward(&mut cache, &x, &[1.0, -1.0], Some(&mut g2), None);
        assert_eq!(g1, g2);
    }

    #[test]
    fn soft_update_moves_a_fraction_tau() {
        let mut t = vec![1.0, 2.0];
        soft_update(&mut t, &[3.0, 2.0], 0.25);
        assert_eq!(t, vec![1.5, 2.0]);
    }
}
