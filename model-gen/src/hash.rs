//! The hasher of the generator's maps: the multiply-rotate hash of rustc
//! (`FxHasher`), written here rather than taken as a dependency.
//!
//! The keys are small and trusted (expression ids, nodes, names from the
//! topology file), so the DoS resistance of the standard SipHash buys nothing,
//! and hashing was a visible part of the generation time: hash-consing every
//! node, the derivative memo tables, and the scheduling of every kernel.
//!
//! Each map still starts from a random seed, as the standard maps do, so that
//! no output can come to depend on the iteration order of a map unnoticed:
//! generating twice must give the same bytes (`tests/tests/generated_code.rs`).

use std::collections::{HashMap, HashSet};
use std::hash::{BuildHasher, Hasher, RandomState};

/// A `HashMap` with [`FxHasher`].
pub type FxHashMap<K, V> = HashMap<K, V, FxBuildHasher>;
/// A `HashSet` with [`FxHasher`].
pub type FxHashSet<K> = HashSet<K, FxBuildHasher>;

/// Makes the [`FxHasher`]s of one map, all from the map's random seed.
#[derive(Clone, Debug)]
pub struct FxBuildHasher {
    seed: u64,
}

impl Default for FxBuildHasher {
    fn default() -> Self {
        FxBuildHasher { seed: RandomState::new().hash_one(0u64) }
    }
}

impl BuildHasher for FxBuildHasher {
    type Hasher = FxHasher;

    fn build_hasher(&self) -> FxHasher {
        FxHasher { hash: self.seed }
    }
}

/// The hash of rustc: each word rotated into the state, then multiplied.
#[derive(Clone, Copy, Debug)]
pub struct FxHasher {
    hash: u64,
}

/// An odd constant with its bits well spread (rustc's).
const SEED: u64 = 0x51_7c_c1_b7_27_22_0a_95;

impl FxHasher {
    #[inline]
    fn add(&mut self, word: u64) {
        self.hash = (self.hash.rotate_left(5) ^ word).wrapping_mul(SEED);
    }
}

impl Hasher for FxHasher {
    #[inline]
    fn write(&mut self, bytes: &[u8]) {
        let mut chunks = bytes.chunks_exact(8);
        for c in &mut chunks {
            self.add(u64::from_le_bytes(c.try_into().unwrap_or_else(|_| unreachable!("chunks of 8"))));
        }
        let rest = chunks.remainder();
        if !rest.is_empty() {
            let mut word = [0u8; 8];
            word[..rest.len()].copy_from_slice(rest);
            self.add(u64::from_le_bytes(word));
        }
    }

    #[inline]
    fn write_u8(&mut self, i: u8) {
        self.add(u64::from(i));
    }

    #[inline]
    fn write_u16(&mut self, i: u16) {
        self.add(u64::from(i));
    }

    #[inline]
    fn write_u32(&mut self, i: u32) {
        self.add(u64::from(i));
    }

    #[inline]
    fn write_u64(&mut self, i: u64) {
        self.add(i);
    }

    #[inline]
    fn write_usize(&mut self, i: usize) {
        self.add(i as u64);
    }

    #[inline]
    fn finish(&self) -> u64 {
        self.hash
    }
}

#[cfg(test)]
mod tests {
    use super::FxHashMap;

    #[test]
    fn maps_find_what_they_hold() {
        let mut m: FxHashMap<String, usize> = FxHashMap::default();
        for i in 0..1000 {
            m.insert(format!("t{i}"), i);
        }
        assert!((0..1000).all(|i| m[&format!("t{i}")] == i));
        assert_eq!(m.get("t1000"), None);
    }
}
