//! Loops at in-range speed: a cursor that remembers its cycled copy gives the numbers a
//! cold evaluation gives, bit for bit, for every extrapolation mode, playing forwards and
//! backwards at steady rates (through many copies and across seams), with jumps and
//! steps among the keys, one call at a time and in batches.

use animcurve::{Channel, Cursor, Extrapolation, Key, TangentRule};
use proptest::prelude::*;

fn channel(keys: &[(f64, f64, bool)], before: Extrapolation, after: Extrapolation) -> Channel {
    shifted_channel(keys, 0.0, before, after)
}

/// [`channel`] with its first key at `first` (away from 0, `T1 - T0` is often inexact:
/// then a cursor's remembered frame must leave the first or last span to the full test).
fn shifted_channel(keys: &[(f64, f64, bool)], first: f64, before: Extrapolation, after: Extrapolation) -> Channel {
    let mut t = first;
    let mut list = Vec::new();
    for (i, &(gap, value, step)) in keys.iter().enumerate() {
        // A zero gap after the first key makes a jump (two keys at one time).
        if i > 0 {
            t += gap;
        }
        let out = if step { TangentRule::Step } else { TangentRule::Smooth };
        list.push(Key::with_rules(t, value, TangentRule::Smooth, out));
    }
    // At most two keys at one time.
    list.dedup_by(|a, b| a.time == b.time && a.value == b.value);
    let mut kept: Vec<Key> = Vec::new();
    for k in list {
        let same = kept.iter().rev().take_while(|p| p.time == k.time).count();
        if same < 2 {
            kept.push(k);
        }
    }
    Channel::from_keys(kept).unwrap().with_extrapolation(before, after)
}

/// The same keys with handles weighted (Bezier spans, some long enough for the
/// anti-regression to shorten them), but for keys 2-3, 6-7, ...: the span between two of
/// those stays a Hermite in a weighted channel.
fn with_weights(ch: &Channel) -> Channel {
    let keys = ch.keys().iter().enumerate().map(|(i, k)| {
        let w = 0.02 + 0.05 * (i % 3) as f64;
        if (i / 2) % 2 == 1 {
            k.weights(None, None)
        } else {
            k.weights(Some(w), Some(1.5 * w))
        }
    });
    Channel::from_keys(keys)
        .unwrap()
        .with_extrapolation(ch.before(), ch.after())
}

fn mode() -> impl Strategy<Value = Extrapolation> {
    prop::sample::select(Extrapolation::ALL.to_vec())
}

fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, .. ProptestConfig::default() })]

    #[test]
    fn a_cursor_through_copies_gives_the_cold_numbers(
        keys in prop::collection::vec((prop_oneof![Just(0.0), 0.01f64..0.7], -3.0f64..3.0, prop::bool::weighted(0.2)), 2..12),
        before in mode(),
        after in mode(),
        start in -40.0f64..40.0,
        rate in prop_oneof![-0.31f64..0.31, Just(1.0 / 60.0), Just(-1.0 / 60.0), Just(0.1), Just(0.25)],
        count in 50usize..400,
        first in prop_oneof![Just(0.0), -30.0f64..30.0],
        weighted in prop::bool::weighted(0.25),
    ) {
        let ch = shifted_channel(&keys, first, before, after);
        let ch = if weighted { with_weights(&ch) } else { ch };
        let (t0, t1) = ch.key_range().unwrap();
        // Steady play, with some times exactly on seams and keys of later copies, and an
        // ulp or two either side of the seams (where the remainder is about 0 or the period).
        let period = t1 - t0;
        let mut times: Vec<f64> = (0..count).map(|i| start + first + i as f64 * rate).collect();
        for k in -3..4 {
            let seam = t1 + k as f64 * period;
            times.extend([seam, seam.next_up(), seam.next_down(), seam.next_up().next_up(), seam.next_down().next_down()]);
            times.push(t0 + k as f64 * period + ch.keys()[ch.len() / 2].time - t0);
        }
        let mut cursor = Cursor::default();
        for &t in &times {
            let (hot, cold) = (ch.evaluate_with(t, &mut cursor), ch.evaluate(t));
            prop_assert!(same(hot, cold), "{before}/{after} at t={t}: {hot} vs {cold}");
        }
        let mut batch = vec![0.0; times.len()];
        ch.evaluate_many_with(&times, &mut batch, &mut Cursor::default());
        for (&t, &v) in times.iter().zip(&batch) {
            prop_assert!(same(v, ch.evaluate(t)), "batch {before}/{after} at t={t}: {v} vs {}", ch.evaluate(t));
        }
    }
}

