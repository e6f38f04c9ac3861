//! Shapes a reproducible reward stream with RRS(auto) and prints it, in f32 and in I16F16.
//!
//! ```text
//! cargo run --release -p rrs-core --example shape_stream [STEPS] [SEED]
//! ```
//!
//! The stream imitates a locomotion task's reward: a slowly improving forward reward plus noise
//! and an occasional fall (large negative reward). Output: one CSV line per step.

use rrs_core::fixed::types::I16F16;
use rrs_core::{Config, Shaper};

/// A tiny seeded generator (PCG-XSH-RR), so the example needs no dependency.
struct Pcg(u64);

impl Pcg {
    fn next_unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        let x = ((self.0 >> 18) ^ self.0) >> 27;
        let rot = (self.0 >> 59) as u32;
        ((x as u32).rotate_right(rot) as f64) / (u32::MAX as f64 + 1.0)
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let steps: usize = args.next().map_or(Ok(200), |s| s.parse())?;
    let seed: u64 = args.next().map_or(Ok(0), |s| s.parse())?;
    let mut rng = Pcg(seed ^ 0x853c_49e6_748f_ea9b);

    // A short adaptive-alpha window so alpha visibly moves within a short stream.
    let window = 10;
    let mut float = Shaper::<f32>::new(Config::new().with_adaptive_alpha(window, 0.5, 1.0))?;
    let mut fixed = Shaper::<I16F16>::new(Config::new().with_adaptive_alpha(
        window,
        I16F16::from_num(0.5),
        I16F16::ONE,
    ))?;

    println!("step,reward,shaped_f32,alpha_f32,shaped_i16f16,alpha_i16f16");
    for step in 0..steps {
        let progress = step as f64 / steps.max(1) as f64;
        let fall = rng.next_unit() < 0.05;
        let reward =
            if fall { -10.0 } else { 1.0 + 2.0 * progress + 0.5 * (rng.next_unit() - 0.5) };
        let y = float.step(reward as f32)?;
        let z = fixed.step(I16F16::from_num(reward))?;
        println!("{step},{reward:.6},{y:.6},{:.6},{z},{}", float.alpha(), fixed.alpha());
    }
    Ok(())
}
