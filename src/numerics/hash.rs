//! Stable hashes and seeds: the 64-bit FNV-1a hash (of a canonical byte encoding, a
//! store's key), and SplitMix64 mixing for deterministic seeds and counter-based
//! uniforms. Both are fixed algorithms, identical on every platform.

/// FNV-1a, 64 bit (Fowler, Noll, Vo): offset basis `0xcbf29ce484222325`, prime
/// `0x100000001b3`, over `bytes`.
///
/// ```
/// use jkrdem::numerics::hash::fnv1a;
/// assert_eq!(fnv1a(b""), 0xcbf29ce484222325);
/// assert_eq!(fnv1a(b"a"), 0xaf63dc4c8601ec8c);
/// ```
pub fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The SplitMix64 output function (Steele, Lea & Flood 2014) applied to `x`: a
/// bijective 64-bit mixer.
pub fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A seed derived from `seed` and a sequence of counters: `splitmix64` folded over them.
pub fn derive(seed: u64, counters: &[u64]) -> u64 {
    counters.iter().fold(splitmix64(seed), |h, &c| splitmix64(h ^ splitmix64(c)))
}

/// A uniform number in the open interval (0, 1) from 64 random bits: `(top 52 bits + 1/2) / 2^52`
/// (exactly representable, so never 0 or 1).
pub fn unit(bits: u64) -> f64 {
    ((bits >> 12) as f64 + 0.5) * (1.0 / (1u64 << 52) as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix64_matches_the_reference_stream() {
        // The first two outputs of SplitMix64 seeded with 0 (Vigna's reference code):
        // state += golden gamma before each mix.
        assert_eq!(splitmix64(0), 0xe220_a839_7b1d_cdaf);
        assert_eq!(splitmix64(0x9e37_79b9_7f4a_7c15), 0x6e78_9e6a_a1b9_65f4);
        assert_eq!(derive(5, &[]), splitmix64(5));
        assert_ne!(derive(5, &[1, 2]), derive(5, &[2, 1]));
    }

    #[test]
    fn unit_stays_inside_the_open_interval() {
        assert_eq!(unit(0), 0.5 / (1u64 << 52) as f64);
        assert!(unit(u64::MAX) < 1.0);
        assert_eq!(unit(1 << 63), 0.5 + 0.5 / (1u64 << 52) as f64);
        assert_eq!(fnv1a(b"foobar"), 0x85944171f73967e8);
    }
}
