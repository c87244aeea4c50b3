//! Any formula given to the expression parser: an error naming a column or a channel,
//! never a panic or a stack overflow; a channel it accepts evaluates anywhere.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    match animcurve::ExpressionChannel::parse(text) {
        Ok(e) => {
            for t in [-1.0, 0.0, 0.5, 2.0, 1e9, f64::NAN, f64::INFINITY] {
                let _ = e.evaluate(t);
            }
        }
        Err(e) => assert!(e.column >= 1 && e.column <= text.chars().count() + 1),
    }
});
