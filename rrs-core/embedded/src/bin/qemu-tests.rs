//! On-target test: reads the cases of `rrs-in.bin` (see the crate docs for the format), runs
//! each through `Shaper::observe` + `Shaper::shape`, checks every shaped value against the
//! host's accepted range, writes everything to `rrs-out.bin` for the host's own comparison,
//! and exits with QEMU's success code only when every step of every case was in range.
#![no_std]
#![no_main]

use rrs_core::fixed::types::{I16F16, I32F32};
use rrs_core::{Activation, Config, RunningStats, Scale, Shaper, Statistics, WindowStats};
use rrs_embedded::{
    HostFile, MAGIC, Raw, STATUS_ERROR, STATUS_OK, STATUS_OUT_OF_RANGE, entry, exit,
};

/// Capacity of the windowed statistics under test (`stats = 1`).
const WINDOW: usize = 32;
/// Steps read from the host per semihosting call.
const CHUNK: usize = 16;

/// The parsed case header.
struct Case {
    kind: u32,
    scale: Scale,
    stats: u32,
    adaptive: bool,
    window: u32,
    n: u32,
    params: [u64; 3],
}

fn word(buf: &[u8], i: usize) -> u32 {
    u32::from_le_bytes([buf[4 * i], buf[4 * i + 1], buf[4 * i + 2], buf[4 * i + 3]])
}

fn dword(buf: &[u8], i: usize) -> u64 {
    let mut b = [0u8; 8];
    b.copy_from_slice(&buf[8 * i..8 * i + 8]);
    u64::from_le_bytes(b)
}

/// Reads the next case header; `None` at end of file, `Some(Err)` for a malformed one.
fn read_case(input: &mut HostFile) -> Option<Result<Case, ()>> {
    let mut header = [0u8; 32 + 24];
    let n = input.read(&mut header[..1]);
    if n == 0 {
        return None;
    }
    if !input.read_exact(&mut header[1..]) || word(&header, 0) != MAGIC {
        return Some(Err(()));
    }
    let scale = match word(&header, 2) {
        0 => Scale::Max,
        1 => Scale::MaxAbs,
        2 => Scale::Std,
        _ => return Some(Err(())),
    };
    let p = &header[32..];
    Some(Ok(Case {
        kind: word(&header, 1),
        scale,
        stats: word(&header, 3),
        adaptive: word(&header, 4) == 1,
        window: word(&header, 5),
        n: word(&header, 6),
        params: [dword(p, 0), dword(p, 1), dword(p, 2)],
    }))
}

/// Runs one case in `T` with statistics `S`; returns whether every step passed.
fn run<T: Raw, S: Statistics<T> + Default>(
    case: &Case,
    activation: Activation,
    input: &mut HostFile,
    output: &mut HostFile,
) -> bool {
    let [a, b, eps] = case.params.map(T::from_raw);
    let config =
        Config::<T>::new().with_scale(case.scale).with_eps(eps).with_activation(activation);
    let config = if case.adaptive {
        config.with_adaptive_alpha(case.window, a, b)
    } else {
        config.with_fixed_alpha(a)
    };
    let Ok(mut shaper) = Shaper::<T, S>::new(config) else {
        return false;
    };
    let mut pass = true;
    let mut left = case.n as usize;
    let mut inbuf = [0u8; CHUNK * 24];
    let mut outbuf = [0u8; CHUNK * 24];
    while left > 0 {
        let m = left.min(CHUNK);
        if !input.read_exact(&mut inbuf[..m * 24]) {
            return false;
        }
        for i in 0..m {
            let r = T::from_raw(dword(&inbuf, 3 * i));
            let lo = T::from_raw(dword(&inbuf, 3 * i + 1));
            let hi = T::from_raw(dword(&inbuf, 3 * i + 2));
            let (y, status) = match shaper.observe(r).and_then(|()| shaper.shape(r)) {
                Ok(y) if lo <= y && y <= hi => (y, STATUS_OK),
                Ok(y) => (y, STATUS_OUT_OF_RANGE),
                Err(_) => (T::ZERO, STATUS_ERROR),
            };
            pass &= status == STATUS_OK;
            for (j, v) in [y.to_raw(), shaper.alpha().to_raw(), status].into_iter().enumerate() {
                outbuf[24 * i + 8 * j..24 * i + 8 * j + 8].copy_from_slice(&v.to_le_bytes());
            }
        }
        if !output.write_all(&outbuf[..m * 24]) {
            return false;
        }
        left -= m;
    }
    pass
}

fn dispatch<T: Raw>(
    case: &Case,
    activation: Activation,
    input: &mut HostFile,
    output: &mut HostFile,
) -> bool {
    match case.stats {
        0 => run::<T, RunningStats<T>>(case, activation, input, output),
        1 => run::<T, WindowStats<T, WINDOW>>(case, activation, input, output),
        _ => false,
    }
}

#[entry]
fn main() -> ! {
    let (Some(mut input), Some(mut output)) =
        (HostFile::open_read(b"rrs-in.bin\0"), HostFile::create(b"rrs-out.bin\0"))
    else {
        exit(false)
    };
    let mut pass = true;
    let mut index = 0u32;
    while let Some(case) = read_case(&mut input) {
        let Ok(case) = case else { exit(false) };
        let mut head = [0u8; 16];
        for (j, v) in [MAGIC, index, case.n, 0].into_iter().enumerate() {
            head[4 * j..4 * j + 4].copy_from_slice(&v.to_le_bytes());
        }
        if !output.write_all(&head) {
            exit(false);
        }
        pass &= match case.kind {
            0 => dispatch::<I16F16>(&case, Activation::Rational, &mut input, &mut output),
            1 => dispatch::<I32F32>(&case, Activation::Rational, &mut input, &mut output),
            2 => dispatch::<f32>(&case, Activation::Rational, &mut input, &mut output),
            3 => dispatch::<f32>(&case, Activation::Exact, &mut input, &mut output),
            _ => false,
        };
        index += 1;
    }
    drop(output);
    exit(pass && index > 0)
}
