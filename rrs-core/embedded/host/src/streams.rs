//! The reward streams of the on-target tests: seeded synthetic ones and the recorded
//! locomotion trace, each with its configuration.

use std::path::Path;

use crate::common::reference::{self, Alpha};

/// SplitMix64 (Steele, Lea, Flood 2014): the seeded generator of the synthetic streams.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
    /// Standard normal (Box-Muller).
    fn normal(&mut self) -> f64 {
        let u = 1.0 - self.uniform();
        let v = self.uniform();
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }
}

/// Statistics of the shaper under test.
#[derive(Clone, Copy, Debug)]
pub enum Stats {
    Running,
    Window,
}

/// One stream and configuration, run in every type.
pub struct Case {
    pub name: String,
    pub rewards: Vec<f64>,
    pub scale: reference::Scale,
    pub alpha: Alpha,
    pub stats: Stats,
}

/// The streams: seeded synthetic ones and the recorded locomotion trace.
pub fn cases(trace: &Path) -> Result<Vec<Case>, String> {
    let text = std::fs::read_to_string(trace)
        .map_err(|e| format!("cannot read {}: {e}", trace.display()))?;
    let (mut cheetah, mut hopper) = (Vec::new(), Vec::new());
    for line in text.lines().filter(|l| !l.starts_with('#') && !l.starts_with("task,")) {
        let cells: Vec<&str> = line.split(',').collect();
        let [task, _, _, reward] = cells[..] else {
            return Err(format!("bad trace line {line:?}"));
        };
        let r: f64 = reward.parse().map_err(|_| format!("bad reward in {line:?}"))?;
        match task {
            "HalfCheetah" => cheetah.push(r),
            "Hopper" => hopper.push(r),
            other => return Err(format!("unknown task {other} in the trace")),
        }
    }
    if cheetah.is_empty() || hopper.is_empty() {
        return Err("the trace needs HalfCheetah and Hopper rewards".into());
    }
    let mut rng = SplitMix64(0x5252_5321);
    let normal: Vec<f64> = (0..2000).map(|_| 0.8 + 0.5 * rng.normal()).collect();
    let negative: Vec<f64> = (0..1000).map(|_| -(2.0 + rng.normal()).abs()).collect();
    // Wide magnitudes, with the edge values of the core's tests mixed in.
    let mut wide: Vec<f64> = (0..600).map(|_| -100.0 + 400.0 * rng.uniform()).collect();
    for (i, e) in [0.0, 1e-6, -1e-6, 1e-3, 123.456, -987.25, 0.0, 1.0, -1.0].into_iter().enumerate()
    {
        wide[37 * i + 5] = e;
    }
    let adaptive = |window| Alpha::Adaptive { window, min: 0.5, max: 1.0 };
    Ok(vec![
        Case {
            name: "seeded normal(0.8, 0.5), adaptive alpha w=100, all-time stats, scale max".into(),
            rewards: normal,
            scale: reference::Scale::Max,
            alpha: adaptive(100),
            stats: Stats::Running,
        },
        Case {
            name: "seeded -|normal(2, 1)|, alpha 0.5, all-time stats, scale max (max <= 0 guard)"
                .into(),
            rewards: negative,
            scale: reference::Scale::Max,
            alpha: Alpha::Fixed(0.5),
            stats: Stats::Running,
        },
        Case {
            name:
                "seeded uniform(-100, 300) + edge values, adaptive w=50, window 32, scale max_abs"
                    .into(),
            rewards: wide,
            scale: reference::Scale::MaxAbs,
            alpha: adaptive(50),
            stats: Stats::Window,
        },
        Case {
            name: format!(
                "HalfCheetah-v5 trace ({} steps), adaptive alpha w=100, all-time stats, scale max",
                cheetah.len()
            ),
            rewards: cheetah,
            scale: reference::Scale::Max,
            alpha: adaptive(100),
            stats: Stats::Running,
        },
        Case {
            name: format!(
                "Hopper-v5 trace ({} steps), alpha 1, window 32, scale std",
                hopper.len()
            ),
            rewards: hopper,
            scale: reference::Scale::Std,
            alpha: Alpha::Fixed(1.0),
            stats: Stats::Window,
        },
    ])
}
