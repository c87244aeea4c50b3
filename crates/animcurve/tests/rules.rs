//! Tangent rules, spans and key edits, with expected values worked out by hand.

use animcurve::{Channel, ChannelError, Key, Span, TangentRule};
use TangentRule::*;

/// The Hermite basis form of a span (independent of the power form the crate uses).
fn hermite_basis(t0: f64, p0: f64, v0: f64, t1: f64, p1: f64, v1: f64, t: f64) -> f64 {
    let d = t1 - t0;
    let u = (t - t0) / d;
    let (u2, u3) = (u * u, u * u * u);
    (2.0 * u3 - 3.0 * u2 + 1.0) * p0 + (u3 - 2.0 * u2 + u) * d * v0 + (-2.0 * u3 + 3.0 * u2) * p1 + (u3 - u2) * d * v1
}

fn three_keys(points: [(f64, f64); 3], rule: TangentRule) -> Channel {
    Channel::from_keys(points.map(|(t, v)| Key::new(t, v).rules(rule, rule))).unwrap()
}

#[test]
fn interior_key_slopes_follow_each_rule() {
    // Keys (0,0), (1,2), (3,3): secant before 2, after 0.5, smooth (3-0)/(3-0) = 1.
    let pts = [(0.0, 0.0), (1.0, 2.0), (3.0, 3.0)];
    let table = [
        (Flat, 0.0, 0.0),
        (Linear, 2.0, 0.5),
        (Smooth, 1.0, 1.0),
        (Mean, 1.25, 1.25),
        (Clamped, 1.0, 1.0), // 1 is inside 3 * min(2, 0.5) = 1.5
    ];
    for (rule, want_in, want_out) in table {
        let k = three_keys(pts, rule).keys()[1];
        assert_eq!((k.tangent_in, k.tangent_out), (want_in, want_out), "{rule}");
    }
}

#[test]
fn clamped_limits_overshooting_slopes() {
    // (secants before, after) -> expected slope, all worked by hand.
    let cases = [
        // rising then steeply rising: smooth 10/1.1, limited to 3 * 1
        ([(0.0, 0.0), (1.0, 1.0), (1.1, 10.0)], 3.0),
        // a peak: the secants differ in sign
        ([(0.0, 0.0), (1.0, 1.0), (2.0, 0.0)], 0.0),
        // a plateau on one side
        ([(0.0, 1.0), (1.0, 1.0), (2.0, 3.0)], 0.0),
        // falling: smooth -1, limit 3 * 0.5 = 1.5, kept
        ([(0.0, 2.0), (1.0, 1.5), (2.0, 0.0)], -1.0),
    ];
    for (pts, want) in cases {
        let k = three_keys(pts, Clamped).keys()[1];
        assert_eq!((k.tangent_in, k.tangent_out), (want, want), "{pts:?}");
    }
}

#[test]
fn end_keys_use_the_one_span_that_exists() {
    let pts = [(0.0, 0.0), (1.0, 2.0), (3.0, 3.0)];
    for rule in [Linear, Smooth, Mean, Clamped] {
        let ch = three_keys(pts, rule);
        let (first, last) = (ch.keys()[0], ch.keys()[2]);
        assert_eq!((first.tangent_in, first.tangent_out), (2.0, 2.0), "{rule} first");
        assert_eq!((last.tangent_in, last.tangent_out), (0.5, 0.5), "{rule} last");
    }
    let flat = three_keys(pts, Flat);
    assert_eq!(flat.keys()[0].tangent_out, 0.0);
}

#[test]
fn a_key_alone_has_slope_zero_except_fixed() {
    for rule in [Flat, Linear, Smooth, Clamped, Mean] {
        let ch = Channel::from_keys([Key::new(1.0, 4.0).rules(rule, rule)]).unwrap();
        assert_eq!(
            (ch.keys()[0].tangent_in, ch.keys()[0].tangent_out),
            (0.0, 0.0),
            "{rule}"
        );
    }
    let fixed = Channel::from_keys([Key::fixed(1.0, 4.0, 0.5, -2.0)]).unwrap();
    assert_eq!((fixed.keys()[0].tangent_in, fixed.keys()[0].tangent_out), (0.5, -2.0));
}

