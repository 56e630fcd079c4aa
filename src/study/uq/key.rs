//! Stable keys and seeds: a 64-bit FNV-1a hash over a canonical byte encoding of a
//! run's inputs (the store's key), and SplitMix64 mixing for deterministic seeds and
//! counter-based uniforms. Both are fixed algorithms, identical on every platform.

/// FNV-1a, 64 bit (Fowler, Noll, Vo): offset basis `0xcbf29ce484222325`, prime
/// `0x100000001b3`, over `bytes`.
///
/// ```
/// use jkrdem::study::uq::key::fnv1a;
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

/// The store key of one run: FNV-1a over `fingerprint`, then for each parameter its
/// name and the IEEE-754 bits of its value (little endian), then the scene seed.
pub fn run_key(fingerprint: &str, names: &[String], values: &[f64], seed: u64) -> u64 {
    let mut buf = Vec::with_capacity(fingerprint.len() + 32 * names.len() + 8);
    buf.extend_from_slice(fingerprint.as_bytes());
    for (n, v) in names.iter().zip(values) {
        buf.push(0);
        buf.extend_from_slice(n.as_bytes());
        buf.push(b'=');
        buf.extend_from_slice(&v.to_bits().to_le_bytes());
    }
    buf.push(0);
    buf.extend_from_slice(&seed.to_le_bytes());
    fnv1a(&buf)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_change_with_every_input() {
        let names = vec!["a".to_string()];
        let k = run_key("scene", &names, &[1.0], 7);
        assert_ne!(k, run_key("scene2", &names, &[1.0], 7));
        assert_ne!(k, run_key("scene", &names, &[1.0000000000000002], 7));
        assert_ne!(k, run_key("scene", &names, &[1.0], 8));
        assert_eq!(k, run_key("scene", &names, &[1.0], 7));
        let u = unit(0);
        assert!(u > 0.0 && unit(u64::MAX) < 1.0);
    }
}
