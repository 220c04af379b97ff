//! FNV-1a, 64 bit: the content hashes of the records (`scenario_hash`, the
//! suffix of trajectory file names) and of the primitive files.
//!
//! Two variants, with the same offset basis and prime: [`fnv1a64`] takes the
//! input byte by byte (the standard hash); [`fnv1a64_words`] takes it as
//! little-endian 64-bit words and the last `len % 8` bytes one by one, eight
//! times faster on the large primitive bodies. They agree on inputs shorter
//! than eight bytes and differ otherwise; which one a stored hash used is
//! part of its format (`fnv1a64w:` marks the word variant in primitive files).

const OFFSET_BASIS: u64 = 0xcbf2_9ce4_8422_2325;
const PRIME: u64 = 0x0000_0100_0000_01b3;

/// One step: mix `value` into the running hash `h`. For a fixed `value` the
/// step is a bijection of `h`, so a change confined to one step's input
/// always changes the result.
fn step(h: u64, value: u64) -> u64 {
    (h ^ value).wrapping_mul(PRIME)
}

/// FNV-1a 64 of `bytes`, byte by byte.
///
/// ```
/// assert_eq!(dynoflux_records::fnv::fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
/// ```
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(OFFSET_BASIS, |h, &b| step(h, u64::from(b)))
}

/// [`fnv1a64`] as 16 lower-case hex digits (the form records store).
///
/// ```
/// assert_eq!(dynoflux_records::fnv::fnv1a64_hex(b""), "cbf29ce484222325");
/// ```
pub fn fnv1a64_hex(bytes: &[u8]) -> String {
    format!("{:016x}", fnv1a64(bytes))
}

/// FNV-1a 64 over `bytes` read as little-endian 64-bit words, the last
/// `len % 8` bytes one by one.
///
/// ```
/// use dynoflux_records::fnv::{fnv1a64, fnv1a64_words};
/// assert_eq!(fnv1a64_words(b"foobar"), fnv1a64(b"foobar"), "below eight bytes the two agree");
/// assert_ne!(fnv1a64_words(b"foobarbaz"), fnv1a64(b"foobarbaz"));
/// ```
pub fn fnv1a64_words(bytes: &[u8]) -> u64 {
    let (words, tail) = bytes.as_chunks::<8>();
    let h = words.iter().fold(OFFSET_BASIS, |h, w| step(h, u64::from_le_bytes(*w)));
    tail.iter().fold(h, |h, &b| step(h, u64::from(b)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn byte_variant_matches_published_test_vectors() {
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x8594_4171_f739_67e8);
    }

    #[test]
    fn every_single_bit_flip_changes_the_word_hash() {
        let data: Vec<u8> = (0..37u8).map(|i| i.wrapping_mul(31)).collect();
        let h = fnv1a64_words(&data);
        for i in 0..data.len() {
            for bit in 0..8 {
                let mut d = data.clone();
                d[i] ^= 1 << bit;
                assert_ne!(fnv1a64_words(&d), h, "byte {i} bit {bit}");
            }
        }
    }
}
