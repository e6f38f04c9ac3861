//! Where a report's runs ran: gemm picks its kernels (AVX2 or AVX-512) by the CPU at run time,
//! so two runs of one configuration are bit-identical only on one CPU type. A report whose runs
//! mix CPU types says so (summaries record the CPU model since issue 19, and a sweep each
//! attempt's, so a run that Slurm requeued onto another CPU type counts as mixed itself; older
//! runs count as "not recorded").
use std::collections::BTreeMap;

use super::data::RunData;

/// The CPU types of `runs` with their numbers of runs, when there is more than one or a run
/// ran on several (its attempts on different nodes): `"model A: 17 runs; model B: 1 runs"`,
/// `"model A: 17 runs; model A + model B: 1 runs"`.
pub fn mixed_cpu_types(runs: &[RunData]) -> Option<String> {
    let mut cpus = BTreeMap::<String, usize>::new();
    for r in runs {
        let key = if r.cpus.is_empty() { "not recorded".to_string() } else { r.cpus.join(" + ") };
        *cpus.entry(key).or_default() += 1;
    }
    let mixed = cpus.len() > 1 || runs.iter().any(|r| r.cpus.len() > 1);
    mixed.then(|| cpus.iter().map(|(c, n)| format!("{c}: {n} runs")).collect::<Vec<_>>().join("; "))
}
