//! Helpers shared by the integration tests.

/// Bytes from a hex string with spaces (`"FA FB 03 00 00 00"`).
pub(crate) fn hex(s: &str) -> Vec<u8> {
    s.split_whitespace()
        .map(|b| u8::from_str_radix(b, 16).expect("test vector is valid hex"))
        .collect()
}
