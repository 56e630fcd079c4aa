//! The store's key: a 64-bit FNV-1a hash ([`crate::numerics::hash::fnv1a`]) over a
//! canonical byte encoding of a run's inputs.

use crate::numerics::hash::fnv1a;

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
    }
}
