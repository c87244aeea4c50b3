//! Channels built from arbitrary numbers (every rule, weighted handles or none), evaluated
//! at arbitrary times with every query and search: never a panic or hang, keys hit
//! exactly, searches agree.
#![no_main]
use animcurve::{Channel, Cursor, Extrapolation, Key, Query, SpanSearch, TangentRule};
use libfuzzer_sys::fuzz_target;

fn f(bytes: &[u8]) -> f64 {
    let mut b = [0u8; 8];
    b[..bytes.len().min(8)].copy_from_slice(&bytes[..bytes.len().min(8)]);
    f64::from_le_bytes(b)
}

fuzz_target!(|data: &[u8]| {
    if data.len() < 3 {
        return;
    }
    let modes = Extrapolation::ALL;
    let (before, after) = (modes[data[0] as usize % 5], modes[data[1] as usize % 5]);
    let n_keys = (data[2] % 12) as usize;
    let mut chunks = data[3..].chunks(18);
    let mut keys = Vec::new();
    for _ in 0..n_keys {
        let Some(c) = chunks.next() else { break };
        if c.len() < 18 {
            break;
        }
        let rules = TangentRule::ALL.len();
        let rule_in = TangentRule::ALL[c[16] as usize % rules];
        let rule_out = TangentRule::ALL[c[17] as usize % rules];
        let rule_in = if rule_in == TangentRule::Step {
            TangentRule::Flat
        } else {
            rule_in
        };
        // A handle length in tenths of a second, or none (the Hermite third), per side.
        let weight = |b: u8| (b >= 128).then(|| f64::from(b % 32) * 0.1);
        keys.push(Key {
            time: f(&c[..8]),
            value: f(&c[8..16]),
            tangent_in: 0.5,
            tangent_out: -0.5,
            rule_in,
            rule_out,
            weight_in: weight(c[16]),
            weight_out: weight(c[17]),
        });
    }
    let Ok(ch) = Channel::from_keys(keys) else { return };
    let ch = ch.with_extrapolation(before, after);
    let mut cursor = Cursor::default();
    for c in chunks {
        let t = f(c);
        let v = ch.evaluate(t);
        assert_eq!(ch.evaluate_with(t, &mut cursor).to_bits(), v.to_bits());
        if !t.is_nan() && ch.key_range().is_some_and(|(a, b)| t >= a && t <= b) {
            assert_eq!(ch.evaluate_searching(t, SpanSearch::Binary).to_bits(), v.to_bits());
            assert_eq!(ch.evaluate_searching(t, SpanSearch::Grid).to_bits(), v.to_bits());
        }
        for q in [Query::ValueLeft, Query::Derivative, Query::DerivativeLeft] {
            let _ = ch.sample(t, q, &mut cursor);
        }
    }
    for k in ch.keys() {
        let later = ch.keys().iter().rev().find(|o| o.time == k.time).unwrap();
        assert_eq!(ch.evaluate(k.time).to_bits(), later.value.to_bits());
    }
});
