//! Where a report's runs ran: gemm picks its kernels (AVX2 or AVX-512) by the CPU at run time,
//! so two runs of one configuration are bit-identical only on one CPU type. A report whose runs
//! mix CPU types says so (summaries record the CPU model since issue 19; older ones count as
//! "not recorded").
use std::collections::BTreeMap;

use super::data::RunData;

/// The CPU types of `runs` with their numbers of runs, when there is more than one:
/// `"model A: 17 runs; model B: 1 runs"`.
pub fn mixed_cpu_types(runs: &[RunData]) -> Option<String> {
    let mut cpus = BTreeMap::<&str, usize>::new();
    for r in runs {
        *cpus.entry(r.cpu.as_deref().unwrap_or("not recorded")).or_default() += 1;
    }
    (cpus.len() > 1)
        .then(|| cpus.iter().map(|(c, n)| format!("{c}: {n} runs")).collect::<Vec<_>>().join("; "))
}
