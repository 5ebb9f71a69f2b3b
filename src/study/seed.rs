//! Which study a row belongs to, and each case's own random stream.

use crate::clearance::rng::Xoshiro256;

/// FNV-1a, 64 bits, over the concatenated `parts`: a stable hash (the same on every machine and
/// Rust version, unlike `std`'s `DefaultHasher`), so shards written on different nodes agree.
pub fn fnv1a64(parts: &[&[u8]]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for byte in parts.iter().flat_map(|p| p.iter()) {
        h ^= u64::from(*byte);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The seed of case `index` of a study seeded with `study_seed`: the first draw of the case's
/// own xoshiro256** stream, so it depends on nothing but the two numbers (not on the shard,
/// the thread or the order cases finish in).
pub fn case_seed(study_seed: u64, index: u64) -> u64 {
    Xoshiro256::for_sample(study_seed, index).next_u64()
}

/// A 64-bit value as 16 hex digits (how hashes and seeds are stored: Parquet has no u64 here).
pub fn hex(x: u64) -> String {
    format!("{x:016x}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv_matches_reference_vectors() {
        // Published FNV-1a 64 test vectors (Fowler, Noll, Vo): "" and "a".
        assert_eq!(fnv1a64(&[b""]), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a64(&[b"a"]), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a64(&[b"foo", b"bar"]), fnv1a64(&[b"foobar"]));
    }

    #[test]
    fn seeds_differ_per_case_and_repeat() {
        assert_ne!(case_seed(1, 0), case_seed(1, 1));
        assert_ne!(case_seed(1, 0), case_seed(2, 0));
        assert_eq!(case_seed(7, 42), case_seed(7, 42));
    }
}
