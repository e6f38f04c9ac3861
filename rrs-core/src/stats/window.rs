use heapless::Deque;

use crate::error::Error;
use crate::num::Real;
use crate::stats::moments::Moments;
use crate::stats::{Statistics, Summary};

/// The statistics of exactly the last `N` rewards, in constant memory, amortized O(1) per push.
///
/// * Storage: a ring of the last `N` rewards and two monotonic deques of ring positions
///   (`heapless`), `N * (size_of::<T>() + 8)` bytes plus a few words.
/// * Minimum and maximum: fronts of the monotonic deques, exact.
/// * Mean and standard deviation: in fixed point exact sums with exact removal; in floats a
///   Welford accumulator with reverse updates, rebuilt from the ring by a two-pass sum every `N`
///   evictions so that rounding error cannot build up (O(N) every N pushes: O(1) amortized).
///
/// `N` must be at least 1 and fit in `u32`; this is checked at compile time.
///
/// # Examples
/// ```
/// use rrs_core::{Statistics, WindowStats};
///
/// let mut window = WindowStats::<f64, 3>::new();
/// for r in [10.0, 1.0, 2.0, 3.0] {
///     window.push(r).unwrap();
/// }
/// let s = window.summary().unwrap();
/// assert_eq!((s.count, s.min, s.max), (3, 1.0, 3.0));
/// assert!((s.mean - 2.0).abs() < 1e-12);
/// ```
#[derive(Clone, Debug)]
pub struct WindowStats<T: Real, const N: usize> {
    ring: [T; N],
    /// Position the next reward is written to (the oldest one once full).
    head: usize,
    len: usize,
    moments: T::Moments,
    evictions_since_rebuild: usize,
    /// Positions whose rewards decrease from front to back: the front is the maximum.
    max_queue: Deque<u32, N>,
    /// Positions whose rewards increase from front to back: the front is the minimum.
    min_queue: Deque<u32, N>,
}

impl<T: Real, const N: usize> WindowStats<T, N> {
    /// An empty window.
    pub const fn new() -> Self {
        const {
            assert!(N >= 1, "WindowStats needs N >= 1");
            assert!(N <= u32::MAX as usize, "WindowStats needs N <= u32::MAX");
        }
        Self {
            ring: [T::ZERO; N],
            head: 0,
            len: 0,
            moments: <T::Moments as Moments<T>>::EMPTY,
            evictions_since_rebuild: 0,
            max_queue: Deque::new(),
            min_queue: Deque::new(),
        }
    }

    /// The window's capacity `N`.
    pub const fn capacity(&self) -> usize {
        N
    }

    /// The rewards in the window, in no particular order.
    pub fn values(&self) -> &[T] {
        &self.ring[..self.len]
    }

    fn value_at(&self, pos: u32) -> T {
        self.ring[pos as usize]
    }
}

impl<T: Real, const N: usize> Default for WindowStats<T, N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Real, const N: usize> Statistics<T> for WindowStats<T, N> {
    fn push(&mut self, x: T) -> Result<(), Error> {
        if !x.is_finite() {
            return Err(Error::NonFinite);
        }
        let pos = self.head as u32;
        let evicted = if self.len == N {
            // Evict the oldest reward, which sits where the new one goes.
            self.max_queue.pop_front_if(|p| *p == pos);
            self.min_queue.pop_front_if(|p| *p == pos);
            self.evictions_since_rebuild += 1;
            Some(self.ring[self.head])
        } else {
            self.len += 1;
            None
        };
        self.ring[self.head] = x;
        self.head = if self.head + 1 == N { 0 } else { self.head + 1 };

        while self.max_queue.back().is_some_and(|&p| self.value_at(p) <= x) {
            self.max_queue.pop_back();
        }
        while self.min_queue.back().is_some_and(|&p| self.value_at(p) >= x) {
            self.min_queue.pop_back();
        }
        // Each queue holds distinct positions of the window, so it can never be full here.
        let _ = self.max_queue.push_back(pos);
        let _ = self.min_queue.push_back(pos);

        match evicted {
            Some(_) if <T::Moments as Moments<T>>::DRIFTS && self.evictions_since_rebuild >= N => {
                self.moments = <T::Moments as Moments<T>>::of_slice(&self.ring);
                self.evictions_since_rebuild = 0;
            }
            Some(old) => self.moments.replace(old, x),
            None => self.moments.push(x),
        }
        Ok(())
    }

    #[inline]
    fn count(&self) -> u64 {
        self.len as u64
    }

    fn summary(&self) -> Option<Summary<T>> {
        let max = self.value_at(*self.max_queue.front()?);
        let min = self.value_at(*self.min_queue.front()?);
        let (mean, std) = self.moments.mean_std();
        Some(Summary {
            count: self.count(),
            // Float rounding (reverse updates) may push the mean a hair outside the extremes.
            mean: mean.max(min).min(max),
            std,
            min,
            max,
        })
    }

    #[inline]
    fn std(&self) -> Option<T> {
        (self.len > 0).then(|| self.moments.std())
    }

    fn clear(&mut self) {
        *self = Self::new();
    }
}