#[test]
fn far_copies_and_edits_keep_the_cursor_honest() {
    let mut ch = channel(
        &[
            (0.0, 0.0, false),
            (0.3, 1.0, false),
            (0.4, -0.5, true),
            (0.3, 2.0, false),
        ],
        Extrapolation::CycleOffset,
        Extrapolation::Bounce,
    );
    let mut cursor = Cursor::default();
    for &t in &[
        1e6 + 0.123,
        1e6 + 0.124,
        -1e7 - 0.5,
        -1e7 - 0.49,
        5e8 + 0.01,
        5e8 + 0.02,
    ] {
        assert!(same(ch.evaluate_with(t, &mut cursor), ch.evaluate(t)), "t={t}");
    }
    // An edit that keeps the period but changes the end value: the cached copy's offset
    // follows the channel (cycle_offset after now).
    ch.set_extrapolation(Extrapolation::CycleOffset, Extrapolation::CycleOffset);
    let t = 3.37;
    assert!(same(ch.evaluate_with(t, &mut cursor), ch.evaluate(t)));
    ch.set_value(3, 5.0).unwrap();
    assert!(same(ch.evaluate_with(t + 0.01, &mut cursor), ch.evaluate(t + 0.01)));
    // A time edit changes the period: the cursor notices.
    ch.set_time(3, 1.5).unwrap();
    assert!(same(ch.evaluate_with(t + 0.02, &mut cursor), ch.evaluate(t + 0.02)));
}

#[test]
fn a_cursor_moved_to_another_channel_forgets_its_frame() {
    // Two channels with the same keys and period, one cycling and one bouncing: a cursor
    // that played a copy of one and then plays the other must give the other's numbers
    // (its remembered frame was made for the first), and so after an edit of the modes.
    let keys = [
        (0.0, 0.0, false),
        (0.3, 1.0, false),
        (0.4, -0.5, false),
        (0.3, 2.0, false),
    ];
    let cycle = shifted_channel(&keys, 0.37, Extrapolation::Cycle, Extrapolation::Cycle);
    let mut bounce = shifted_channel(&keys, 0.37, Extrapolation::Bounce, Extrapolation::Bounce);
    let mut cursor = Cursor::default();
    // Copy 4 after the range: a cycle's copy forwards, a bounce's mirrored.
    let times: Vec<f64> = (0..40).map(|i| 5.5 + i as f64 / 60.0).collect();
    for &t in &times {
        assert!(
            same(cycle.evaluate_with(t, &mut cursor), cycle.evaluate(t)),
            "cycle t={t}"
        );
    }
    for &t in &times {
        let (hot, cold) = (bounce.evaluate_with(t, &mut cursor), bounce.evaluate(t));
        assert!(same(hot, cold), "bounce t={t}: {hot} vs {cold}");
    }
    assert!(times.iter().all(|&t| cycle.evaluate(t) != bounce.evaluate(t)));
    bounce.set_extrapolation(Extrapolation::CycleOffset, Extrapolation::CycleOffset);
    for &t in &times {
        let (hot, cold) = (bounce.evaluate_with(t, &mut cursor), bounce.evaluate(t));
        assert!(same(hot, cold), "cycle_offset t={t}: {hot} vs {cold}");
    }
    // Times no copy holds, with the frame remembered: what a cold evaluation gives.
    for t in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e300, -1e300] {
        let mut cursor = Cursor::default();
        for &s in &times {
            bounce.evaluate_with(s, &mut cursor);
        }
        let (hot, cold) = (bounce.evaluate_with(t, &mut cursor), bounce.evaluate(t));
        assert!(same(hot, cold), "t={t}: {hot} vs {cold}");
    }
    // Clones and rebuilt channels still compare equal (the frame's stamp is not content).
    assert_eq!(
        cycle,
        shifted_channel(&keys, 0.37, Extrapolation::Cycle, Extrapolation::Cycle)
    );
}

