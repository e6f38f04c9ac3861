//! Adversarial reward streams for the statistics: spikes far above the spread, constant runs,
//! regime shifts and values near the type's limits, all from a fixed seed.

use super::draws::Draws;

/// A named stream of `len` rewards, for a window of `n` (the stream's events are placed
/// relative to it) and a type whose largest safe magnitude is `limit`.
pub struct Stream {
    pub name: &'static str,
    pub rewards: Vec<f64>,
}

/// Every adversarial stream: `len` rewards each, events placed relative to the window `n`.
pub fn adversarial(len: usize, n: usize, limit: f64, seed: u64) -> Vec<Stream> {
    let mut d = Draws::new(seed);
    let mut streams = Vec::new();
    // One spike of 10^3, 10^6, 10^9 times the spread, at step n (it leaves at step 2n).
    for (name, spike) in [("spike 1e3", 1e3f64), ("spike 1e6", 1e6), ("spike 1e9", 1e9)] {
        let rewards =
            (0..len).map(|t| if t == n { spike.min(limit) } else { d.uniform() }).collect();
        streams.push(Stream { name, rewards });
    }
    // Spikes of random magnitude 1e3..1e9 and sign, on an offset normal stream.
    let rewards = (0..len)
        .map(|_| {
            if d.uniform() < 0.02 {
                let m = 10f64.powf(3.0 + 6.0 * d.uniform()).min(limit);
                if d.uniform() < 0.5 { -m } else { m }
            } else {
                3.0 + 0.8 * d.normal()
            }
        })
        .collect();
    streams.push(Stream { name: "random spikes", rewards });
    // Constant runs of a few window lengths, each a different value, some after spikes.
    let mut rewards = Vec::with_capacity(len);
    while rewards.len() < len {
        let v = match rewards.len() / n.max(1) % 4 {
            0 => 0.1,
            1 => (1e6f64).min(limit),
            2 => -2.5,
            _ => 0.0,
        };
        let run = (n + n / 2).max(1);
        rewards.extend(std::iter::repeat_n(v, run.min(len - rewards.len())));
    }
    streams.push(Stream { name: "constant runs", rewards });
    // Regime shifts: the mean moves from 0.78 to 1.5 and the spread grows, on a large offset.
    let rewards = (0..len)
        .map(|t| match t * 3 / len {
            0 => 0.78 + 0.1 * d.normal(),
            1 => 1.5 + 0.5 * d.normal(),
            _ => 1000.0 + d.uniform(),
        })
        .collect();
    streams.push(Stream { name: "regime shifts", rewards });
    // Values near the limit: alternating signs, runs at the limit, then small values.
    let rewards = (0..len)
        .map(|t| match t / n.max(1) % 3 {
            0 => {
                if d.uniform() < 0.5 {
                    -limit
                } else {
                    limit * d.uniform()
                }
            }
            1 => limit,
            _ => d.uniform(),
        })
        .collect();
    streams.push(Stream { name: "near limits", rewards });
    streams
}
