//! Numbers in error messages.

/// A number as a reader wants it in an error: plain, or in exponent form when it is huge or
/// tiny (`1e300`, not three hundred digits). Shared by the input checks of every crate.
pub fn compact_number(v: f64) -> String {
    if v != 0.0 && v.is_finite() && (v.abs() >= 1e6 || v.abs() < 1e-3) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

#[cfg(test)]
mod tests {
    use super::compact_number;

    #[test]
    fn plain_unless_huge_or_tiny() {
        assert_eq!(compact_number(4.25), "4.25");
        assert_eq!(compact_number(0.0), "0");
        assert_eq!(compact_number(1e300), "1e300");
        assert_eq!(compact_number(-2.5e-7), "-2.5e-7");
        assert_eq!(compact_number(f64::NAN), "NaN");
    }
}