#[test]
fn a_remembered_frame_keeps_away_from_seams_an_inexact_period_moves() {
    // With `D = T1 - T0` rounded, `T1 - D` may be above `T0` (or `T0 + D` below `T1`): a
    // time on a copy's seam then gives, by the copy's frame, a local time an ulp inside
    // the range, not the next copy's end. Played up to and onto every seam in every
    // cycling mode, in both directions, the cursor must still give the cold numbers.
    let mut inexact = 0;
    for i in 0..40 {
        let t0 = 0.05 + 0.0371 * i as f64;
        let t1 = 60.0 + 7.3 * i as f64;
        let d = t1 - t0;
        if t1 - d == t0 && t0 + d == t1 {
            continue;
        }
        inexact += 1;
        let keys = [
            Key::new(t0, 0.5),
            Key::new(t0 + 0.3 * d, -1.0),
            Key::new(t0 + 0.7 * d, 2.0),
            Key::new(t1, 1.5),
        ];
        for mode in [Extrapolation::Cycle, Extrapolation::CycleOffset, Extrapolation::Bounce] {
            let ch = Channel::from_keys(keys).unwrap().with_extrapolation(mode, mode);
            for k in -4i32..5 {
                let seam = if k >= 0 { t1 + k as f64 * d } else { t0 + k as f64 * d };
                for direction in [1.0, -1.0] {
                    let mut cursor = Cursor::default();
                    // Steady play towards the seam from a third of a copy away, then the
                    // last ulps and the seam itself.
                    let mut times: Vec<f64> = (0..20)
                        .map(|j| seam - direction * d / 3.0 * (1.0 - j as f64 / 20.0))
                        .collect();
                    let mut t = seam;
                    let mut near = Vec::new();
                    for _ in 0..4 {
                        near.push(t);
                        t = if direction > 0.0 { t.next_down() } else { t.next_up() };
                    }
                    times.extend(near.into_iter().rev());
                    for &t in &times {
                        let (hot, cold) = (ch.evaluate_with(t, &mut cursor), ch.evaluate(t));
                        assert!(same(hot, cold), "{mode} [{t0}, {t1}] at t={t}: {hot} vs {cold}");
                    }
                }
            }
        }
    }
    assert!(inexact >= 10, "only {inexact} ranges with an inexact period");
}

#[test]
fn a_key_of_minus_zero_keeps_its_sign_in_every_copy() {
    // A copy without an offset adds none: a key's -0.0 stays -0.0 (adding +0.0 would
    // not), on the memo's path (a time on the middle key of a remembered copy) as on the
    // cold one.
    for mode in [Extrapolation::Cycle, Extrapolation::Bounce, Extrapolation::CycleOffset] {
        let ch = Channel::from_keys([Key::new(0.0, 1.0), Key::new(1.0, -0.0), Key::new(2.0, 1.0)])
            .unwrap()
            .with_extrapolation(mode, mode);
        let mut cursor = Cursor::default();
        for t in [2.5, 3.0, 6.5, 7.0, -1.5, -1.0, -5.5, -5.0] {
            let (hot, cold) = (ch.evaluate_with(t, &mut cursor), ch.evaluate(t));
            assert!(same(hot, cold), "{mode} at t={t}: {hot:?} vs {cold:?}");
            if t.fract() == 0.0 {
                assert!(cold == 0.0 && cold.is_sign_negative(), "{mode} at t={t}: {cold:?}");
            }
        }
    }
}

#[test]
fn a_mirrored_copy_in_a_batch_takes_left_limits_on_its_keys() {
    // A jump at 1 (1 from the left, 5 from the right) played through the bounce copy
    // after the range, where local time runs back (`4 - t`, exact at these times): a
    // batch's run inside the span after the jump reaches the jump's time, where a mirrored
    // copy plays the left limit (1, by hand), not the key's value (5). The same numbers
    // as one call at a time and as a cold evaluation, bit for bit.
    let ch = Channel::from_keys([
        Key::new(0.0, 0.0),
        Key::new(1.0, 1.0),
        Key::new(1.0, 5.0),
        Key::new(2.0, 2.0),
    ])
    .unwrap()
    .with_extrapolation(Extrapolation::Bounce, Extrapolation::Bounce);
    let times: Vec<f64> = (1..=40).map(|i| 2.0 + i as f64 / 32.0).collect();
    let mut batch = vec![0.0; times.len()];
    ch.evaluate_many_with(&times, &mut batch, &mut Cursor::default());
    let mut cursor = Cursor::default();
    for (&t, &v) in times.iter().zip(&batch) {
        let (hot, cold) = (ch.evaluate_with(t, &mut cursor), ch.evaluate(t));
        assert!(
            same(v, cold) && same(hot, cold),
            "at t={t}: batch {v}, one call {hot}, cold {cold}"
        );
        if t == 3.0 {
            assert_eq!(v, 1.0, "the left limit at the jump");
        }
    }
}
