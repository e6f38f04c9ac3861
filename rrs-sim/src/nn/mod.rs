//! Hand-written networks: an MLP with batched forward and backward passes on the `gemm` crate's
//! kernels, Adam, and soft target updates. No allocation per step: activations live in a
//! reusable [`Cache`], gradients in caller-owned vectors.
pub mod adam;
pub mod gemm;
pub mod mlp;

pub use adam::Adam;
pub use gemm::{Op, matmul};
pub use mlp::{Cache, Mlp, Output, soft_update};
