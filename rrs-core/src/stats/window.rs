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
/// * Mean and standard deviation: in fixed point exact sums with exact removal; in floats a
///   Welford accumulator with reverse updates, rebuilt from the ring by a two-pass sum at the
///   end of every lap that evicted rewards, so that rounding error cannot build up.
/// * Cost: O(1) per push plus O(N) at the end of each lap of `N` pushes: O(1) amortized.
///
/// When equal extremes differ only in the sign of a zero (`-0.0` and `0.0`), which of the two
/// is reported is unspecified.
///
/// `N` must be at least 1; this is checked at compile time.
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
    moments: T::Moments,
}

impl<T: Real, const N: usize> WindowStats<T, N> {
    /// An empty window.
    pub const fn new() -> Self {
        const {
            assert!(N >= 1, "WindowStats needs N >= 1");
        }
        Self {
            ring: HistoryBuf::new(),
            suffix_max: [T::MIN; N],
            suffix_min: [T::MAX; N],
            lap_max: T::MIN,
            lap_min: T::MAX,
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
        // Once full, the oldest reward is overwritten by the new one.
        let evicted = if self.ring.is_full() { self.ring.oldest().copied() } else { None };
        self.ring.write(x);
        self.lap_max = self.lap_max.max(x);
        self.lap_min = self.lap_min.min(x);
        let lap_ends = self.ring.recent_index() == Some(N - 1);
        match evicted {
            // A lap of N evictions: rebuild from the samples.
            Some(_) if <T::Moments as Moments<T>>::DRIFTS && lap_ends => {
                self.moments = <T::Moments as Moments<T>>::of_slice(self.ring.as_slice());
            }
            Some(old) => self.moments.replace(old, x),
            None => self.moments.push(x),
        }
        if lap_ends {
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
        (!self.ring.is_empty()).then(|| self.moments.std())
    }

    fn clear(&mut self) {
        *self = Self::new();
    }
}
