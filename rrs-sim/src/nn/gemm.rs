//! The one place that calls the GEMM kernels: `C = A * B` on row-major `f32` slices.
//!
//! `gemm` 0.19 was kept over `matrixmultiply` 0.3 after timing both on the learner's shapes on
//! this machine (see the README, "GEMM kernels"). Its entry point is an `unsafe fn` taking raw
//! pointers and strides; [`matmul`] checks every length first, so the call reads and writes only
//! inside the given slices.
#![allow(unsafe_code)]

/// Whether an operand is used as stored or transposed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Op {
    /// As stored (row-major).
    N,
    /// Transposed: the slice holds the operand's transpose, row-major.
    T,
}

/// `c[m x n] = a[m x k] * b[k x n]` (or `c += ...` when `accumulate`), all row-major, where
/// `a` is stored as `m x k` (`Op::N`) or as its transpose `k x m` (`Op::T`), and likewise `b`
/// as `k x n` or `n x k`. Single-threaded.
///
/// # Panics
/// When a slice's length is not the product of its dimensions.
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn matmul(
    c: &mut [f32],
    a: &[f32],
    op_a: Op,
    b: &[f32],
    op_b: Op,
    m: usize,
    k: usize,
    n: usize,
    accumulate: bool,
) {
    assert_eq!(c.len(), m * n, "matmul: c has the wrong length");
    assert_eq!(a.len(), m * k, "matmul: a has the wrong length");
    assert_eq!(b.len(), k * n, "matmul: b has the wrong length");
    if m == 0 || n == 0 {
        return;
    }
    if k == 0 {
        if !accumulate {
            c.fill(0.0);
        }
        return;
    }
    // (row stride, column stride) of each operand, in elements.
    let (a_rs, a_cs) = match op_a {
        Op::N => (k as isize, 1),
        Op::T => (1, m as isize),
    };
    let (b_rs, b_cs) = match op_b {
        Op::N => (n as isize, 1),
        Op::T => (1, k as isize),
    };
    // SAFETY: the lengths were checked above, so for every i < m, j < n, l < k the strided
    // addresses a[i*a_rs + l*a_cs], b[l*b_rs + j*b_cs] and c[i*n + j] lie inside the slices;
    // `c` is an exclusive borrow, so it does not alias `a` or `b`. Parallelism::None: no threads.
    unsafe {
        gemm::gemm(
            m,
            n,
            k,
            c.as_mut_ptr(),
            1,
            n as isize,
            accumulate,
            a.as_ptr(),
            a_cs,
            a_rs,
            b.as_ptr(),
            b_cs,
            b_rs,
            1.0f32,
            1.0f32,
            false,
            false,
            false,
            gemm::Parallelism::None,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn naive(a: &[f32], op_a: Op, b: &[f32], op_b: Op, m: usize, k: usize, n: usize) -> Vec<f32> {
        let at = |i: usize, l: usize| match op_a {
            Op::N => a[i * k + l],
            Op::T => a[l * m + i],
        };
        let bt = |l: usize, j: usize| match op_b {
            Op::N => b[l * n + j],
            Op::T => b[j * k + l],
        };
        let mut c = vec![0.0; m * n];
        for i in 0..m {
            for j in 0..n {
                c[i * n + j] = (0..k).map(|l| at(i, l) * bt(l, j)).sum();
            }
        }
        c
    }

    #[test]
    fn matches_a_naive_product_for_every_transposition() {
        let (m, k, n) = (7, 5, 3);
        let a: Vec<f32> = (0..m * k).map(|i| (i as f32 * 0.37).sin()).collect();
        let b: Vec<f32> = (0..k * n).map(|i| (i as f32 * 0.71).cos()).collect();
        for op_a in [Op::N, Op::T] {
            for op_b in [Op::N, Op::T] {
                let want = naive(&a, op_a, &b, op_b, m, k, n);
                let mut c = vec![1.0; m * n];
                matmul(&mut c, &a, op_a, &b, op_b, m, k, n, false);
                for (x, y) in c.iter().zip(&want) {
                    assert!((x - y).abs() < 1e-5, "{op_a:?} {op_b:?}: {x} vs {y}");
                }
                matmul(&mut c, &a, op_a, &b, op_b, m, k, n, true);
                for (x, y) in c.iter().zip(&want) {
                    assert!((x - 2.0 * y).abs() < 1e-5, "accumulate {op_a:?} {op_b:?}");
                }
            }
        }
    }

    #[test]
    #[should_panic(expected = "wrong length")]
    fn rejects_a_short_slice() {
        let mut c = vec![0.0; 4];
        matmul(&mut c, &[0.0; 3], Op::N, &[0.0; 4], Op::N, 2, 2, 2, false);
    }
}