#[test]
fn the_keys_of_a_jump_end_one_part_and_start_the_next() {
    // (0,0) (1,1) | (1,5) (2,5): the first key at t=1 ends the rising part, the second starts the flat one.
    let ch = Channel::from_keys([(0.0, 0.0), (1.0, 1.0), (1.0, 5.0), (2.0, 5.0)].map(|(t, v)| Key::new(t, v))).unwrap();
    let k = ch.keys();
    assert_eq!((k[1].tangent_in, k[1].tangent_out), (1.0, 1.0));
    assert_eq!((k[2].tangent_in, k[2].tangent_out), (0.0, 0.0));
    assert_eq!(ch.evaluate(1.0), 5.0, "right-continuous: the later key");
    assert_eq!(ch.evaluate_left(1.0), 1.0, "the limit from the left: the earlier key");
    assert_eq!(
        ch.evaluate(0.5),
        0.5,
        "the part before is a straight line (smooth = secant)"
    );
}

#[test]
fn step_holds_the_value_until_the_next_key() {
    let ch = Channel::from_keys([Key::new(0.0, 1.0).rules(Flat, Step), Key::new(2.0, 3.0)]).unwrap();
    assert_eq!(ch.spans()[0], Span::constant(1.0));
    for (t, want) in [(0.0, 1.0), (1.0, 1.0), (1.999, 1.0), (2.0, 3.0)] {
        assert_eq!(ch.evaluate(t), want, "t={t}");
    }
    assert_eq!(ch.evaluate_left(2.0), 1.0);
    assert_eq!(ch.derivative(1.0), 0.0);
}

#[test]
fn spans_match_the_hermite_basis_by_hand() {
    // p0=0, p1=1, flat tangents over D=2: smoothstep. u=0.25 -> 3u^2 - 2u^3 = 0.15625.
    let flat = Channel::from_keys([
        Key::new(0.0, 0.0).rules(Flat, Flat),
        Key::new(2.0, 1.0).rules(Flat, Flat),
    ])
    .unwrap();
    assert_eq!(flat.evaluate(0.5), 0.15625);
    assert_eq!(flat.evaluate(1.0), 0.5);
    // The course's sample.anim channel 0, span 3: (0.75, 0.25, linear out) to (1.1, 0.4, fixed in 13.7).
    let ch = Channel::from_keys([
        Key::new(0.75, 0.25).rules(Linear, Linear),
        Key::fixed(1.1, 0.4, 13.7, -0.22),
    ])
    .unwrap();
    let v0 = (0.4 - 0.25) / (1.1 - 0.75);
    for t in [0.8, 0.925, 1.05] {
        let want = hermite_basis(0.75, 0.25, v0, 1.1, 0.4, 13.7, t);
        assert!((ch.evaluate(t) - want).abs() < 1e-12, "t={t}");
    }
    // At the span's midpoint the basis weights are 1/2, 1/8, 1/2, -1/8.
    let mid = 0.5 * 0.25 + 0.125 * 0.35 * v0 + 0.5 * 0.4 - 0.125 * 0.35 * 13.7;
    assert!((ch.evaluate(0.925) - mid).abs() < 1e-12);
}

#[test]
fn a_key_value_is_returned_bit_exactly() {
    let values = [0.1, -0.0, 1e-300, 12345.678, -7.25];
    let keys = values
        .iter()
        .enumerate()
        .map(|(i, &v)| Key::new(i as f64 * 0.3 + 1e6, v));
    let ch = Channel::from_keys(keys).unwrap();
    for k in ch.keys() {
        assert_eq!(ch.evaluate(k.time).to_bits(), k.value.to_bits());
    }
}

