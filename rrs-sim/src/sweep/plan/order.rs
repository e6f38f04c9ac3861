//! The order of a plan's runs (`[order]`): rounds of one axis's values, each shuffled by a
//! fixed seed.
use super::Plan;
use super::runs::{Run, flag_name, value_is};

impl Plan {
    /// Puts the runs in `[order]`'s order: grouped into rounds by the round axis's value (in
    /// the axis's order), each round shuffled when a seed is given.
    pub(super) fn order(&self, runs: &mut [Run]) {
        let Some(axis) = &self.order.rounds else {
            return;
        };
        let key = flag_name(axis);
        let values = self.grid.iter().find(|(k, _)| flag_name(k) == key).map(|(_, v)| v);
        let rank = |run: &Run| -> usize {
            values
                .and_then(|vs| vs.iter().position(|v| value_is(&key, v, run)))
                .unwrap_or(usize::MAX)
        };
        // Stable: within a round the grid's order, before any shuffle.
        runs.sort_by_key(|r| rank(r));
        let Some(seed) = self.order.shuffle_seed else {
            return;
        };
        let mut start = 0;
        while start < runs.len() {
            let round = rank(&runs[start]);
            let end = start + runs[start..].iter().take_while(|r| rank(r) == round).count();
            shuffle(
                &mut runs[start..end],
                seed ^ (round as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15),
            );
            start = end;
        }
    }
}

/// Fisher-Yates with SplitMix64 draws: a permutation that depends only on `seed` and the
/// length (and the same on every platform and Rust version).
fn shuffle<T>(items: &mut [T], seed: u64) {
    let mut state = seed;
    let mut next = || {
        state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    };
    for i in (1..items.len()).rev() {
        // Multiply-shift: unbiased enough for lengths far below 2^32.
        let j = ((u128::from(next()) * (i as u128 + 1)) >> 64) as usize;
        items.swap(i, j);
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::PLAN;
    use super::super::{Plan, Run};

    /// Issue 15: rounds of one seed, each shuffled by a fixed seed.
    #[test]
    fn rounds_of_one_seed_shuffled_within() {
        let plain = Plan::parse(PLAN).unwrap().runs().unwrap();
        let ordered = |extra: &str| {
            Plan::parse(&PLAN.replace("[fixed]", &format!("[order]\n{extra}\n[fixed]")))
                .unwrap()
                .runs()
                .unwrap()
        };
        let rounds = ordered("rounds = \"seed\"");
        // Seed 0's four runs first, in the grid's order, then seed 1's.
        let seeds: Vec<_> = rounds.iter().map(|r| r.get("seed").unwrap()).collect();
        assert_eq!(seeds, ["0", "0", "0", "0", "1", "1", "1", "1"]);
        let by_seed = |s: &'static str| -> Vec<Run> {
            plain.iter().filter(|r| r.get("seed") == Some(s)).cloned().collect()
        };
        assert_eq!(rounds, [by_seed("0"), by_seed("1")].concat());
        // Shuffled: the same rounds, each a permutation of itself, the same every time, and
        // another order for another seed.
        let a = ordered("rounds = \"seed\"\nshuffle-seed = 7");
        assert_eq!(a, ordered("rounds = \"seed\"\nshuffle-seed = 7"));
        let ids = |rs: &[Run]| {
            let mut v: Vec<String> = rs.iter().map(|r| r.id.clone()).collect();
            v.sort();
            v
        };
        for half in [0..4, 4..8] {
            assert_eq!(ids(&a[half.clone()]), ids(&rounds[half.clone()]));
        }
        let b = ordered("rounds = \"seed\"\nshuffle-seed = 8");
        assert_ne!(a, rounds);
        assert_ne!(a, b);
        assert!(
            Plan::parse(&PLAN.replace("[fixed]", "[order]\nrounds = \"sed\"\n[fixed]")).is_err()
        );
    }
}
