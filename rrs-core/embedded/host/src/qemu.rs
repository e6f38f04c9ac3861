//! The emulated cores and how QEMU runs a firmware on them.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// A QEMU run that takes longer than this has hung.
const QEMU_TIMEOUT: Duration = Duration::from_secs(600);

/// An emulated core: the name the harness's `CORE=ELF` arguments use, the QEMU program and the
/// arguments that select the machine.
pub struct Core {
    pub name: &'static str,
    pub qemu: &'static str,
    pub machine: &'static [&'static str],
}

/// Every core the firmware is tested on (`run-qemu-tests` builds the ELFs: one per Rust
/// target; the Cortex-M4F and M7 run the same `thumbv7em-none-eabihf` ELF).
pub const CORES: &[Core] = &[
    // BBC micro:bit (nRF51822): ARMv6-M, no FPU, no divide instruction.
    Core {
        name: "cortex-m0",
        qemu: "qemu-system-arm",
        machine: &["-cpu", "cortex-m0", "-machine", "microbit"],
    },
    // TI Stellaris LM3S6965: ARMv7-M, no FPU.
    Core {
        name: "cortex-m3",
        qemu: "qemu-system-arm",
        machine: &["-cpu", "cortex-m3", "-machine", "lm3s6965evb"],
    },
    // Arm MPS2 AN386: ARMv7E-M with the single-precision FPU (FPv4-SP).
    Core {
        name: "cortex-m4f",
        qemu: "qemu-system-arm",
        machine: &["-cpu", "cortex-m4", "-machine", "mps2-an386"],
    },
    // Arm MPS2 AN500: ARMv7E-M, FPv5 (the firmware uses its single-precision half).
    Core {
        name: "cortex-m7",
        qemu: "qemu-system-arm",
        machine: &["-cpu", "cortex-m7", "-machine", "mps2-an500"],
    },
    // Arm MPS2 AN505: ARMv8-M Mainline with FPU, secure state.
    Core {
        name: "cortex-m33",
        qemu: "qemu-system-arm",
        machine: &["-cpu", "cortex-m33", "-machine", "mps2-an505"],
    },
    // QEMU's RISC-V `virt` board, machine mode, no firmware (`-bios none`): RV32 (the firmware
    // is built for RV32IMC or RV32IMAC; the emulated hart has more extensions, unused).
    Core {
        name: "riscv32imc",
        qemu: "qemu-system-riscv32",
        machine: &["-machine", "virt", "-bios", "none"],
    },
    Core {
        name: "riscv32imac",
        qemu: "qemu-system-riscv32",
        machine: &["-machine", "virt", "-bios", "none"],
    },
];

/// The core of this name.
pub fn core(name: &str) -> Result<&'static Core, String> {
    CORES.iter().find(|c| c.name == name).ok_or_else(|| {
        let known: Vec<&str> = CORES.iter().map(|c| c.name).collect();
        format!("no core {name} (known: {})", known.join(", "))
    })
}

/// Runs the firmware in `dir` (which holds rrs-in.bin); `Ok(pass)` from QEMU's exit code.
pub fn run(core: &Core, elf: &Path, dir: &Path) -> Result<bool, String> {
    let mut child = Command::new(core.qemu)
        .args(core.machine)
        .args(["-nographic", "-semihosting-config", "enable=on,target=native", "-kernel"])
        .arg(elf)
        .current_dir(dir)
        .stdin(Stdio::null())
        .spawn()
        .map_err(|e| format!("cannot start {}: {e}", core.qemu))?;
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().map_err(|e| e.to_string())? {
            return Ok(status.success());
        }
        if start.elapsed() > QEMU_TIMEOUT {
            let _ = child.kill();
            return Err(format!("QEMU ran past {QEMU_TIMEOUT:?}"));
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}
