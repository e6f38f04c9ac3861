//! A firmware controller that shapes its reward: copy this to start.
//!
//! A 1 kHz control loop paced by SysTick reads a reward from a sensor, shapes it with
//! `Shaper<I16F16, WindowStats<I16F16, 32>>` (statistics of the last 32 rewards, the paper's
//! adaptive alpha, no FPU needed) and hands the shaped value to the rest of the controller. A
//! bad sample (the sensor's NaN, or a reading outside `I16F16`'s range) is reported and skipped;
//! nothing in the loop panics.
//!
//! Logging: `defmt` (rrs-core's `defmt` feature) over semihosting (`defmt-semihosting`: frames
//! on the host's stdout; decode them with `defmt-print -e ELF`). For the test command the loop
//! also writes one plain-text line per tick to the host's stderr (`TEST LOG` below: delete it in
//! a real firmware), which `host/src/controller.rs` checks against the f64 reference.
//!
//! Build and run on the emulated Cortex-M0 (BBC micro:bit):
//! ```text
//! cargo run --release --target thumbv6m-none-eabi --example controller 2>log.txt >defmt.bin
//! ```
#![no_std]
#![no_main]

use cortex_m::peripheral::SYST;
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, heprintln};
use defmt_semihosting as _; // the global defmt logger
use rrs_core::fixed::types::I16F16;
use rrs_core::{Config, Error, Shaper, WindowStats};

/// The shaper: `I16F16` with the statistics of the last `WINDOW` rewards.
type RewardShaper = Shaper<I16F16, WindowStats<I16F16, WINDOW>>;
/// Rewards the statistics remember.
const WINDOW: usize = 32;
/// Core clock (the micro:bit's nRF51 runs at 16 MHz) and control rate.
const CLOCK_HZ: u32 = 16_000_000;
const RATE_HZ: u32 = 1_000;
/// Control periods this demonstration runs before it exits.
const TICKS: u32 = 300;

/// Why a sensed reward could not be used.
#[derive(Clone, Copy, defmt::Format)]
enum SensorFault {
    /// The sensor gave NaN (or an infinity).
    NotANumber,
    /// A finite reading outside `I16F16`'s range `[-32768, 32768)`.
    OutOfRange,
}

impl SensorFault {
    fn name(self) -> &'static str {
        match self {
            Self::NotANumber => "nan",
            Self::OutOfRange => "range",
        }
    }
}

/// Stand-in for the real sensor (an ADC reading turned into a reward): a deterministic stream,
/// uniform in `[-1, 3)` plus a slow drift, with a NaN at ticks 50, 147 and 244 and a
/// saturated reading (1e6) at tick 150. `host/src/controller.rs` makes the same stream.
struct Sensor {
    lcg: u32,
}

impl Sensor {
    fn read(&mut self, tick: u32) -> f32 {
        // Numerical Recipes' 32-bit LCG; the top 24 bits are exact in f32.
        self.lcg = self.lcg.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        let noise = (self.lcg >> 8) as f32 * (1.0 / 4_194_304.0) - 1.0;
        match tick {
            150 => 1.0e6,
            t if t % 97 == 50 => f32::NAN,
            t => noise + t as f32 * (1.0 / 128.0),
        }
    }
}

/// The sensed value as a reward in the shaper's type.
fn to_reward(x: f32) -> Result<I16F16, SensorFault> {
    if x.is_nan() || x.is_infinite() {
        return Err(SensorFault::NotANumber);
    }
    // Rounds to nearest (ties to even); `None` outside the type's range.
    I16F16::checked_from_num(x).ok_or(SensorFault::OutOfRange)
}

/// Blocks until the next SysTick period starts. Returns `true` when the period had already
/// ended before the call (the last step overran).
fn wait_for_tick(syst: &mut SYST) -> bool {
    if syst.has_wrapped() {
        return true;
    }
    while !syst.has_wrapped() {}
    false
}

/// What the controller does with the shaped reward (here: nothing but logging).
fn actuate(_shaped: I16F16) {}

#[entry]
fn main() -> ! {
    let Some(peripherals) = cortex_m::Peripherals::take() else { halt(false) };
    let mut syst = peripherals.SYST;
    syst.set_clock_source(SystClkSource::Core);
    syst.set_reload(CLOCK_HZ / RATE_HZ - 1);
    syst.clear_current();
    syst.enable_counter();

    // Adaptive alpha in [0.5, 1] over 50 ticks, scale max_D (the paper's defaults otherwise).
    let config =
        Config::<I16F16>::new().with_adaptive_alpha(50, I16F16::from_num(0.5), I16F16::ONE);
    let mut shaper = match RewardShaper::new(config) {
        Ok(s) => s,
        Err(e) => {
            defmt::error!("shaper configuration refused: {}", e);
            halt(false)
        }
    };
    defmt::info!("controller: {} Hz, {}, window {=usize}", RATE_HZ, shaper.config(), WINDOW);
    heprintln!("controller I16F16 window {} state {} bytes", WINDOW, size_of::<RewardShaper>()); // TEST LOG

    let mut sensor = Sensor { lcg: 1 };
    let (mut faults, mut overruns) = (0u32, 0u32);
    for tick in 0..TICKS {
        overruns += u32::from(wait_for_tick(&mut syst));
        let reward = match to_reward(sensor.read(tick)) {
            Ok(r) => r,
            Err(fault) => {
                faults += 1;
                defmt::warn!("tick {=u32}: sensor fault {}, sample skipped", tick, fault);
                heprintln!("tick {} fault {}", tick, fault.name()); // TEST LOG
                continue;
            }
        };
        match shaper.step(reward) {
            Ok(shaped) => {
                actuate(shaped);
                // As f32: 4 bytes each in the frame, formatted by the host (fixed's own
                // `Format` would format the decimal text on the target).
                let [r, y, a] = [reward, shaped, shaper.alpha()].map(|v| v.to_num::<f32>());
                defmt::info!(
                    "tick {=u32}: reward {=f32} shaped {=f32} alpha {=f32}",
                    tick,
                    r,
                    y,
                    a
                );
                // TEST LOG: raw bits, for the host's exact comparison.
                heprintln!(
                    "tick {} reward {:08x} shaped {:08x} alpha {:08x}",
                    tick,
                    reward.to_bits() as u32,
                    shaped.to_bits() as u32,
                    shaper.alpha().to_bits() as u32
                );
            }
            // Not reachable in fixed point (no NaN; sums are exact), but a firmware handles it.
            Err(e) => report_error(tick, e),
        }
    }
    defmt::info!(
        "done: {=u32} ticks, {=u32} sensor faults, {=u32} overruns",
        TICKS,
        faults,
        overruns
    );
    heprintln!("done ticks {} faults {} overruns {}", TICKS, faults, overruns); // TEST LOG
    halt(true)
}

fn report_error(tick: u32, e: Error) {
    defmt::error!("tick {=u32}: shaping failed: {}", tick, e);
    heprintln!("tick {} error {}", tick, e.message()); // TEST LOG
}

/// Ends the run: QEMU's exit code through semihosting (on hardware, where a debugger is
/// attached); then sleeps.
fn halt(ok: bool) -> ! {
    debug::exit(if ok { debug::EXIT_SUCCESS } else { debug::EXIT_FAILURE });
    loop {
        cortex_m::asm::wfi();
    }
}

/// No code path panics; should one, stop with the failing exit code (no logging here: the
/// panic may have come from inside the logger).
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    halt(false)
}
