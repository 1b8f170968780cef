//! Helpers shared by the text formats (OBJ, OFF, ASCII PLY): lines and numbers.

use std::fmt::Write as _;

/// Appends `x` in the shortest form that parses back to the same `f64` bits.
///
/// Rust's `Display` and `LowerExp` for floats both print the shortest round-trip digits;
/// `Display` never uses an exponent, which would spell `1e-300` with 300 zeros, so very large
/// and very small magnitudes use `LowerExp` instead.
pub(super) fn push_f64(out: &mut String, x: f64) {
    let a = x.abs();
    // Writing to a String cannot fail.
    let _ = if a == 0.0 || (1e-5..1e16).contains(&a) {
        write!(out, "{x}")
    } else {
        write!(out, "{x:e}")
    };
}

/// The lines of a text file as `(1-based line number, line without its end-of-line)`.
/// Bytes that are not UTF-8 are replaced, which only matters inside comments and names.
pub(super) fn lines(bytes: &[u8]) -> impl Iterator<Item = (usize, std::borrow::Cow<'_, str>)> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    bytes.split(|&b| b == b'\n').enumerate().map(|(i, line)| {
        (
            i + 1,
            String::from_utf8_lossy(line.strip_suffix(b"\r").unwrap_or(line)),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shortest_round_trip() {
        for x in [
            0.0,
            -0.0,
            1.0,
            0.1,
            -2.5e-7,
            1e300,
            f64::MIN_POSITIVE,
            5e-324,
            123456.789,
            1e16,
        ] {
            let mut s = String::new();
            push_f64(&mut s, x);
            let back: f64 = s.parse().unwrap();
            assert_eq!(back.to_bits(), x.to_bits(), "{x} -> {s}");
            assert!(s.len() <= 24, "{s}");
        }
    }
}