#[test]
fn invalid_keys_are_refused_with_evidence() {
    let cases: Vec<(Vec<Key>, &str)> = vec![
        (
            vec![Key::new(f64::NAN, 0.0)],
            "key 0: time must be a finite number, found NaN",
        ),
        (
            vec![Key::new(0.0, 1.0), Key::new(1.0, f64::INFINITY)],
            "key 1: value must be a finite number, found inf",
        ),
        (
            vec![Key::fixed(0.0, 0.0, f64::NAN, 0.0)],
            "key 0: tangent in must be a finite number, found NaN",
        ),
        (
            vec![Key::new(0.0, 0.0).rules(Step, Flat)],
            "key 0: 'step' is an outgoing rule only (it holds the value until the next key)",
        ),
        (
            vec![Key::new(2.0, 0.0), Key::new(2.0, 1.0), Key::new(2.0, 2.0)],
            "three keys at t=2: at most two keys (a jump) may share a time",
        ),
    ];
    for (keys, want) in cases {
        assert_eq!(Channel::from_keys(keys).unwrap_err().to_string(), want);
    }
}

#[test]
fn building_sorts_and_keeps_the_order_of_equal_times() {
    let ch = Channel::from_keys([
        Key::new(2.0, 2.0),
        Key::new(1.0, 10.0),
        Key::new(0.0, 0.0),
        Key::new(1.0, 20.0),
    ])
    .unwrap();
    let got: Vec<(f64, f64)> = ch.keys().iter().map(|k| (k.time, k.value)).collect();
    assert_eq!(got, [(0.0, 0.0), (1.0, 10.0), (1.0, 20.0), (2.0, 2.0)]);
}

#[test]
fn a_time_edit_that_passes_a_neighbour_names_both_keys() {
    let mut ch = Channel::from_keys([(0.0, 0.0), (1.0, 1.0), (2.0, 0.0)].map(|(t, v)| Key::new(t, v))).unwrap();
    let err = ch.set_time(1, 2.5).unwrap_err();
    assert_eq!(
        err,
        ChannelError::WouldPass {
            index: 1,
            time: 1.0,
            new_time: 2.5,
            neighbour: 2,
            neighbour_time: 2.0
        }
    );
    assert_eq!(
        err.to_string(),
        "key 1 at t=1 would pass key 2 at t=2 (moving to t=2.5); use move_key to re-sort"
    );
    assert!(matches!(
        ch.set_time(1, -1.0),
        Err(ChannelError::WouldPass { neighbour: 0, .. })
    ));
    assert_eq!(ch.keys()[1].time, 1.0, "a refused edit changes nothing");
    // Landing on a neighbour's time makes a jump; a third key there is refused.
    ch.set_time(1, 2.0).unwrap();
    assert_eq!(ch.evaluate(2.0), 0.0);
    assert_eq!(ch.evaluate_left(2.0), 1.0);
    ch.insert_key(Key::new(0.0, 3.0)).unwrap();
    assert_eq!(ch.keys().len(), 4);
    assert_eq!(
        ch.set_time(2, 0.0).unwrap_err(),
        ChannelError::ThreeKeysAtTime { time: 0.0 }
    );
}

#[test]
fn move_key_re_sorts_and_a_refused_move_changes_nothing() {
    let mut ch = Channel::from_keys([(0.0, 0.0), (1.0, 1.0), (2.0, 4.0)].map(|(t, v)| Key::new(t, v))).unwrap();
    let i = ch.move_key(0, 1.5).unwrap();
    assert_eq!(i, 1);
    let times: Vec<f64> = ch.keys().iter().map(|k| k.time).collect();
    assert_eq!(times, [1.0, 1.5, 2.0]);
    ch.insert_key(Key::new(2.0, 9.0)).unwrap();
    let before = ch.clone();
    assert!(ch.move_key(0, 2.0).is_err());
    assert_eq!(ch, before);
}

