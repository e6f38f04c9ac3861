use heapless::HistoryBuf;

use crate::error::Error;
use crate::num::Real;
use crate::stats::moments::Moments;
use crate::stats::{Statistics, Summary};

/// The statistics of exactly the last `N` rewards, in constant memory, amortized O(1) per push.
///
/// * Storage: the last `N` rewards in a `heapless::HistoryBuf` (a ring that overwrites its
///   oldest entry) and, for the extremes, two arrays of `N` suffix extremes:
///   `3 * N * size_of::<T>()` bytes plus a few words, all inline (no heap).
/// * Minimum and maximum: exact, by the block scheme of van Herk and Gil & Werman. The ring is
///   filled in laps of `N`; at the end of each lap the maxima and minima of every suffix
///   `ring[i..N]` are recomputed (one backward pass). The window is then the part of the last
///   lap not yet overwritten, `ring[head..N]`, whose extremes are the stored suffix extremes at
///   `head`, and the current lap `ring[..head]`, whose extremes are kept as two running
///   values. A push is a store, a comparison per extreme and a counter: no data-dependent
///   branch (a monotonic deque pops a data-dependent number of entries per push, and the
///   branch mispredictions that follow cost more here than the whole rest of the statistics).
/// * Mean and standard deviation: in fixed point exact sums with exact removal. In floats the
///   same block scheme: at the end of each lap the moments (mean and sum of squared
///   deviations) of every suffix `ring[i..N]` are computed in one backward pass, and the
///   window's are those at `head` merged by Chan et al.'s formula with the current lap's. A
///   float window never removes a reward from an accumulator (a removal cancels
///   catastrophically once a large reward leaves: a reverse Welford update reported a standard
///   deviation of 0 for the `U(0, 1)` rewards left after a reward of `10^6`), so its statistics
///   are those of its current contents, to a few units in the last place of their magnitude,
///   whatever left before. Storage `5 * N * size_of::<T>()` bytes for floats.
/// * Cost: O(1) per push plus O(N) at the end of each lap of `N` pushes: O(1) amortized.
///
/// When equal extremes differ only in the sign of a zero (`-0.0` and `0.0`), which of the two
/// is reported is unspecified.
///
/// `N` must be at least 1 and below `2^32`; this is checked at compile time.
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
    ring: HistoryBuf<T, N>,
    /// `suffix_max[i]`: the largest of `ring[i..N]` at the end of the last lap (`T::MIN` before
    /// the first lap ends, which leaves every maximum unchanged).
    suffix_max: [T; N],
    /// `suffix_min[i]`: the smallest of `ring[i..N]` at the end of the last lap (`T::MAX` before).
    suffix_min: [T; N],
    /// The largest reward of the current lap, `ring[..head]` (`T::MIN` when the lap is empty).
    lap_max: T,
    /// The smallest reward of the current lap (`T::MAX` when the lap is empty).
    lap_min: T,
    /// Floats: `suffix[i]` holds the moments of `ring[i..N]` at the end of the last lap;
    /// fixed point: nothing (zero-sized).
    suffix: [<T::Moments as Moments<T>>::Suffix; N],
    /// Floats: the current lap's moments; fixed point: the whole window's (exact removal).
    moments: T::Moments,
}

impl<T: Real, const N: usize> WindowStats<T, N> {
    /// An empty window.
    pub const fn new() -> Self {
        const {
            assert!(N >= 1, "WindowStats needs N >= 1");
            // The I16F16 sums count to 2^32 - 1 (and no window that large fits in memory).
            assert!(N as u64 <= u32::MAX as u64, "WindowStats needs N < 2^32");
        }
        Self {
            ring: HistoryBuf::new(),
            suffix_max: [T::MIN; N],
            suffix_min: [T::MAX; N],
            lap_max: T::MIN,
            lap_min: T::MAX,
            suffix: [<T::Moments as Moments<T>>::NO_SUFFIX; N],
            moments: <T::Moments as Moments<T>>::EMPTY,
        }
    }

