//! The hash maps of the generator: rustc's multiply-rotate hash (`FxHasher`,
//! from the `rustc-hash` crate).
//!
//! The keys are small and trusted (expression ids, nodes, names from the
//! topology file), so the DoS resistance of the standard SipHash buys nothing,
//! and hashing was a visible part of the generation time: hash-consing every
//! node, the derivative memo tables, and the scheduling of every kernel.
//!
//! `rustc_hash::FxBuildHasher` has no seed: every map of every run hashes
//! alike, so generating twice gives the same bytes even if some output
//! followed the iteration order of a map. The crate's own unit tests
//! therefore build every map with a fresh random seed instead
//! ([`FxBuildHasher`] under `cfg(test)`), and `tests::output_follows_no_map_order`
//! generates the arm and a chain again and again under those seeds: equal
//! bytes there mean no map order reaches the output.

use std::collections::{HashMap, HashSet};

/// A `HashMap` with the Fx hash.
pub type FxHashMap<K, V> = HashMap<K, V, FxBuildHasher>;
/// A `HashSet` with the Fx hash.
pub type FxHashSet<K> = HashSet<K, FxBuildHasher>;

/// Makes the hashers of one map: `rustc_hash`'s, unseeded.
#[cfg(not(test))]
pub type FxBuildHasher = rustc_hash::FxBuildHasher;

/// Makes the hashers of one map, in the crate's unit tests: each map from a
/// random seed of its own, so that iteration orders differ from map to map
/// and from run to run.
#[cfg(test)]
#[derive(Clone, Debug)]
pub struct FxBuildHasher {
    seed: usize,
}

#[cfg(test)]
impl Default for FxBuildHasher {
    fn default() -> Self {
        use std::hash::BuildHasher;
        // The standard library's per-map random keys, as a seed.
        FxBuildHasher { seed: std::hash::RandomState::new().hash_one(0u64) as usize }
    }
}

#[cfg(test)]
impl std::hash::BuildHasher for FxBuildHasher {
    type Hasher = rustc_hash::FxHasher;

    fn build_hasher(&self) -> rustc_hash::FxHasher {
        rustc_hash::FxHasher::with_seed(self.seed)
    }
}

#[cfg(test)]
mod tests {
    use std::hash::BuildHasher;

    use super::{FxBuildHasher, FxHashMap};
    use crate::{Options, generate};

    #[test]
    fn maps_find_what_they_hold() {
        let mut m: FxHashMap<String, usize> = FxHashMap::default();
        for i in 0..1000 {
            m.insert(format!("t{i}"), i);
        }
        assert!((0..1000).all(|i| m[&format!("t{i}")] == i));
        assert_eq!(m.get("t1000"), None);
    }

    #[test]
    fn each_map_of_the_tests_has_its_own_seed() {
        // Were the seeds equal, the determinism test below would prove nothing.
        let hashes: Vec<u64> = (0..8).map(|_| FxBuildHasher::default().hash_one("alpha1")).collect();
        assert!(hashes.windows(2).any(|w| w[0] != w[1]), "{hashes:?}");
        // And iteration orders differ with them.
        let order = |_| -> Vec<u32> {
            let m: FxHashMap<u32, ()> = (0..64).map(|k| (k, ())).collect();
            m.keys().copied().collect()
        };
        let orders: Vec<Vec<u32>> = (0..8).map(order).collect();
        assert!(orders.windows(2).any(|w| w[0] != w[1]));
    }

    #[test]
    fn output_follows_no_map_order() {
        let arm = include_str!("../../arm-dynamics/models/driver_arm.toml");
        let first = generate("models/driver_arm.toml", arm, &Options::default()).unwrap().content;
        for _ in 0..3 {
            assert!(generate("models/driver_arm.toml", arm, &Options::default()).unwrap().content == first);
        }
        let four_bar = include_str!("../../tests/models/four_bar.toml");
        let first = generate("four_bar.toml", four_bar, &Options::default()).unwrap().content;
        for _ in 0..3 {
            assert!(generate("four_bar.toml", four_bar, &Options::default()).unwrap().content == first);
        }
    }
}