#[test]
fn a_refused_move_of_a_jumps_first_key_keeps_the_jump_in_order() {
    // Keys 1 and 2 are a jump at t=1 (1 then 5); t=2 is a jump already, so moving key 1
    // there is refused. Removing it and putting it back would land it after its twin.
    let keys = [(0.0, 0.0), (1.0, 1.0), (1.0, 5.0), (2.0, 2.0), (2.0, 9.0)].map(|(t, v)| Key::new(t, v));
    let mut ch = Channel::from_keys(keys).unwrap();
    let before = ch.clone();
    assert_eq!(ch.move_key(1, 2.0), Err(ChannelError::ThreeKeysAtTime { time: 2.0 }));
    assert_eq!(ch, before);
    assert_eq!(ch.evaluate_left(1.0), before.evaluate_left(1.0));
    assert_eq!(ch.keys()[1].value, 1.0);
}

#[test]
fn edits_refuse_missing_keys_and_bad_numbers() {
    let mut ch = Channel::from_keys([Key::new(0.0, 0.0)]).unwrap();
    assert_eq!(
        ch.remove_key(3).unwrap_err().to_string(),
        "no key 3: the channel has 1 key"
    );
    assert!(ch.set_value(0, f64::NAN).is_err());
    assert!(ch.set_time(0, f64::INFINITY).is_err());
    assert!(ch.set_rules(0, Step, Flat).is_err());
    assert!(ch.set_tangents(0, 1.0, f64::NAN).is_err());
    assert_eq!(ch.keys()[0], Key::new(0.0, 0.0));
}

#[test]
fn edits_recompute_neighbouring_tangents() {
    let mut ch = Channel::from_keys([(0.0, 0.0), (1.0, 1.0), (2.0, 2.0)].map(|(t, v)| Key::new(t, v))).unwrap();
    assert_eq!(ch.keys()[1].tangent_out, 1.0);
    ch.set_value(2, 4.0).unwrap(); // smooth at key 1 becomes (4 - 0) / 2 = 2
    assert_eq!(ch.keys()[1].tangent_in, 2.0);
    ch.set_tangents(1, 0.0, 0.0).unwrap();
    assert_eq!(ch.keys()[1].rule_in, Fixed);
    assert_eq!(ch.evaluate(0.5), hermite_basis(0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.5));
    ch.remove_key(1).unwrap(); // two keys left: smooth = secant 2
    assert_eq!(ch.keys()[0].tangent_out, 2.0);
    assert_eq!(ch.evaluate(1.0), 2.0);
}

#[test]
fn empty_channel_evaluates_to_zero() {
    let ch = Channel::new();
    for t in [f64::NAN, -1.0, 0.0, 1e9, f64::INFINITY] {
        assert_eq!(ch.evaluate(t), 0.0);
        assert_eq!(ch.derivative(t), 0.0);
    }
}

#[test]
fn searches_agree_on_crowded_and_sparse_key_spacing() {
    // 600 keys in the first millisecond and a few far away: one grid bucket holds
    // almost every key, so the grid must fall back to bisection inside it.
    let mut keys: Vec<Key> = (0..600).map(|i| Key::new(i as f64 * 1e-6, (i % 7) as f64)).collect();
    keys.extend([Key::new(10.0, 1.0), Key::new(500.0, 2.0), Key::new(1000.0, 3.0)]);
    let ch = Channel::from_keys(keys).unwrap();
    let mut cursor = animcurve::Cursor::default();
    for i in 0..20_000 {
        let t = if i % 2 == 0 { i as f64 * 3e-8 } else { i as f64 * 0.05 };
        let want = ch.evaluate_searching(t, animcurve::SpanSearch::Binary);
        assert_eq!(
            ch.evaluate_searching(t, animcurve::SpanSearch::Grid).to_bits(),
            want.to_bits(),
            "t={t}"
        );
        assert_eq!(ch.evaluate_with(t, &mut cursor).to_bits(), want.to_bits(), "t={t}");
    }
}