    /// The window's capacity `N`.
    pub const fn capacity(&self) -> usize {
        N
    }

    /// The rewards in the window, in no particular order.
    pub fn values(&self) -> &[T] {
        self.ring.as_slice()
    }

    /// The ring position the next reward goes to: the oldest reward's once full, and the start
    /// of the part of the last lap still in the window.
    #[inline]
    fn head(&self) -> usize {
        match self.ring.recent_index() {
            Some(i) if i + 1 < N => i + 1,
            _ => 0,
        }
    }

    /// The end of a lap: the suffix extremes of the whole ring, and an empty current lap.
    #[inline(never)]
    #[cold]
    fn end_lap(&mut self) {
        let (mut max, mut min) = (T::MIN, T::MAX);
        for ((&x, smax), smin) in
            self.ring.as_slice().iter().zip(&mut self.suffix_max).zip(&mut self.suffix_min).rev()
        {
            max = max.max(x);
            min = min.min(x);
            *smax = max;
            *smin = min;
        }
        self.lap_max = T::MIN;
        self.lap_min = T::MAX;
        // At the end of a lap the ring is in order, oldest first.
        self.moments.window_end_lap(self.ring.as_slice(), &mut self.suffix);
    }

    /// Mean and standard deviation of the window (which is not empty).
    #[inline]
    fn mean_std(&self, head: usize) -> (T, T) {
        let (count, len) = self.parts(head);
        self.moments.window_mean_std(&self.suffix[head], count, len)
    }

    /// The count of the last lap's part still in the window (`ring[head..N]` once a lap has
    /// ended, 0 before) and the window's length (once full, the constant `N`).
    #[inline]
    fn parts(&self, head: usize) -> (u64, u64) {
        if self.ring.is_full() {
            ((N - head) as u64, N as u64)
        } else {
            (0, self.ring.len() as u64)
        }
    }
}

impl<T: Real, const N: usize> Default for WindowStats<T, N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Real, const N: usize> Statistics<T> for WindowStats<T, N> {
    #[inline]
    fn push(&mut self, x: T) -> Result<(), Error> {
        if !x.is_finite() {
            return Err(Error::NonFinite);
        }
        if !<T::Moments as Moments<T>>::window_accepts(x, N) {
            return Err(Error::OutOfRange);
        }
        // Once full, the oldest reward is overwritten by the new one.
        let evicted = if self.ring.is_full() { self.ring.oldest().copied() } else { None };
        self.ring.write(x);
        self.lap_max = self.lap_max.max(x);
        self.lap_min = self.lap_min.min(x);
        self.moments.window_step(evicted, x);
        if self.ring.recent_index() == Some(N - 1) {
            self.end_lap();
        }
        Ok(())
    }

    #[inline]
    fn count(&self) -> u64 {
        self.ring.len() as u64
    }

    #[inline]
    fn summary(&self) -> Option<Summary<T>> {
        if self.ring.is_empty() {
            return None;
        }
        let head = self.head();
        let max = self.suffix_max[head].max(self.lap_max);
        let min = self.suffix_min[head].min(self.lap_min);
        let (mean, std) = self.mean_std(head);
        Some(Summary {
            count: self.count(),
            // Float rounding may push the mean a hair outside the extremes.
            mean: mean.max(min).min(max),
            std,
            min,
            max,
        })
    }

    #[inline]
    fn summary_without_std(&self) -> Option<Summary<T>> {
        if self.ring.is_empty() {
            return None;
        }
        let head = self.head();
        let max = self.suffix_max[head].max(self.lap_max);
        let min = self.suffix_min[head].min(self.lap_min);
        let (count, len) = self.parts(head);
        let mean = self.moments.window_mean(&self.suffix[head], count, len);
        Some(Summary { count: self.count(), mean: mean.max(min).min(max), std: T::ZERO, min, max })
    }

    #[inline]
    fn std(&self) -> Option<T> {
        (!self.ring.is_empty()).then(|| self.mean_std(self.head()).1)
    }

    fn clear(&mut self) {
        *self = Self::new();
    }
}
