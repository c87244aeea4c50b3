//! Number formatting shared by every front end, so outputs compare bit for bit, and
//! counts in words for their messages ([`counted`]).
//!
//! [`format_f64`] writes the shortest decimal that parses back to the same `f64`,
//! laid out as ECMAScript's `Number.prototype.toString` does (plain decimals for
//! `1e-7 <= |x| < 1e21`, otherwise `1.5e-8` / `1e+21`), except that negative zero
//! is written `-0` so that no bit is lost. Non-finite values are `NaN`,
//! `Infinity` and `-Infinity`, which Rust, Python and JavaScript all parse.
//!
//! ```
//! use animcurve::format_f64;
//! assert_eq!(format_f64(0.1), "0.1");
//! assert_eq!(format_f64(2.0), "2");
//! assert_eq!(format_f64(-1.25e-9), "-1.25e-9");
//! assert_eq!(format_f64(1e21), "1e+21");
//! assert_eq!(format_f64(123456789012345680000.0), "123456789012345680000");
//! assert_eq!(format_f64(f64::NEG_INFINITY), "-Infinity");
//! assert_eq!(format_f64(-0.0), "-0");
//! ```

/// The shortest round-trip decimal for `x`, in JavaScript's layout (see the module docs).
pub fn format_f64(x: f64) -> String {
    let mut out = String::new();
    write_f64(&mut out, x);
    out
}

/// Append [`format_f64`]`(x)` to `out` without allocating a temporary.
pub fn write_f64(out: &mut String, x: f64) {
    if x.is_nan() {
        out.push_str("NaN");
        return;
    }
    if x.is_infinite() {
        out.push_str(if x > 0.0 { "Infinity" } else { "-Infinity" });
        return;
    }
    if x == 0.0 {
        out.push_str(if x.is_sign_negative() { "-0" } else { "0" });
        return;
    }
    // Rust's `{:e}` without a precision prints the shortest round-trip digits.
    let sci = format!("{:e}", x.abs());
    let (mantissa, exp) = sci.split_once('e').unwrap_or((&sci, "0"));
    let exp: i32 = exp.parse().unwrap_or(0);
    let digits: String = mantissa.chars().filter(|c| c.is_ascii_digit()).collect();
    let k = digits.len() as i32; // number of significant digits
    let n = exp + 1; // decimal point position, as in the ECMAScript spec
    if x < 0.0 {
        out.push('-');
    }
    if k <= n && n <= 21 {
        out.push_str(&digits);
        out.extend(std::iter::repeat_n('0', (n - k) as usize));
    } else if 0 < n && n <= 21 {
        out.push_str(&digits[..n as usize]);
        out.push('.');
        out.push_str(&digits[n as usize..]);
    } else if -6 < n && n <= 0 {
        out.push_str("0.");
        out.extend(std::iter::repeat_n('0', (-n) as usize));
        out.push_str(&digits);
    } else {
        out.push_str(&digits[..1]);
        if k > 1 {
            out.push('.');
            out.push_str(&digits[1..]);
        }
        out.push('e');
        out.push(if n > 0 { '+' } else { '-' });
        out.push_str(&(n - 1).abs().to_string());
    }
}

/// A count and its noun, plural unless it is one: `counted(1, "rotation track")` is
/// `"1 rotation track"`, `counted(0, "channel")` `"0 channels"` (nouns taking `-s`).
///
/// ```
/// use animcurve::format::counted;
/// assert_eq!(counted(1, "rotation track"), "1 rotation track");
/// assert_eq!(counted(3, "channel"), "3 channels");
/// assert_eq!(counted(0, "key"), "0 keys");
/// ```
pub fn counted(n: usize, noun: &str) -> String {
    let s = if n == 1 { "" } else { "s" };
    format!("{n} {noun}{s}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_like_javascript_number_to_string() {
        // Expected strings are what ECMAScript's Number::toString gives for these values.
        let table: &[(f64, &str)] = &[
            (1.0, "1"),
            (-2.5, "-2.5"),
            (0.000001, "0.000001"),
            (0.0000001, "1e-7"),
            (1.5e-7, "1.5e-7"),
            (1e20, "100000000000000000000"),
            (1e21, "1e+21"),
            (1.7976931348623157e308, "1.7976931348623157e+308"),
            (5e-324, "5e-324"),
            (0.30000000000000004, "0.30000000000000004"),
            (123.456, "123.456"),
            (f64::NAN, "NaN"),
            (f64::INFINITY, "Infinity"),
        ];
        for &(x, want) in table {
            assert_eq!(format_f64(x), want, "formatting {x:?}");
        }
    }

    #[test]
    fn every_formatted_number_parses_back_to_the_same_bits() {
        let mut state = 0x9E3779B97F4A7C15u64;
        for _ in 0..20_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let x = f64::from_bits(state);
            if !x.is_finite() {
                continue;
            }
            let s = format_f64(x);
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{s}");
        }
    }
}
