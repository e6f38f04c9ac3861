//! Sets `cfg(rrs_soft_div)` for targets without a 32-bit divide instruction (Cortex-M0/M0+,
//! RISC-V without the M extension): there the `I16F16` kernels divide by shift and subtract
//! instead of calling the compiler's division routines.

fn main() {
    println!("cargo::rustc-check-cfg=cfg(rrs_soft_div)");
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
}
