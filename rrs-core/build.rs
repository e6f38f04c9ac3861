//! Sets `cfg(rrs_soft_div)` for targets without a 32-bit divide instruction (Cortex-M0/M0+,
//! RISC-V without the M extension): there the `I16F16` kernels divide by shift and subtract
//! instead of calling the compiler's division routines.
//!
//! Sets `cfg(rrs_hard_sqrt)` for targets whose `f64` square root is an instruction that `libm`
//! uses (x86 with SSE2, AArch64 with NEON): there the fixed-point statistics take their integer
//! roots from a float root and correct it (the same results, a fraction of the time).

fn main() {
    println!("cargo::rustc-check-cfg=cfg(rrs_soft_div)");
    println!("cargo::rustc-check-cfg=cfg(rrs_hard_sqrt)");
    println!("cargo::rustc-check-cfg=cfg(rrs_hard_f64)");
    println!("cargo::rerun-if-env-changed=TARGET");
    let target = std::env::var("TARGET").unwrap_or_default();
    let arch = target.split('-').next().unwrap_or("");
    let soft = arch.starts_with("thumbv6m")
        || arch
            .strip_prefix("riscv32")
            .or_else(|| arch.strip_prefix("riscv64"))
            .is_some_and(|ext| !ext.contains('m') && !ext.starts_with('g'));
    if soft {
        println!("cargo::rustc-cfg=rrs_soft_div");
    }
    let target_arch = std::env::var("CARGO_CFG_TARGET_ARCH").unwrap_or_default();
    let features = std::env::var("CARGO_CFG_TARGET_FEATURE").unwrap_or_default();
    let has = |f: &str| features.split(',').any(|x| x == f);
    let hard_sqrt = match target_arch.as_str() {
        "x86" | "x86_64" => has("sse2"),
        "aarch64" => has("neon"),
        _ => false,
    };
    if hard_sqrt {
        println!("cargo::rustc-cfg=rrs_hard_sqrt");
        // The same hosts compute in f64 in hardware: f32's exact activation takes its
        // logarithm there (a soft-float f64 `ln` on an f32-only FPU would cost far more).
        println!("cargo::rustc-cfg=rrs_hard_f64");
    }
}
