//! Animator tangents: loop tangents (the end keys' neighbour rules look across a cycling
//! seam, hand-worked; off, every number is as before) and weighted spans in playback.

use animcurve::{Channel, Extrapolation, Key, TangentRule};

fn walk(values: &[(f64, f64)], rule: TangentRule) -> Channel {
    Channel::from_keys(values.iter().map(|&(t, v)| Key::with_rules(t, v, rule, rule))).unwrap()
}

const STEP: [(f64, f64); 5] = [(0.0, 0.0), (0.25, 2.0), (0.5, 0.0), (0.75, -1.0), (1.0, 0.0)];

#[test]
fn a_cycled_channel_is_smooth_across_its_seam() {
    let plain = walk(&STEP, TangentRule::Smooth).with_extrapolation(Extrapolation::Cycle, Extrapolation::Cycle);
    // Off: each end has one neighbour, its secant: 8 out of the first key, 4 into the last.
    assert_eq!(plain.keys()[0].tangent_out, 8.0);
    assert_eq!(plain.keys()[4].tangent_in, 4.0);
    let looped = plain.clone().with_loop_tangents(true);
    // On: the first key's neighbours are (-0.25, -1) (the last copy's 0.75 key) and
    // (0.25, 2): (2 - -1) / 0.5 = 6; the last key's are (0.75, -1) and (1.25, 2): 6 too.
    assert_eq!(looped.keys()[0].tangent_out, 6.0);
    assert_eq!(looped.keys()[4].tangent_in, 6.0);
    // So the slope is the same on both sides of the seam at t = 1.
    assert_eq!(looped.derivative_left(1.0), looped.derivative(1.0));
    assert_ne!(plain.derivative_left(1.0), plain.derivative(1.0));
    // The inner keys are untouched.
    for i in 1..4 {
        assert_eq!(looped.keys()[i], plain.keys()[i]);
    }
}

#[test]
fn cycle_offset_shifts_the_neighbour_by_the_range_change() {
    let rising = walk(&[(0.0, 0.0), (0.5, 1.0), (1.0, 2.0)], TangentRule::Smooth)
        .with_extrapolation(Extrapolation::CycleOffset, Extrapolation::CycleOffset)
        .with_loop_tangents(true);
    // P1 - P0 = 2: the first key's neighbour before is (-0.5, 1 - 2); (1 - -1) / 1 = 2.
    assert_eq!(rising.keys()[0].tangent_out, 2.0);
    assert_eq!(rising.keys()[2].tangent_in, 2.0);
}

#[test]
fn edits_and_modes_keep_the_ends_in_step() {
    let mut looped = walk(&STEP, TangentRule::AutoEase)
        .with_extrapolation(Extrapolation::Cycle, Extrapolation::Cycle)
        .with_loop_tangents(true);
    // Moving key 1 changes the last key's neighbour across the seam.
    let before = looped.keys()[4].tangent_in;
    looped.set_value(1, 3.0).unwrap();
    let fresh = {
        let mut keys = STEP;
        keys[1].1 = 3.0;
        walk(&keys, TangentRule::AutoEase)
            .with_extrapolation(Extrapolation::Cycle, Extrapolation::Cycle)
            .with_loop_tangents(true)
    };
    assert_eq!(looped.keys(), fresh.keys());
    assert_ne!(looped.keys()[4].tangent_in, before);
    // A side that does not cycle has no seam to look across.
    looped.set_extrapolation(Extrapolation::Constant, Extrapolation::Constant);
    let held = walk(
        &[(0.0, 0.0), (0.25, 3.0), (0.5, 0.0), (0.75, -1.0), (1.0, 0.0)],
        TangentRule::AutoEase,
    );
    assert_eq!(looped.keys(), held.keys());
}

#[test]
fn weighted_channels_play_exactly_in_the_compiled_form() {
    use animcurve::compiled::CompiledClip;
    use animcurve::Clip;
    let weighted = Channel::from_keys([
        Key::fixed(0.0, 0.0, 0.0, 3.0).weights(None, Some(0.9)),
        Key::fixed(1.0, 1.0, -2.0, 0.0).weights(Some(0.05), None),
        Key::fixed(2.0, 0.0, 0.0, 0.0),
    ])
    .unwrap()
    .with_extrapolation(Extrapolation::Cycle, Extrapolation::Cycle);
    let mut clip = Clip::new((0.0, 2.0));
    clip.push("w", weighted.clone()).unwrap();
    let compiled = CompiledClip::compile(&clip);
    let mut instance = Default::default();
    let mut pose = vec![0f32; 1];
    for i in 0..=200 {
        let t = i as f64 * 0.0137;
        animcurve::runtime::Playback::pose_at(&compiled, t, &mut instance, &mut pose).unwrap();
        // The weighted channel goes to exact evaluation: the f64 numbers (as f32), not a
        // cubic's.
        assert_eq!(pose[0], weighted.evaluate(t) as f32, "t={t}");
    }
}

mod regression {
    use animcurve::channel::{is_regressive, AntiRegression};
    use animcurve::{Channel, Key};
    use proptest::prelude::*;

    /// Every weighted span's stored handles as fractions of the span.
    fn spans(ch: &Channel) -> Vec<(f64, f64)> {
        ch.keys()
            .windows(2)
            .filter(|w| w[1].time > w[0].time && (w[0].weight_out.is_some() || w[1].weight_in.is_some()))
            .map(|w| {
                let d = w[1].time - w[0].time;
                (
                    w[0].weight_out.unwrap_or(d / 3.0) / d,
                    w[1].weight_in.unwrap_or(d / 3.0) / d,
                )
            })
            .collect()
    }

    /// Not folded, or folded by no more than OpenUSD's own fix leaves: in the fringes of
    /// the limit its padded keep-ratio pass can stay a hair outside (the ellipse value
    /// within 1e-4, a fold of under 1e-7 of the span), and ours is OpenUSD's.
    fn is_a_function(a: f64, b: f64) -> bool {
        !is_regressive(a, b) || a * a + b * b + a * b - 2.0 * a - 2.0 * b + 1.0 <= 1e-4
    }

    fn modes() -> impl Strategy<Value = AntiRegression> {
        prop::sample::select(vec![
            AntiRegression::Contain,
            AntiRegression::KeepRatio,
            AntiRegression::KeepStart,
        ])
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 200, .. ProptestConfig::default() })]

        /// Under every mode the stored handles never fold a span back in time, after
        /// building and after edits of values, times and weights.
        #[test]
        fn every_mode_keeps_the_curve_a_function(
            keys in prop::collection::vec((0.05f64..1.0, -2.0f64..2.0, 0.0f64..3.0, 0.0f64..3.0), 2..8),
            mode in modes(),
            edits in prop::collection::vec((0usize..8, -2.0f64..2.0, 0.0f64..4.0), 0..6),
        ) {
            let mut t = 0.0;
            let keys: Vec<Key> = keys
                .iter()
                .map(|&(gap, v, a, b)| {
                    t += gap;
                    Key::fixed(t, v, 0.3, -0.3).weights(Some(a * gap), Some(b * gap))
                })
                .collect();
            let mut ch = Channel::from_keys_with(keys, mode).unwrap();
            for (a, b) in spans(&ch) {
                prop_assert!(is_a_function(a, b), "{mode:?}: ({a}, {b})");
            }
            for (i, value, weight) in edits {
                let i = i % ch.len();
                ch.set_value(i, value).unwrap();
                let mut k = ch.keys()[i];
                k.weight_out = Some(weight);
                ch.remove_key(i).unwrap();
                let i = ch.insert_key(k).unwrap();
                if i > 0 && i + 1 < ch.len() {
                    // A move between its neighbours: the spans' lengths change, not their count.
                    let (a, b) = (ch.keys()[i - 1].time, ch.keys()[i + 1].time);
                    ch.set_time(i, a + (b - a) * (0.1 + 0.2 * weight)).unwrap();
                }
                for (a, b) in spans(&ch) {
                    prop_assert!(is_a_function(a, b), "{mode:?} after an edit: ({a}, {b})");
                }
            }
            // And the curve is a function of time: a value everywhere, finite; the edited
            // channel plays what one built from its keys plays (what each span keeps
            // beside its keys followed the edits), to the bit.
            let fresh = Channel::from_keys_with(ch.keys().to_vec(), AntiRegression::None).unwrap();
            for j in 0..200 {
                let t = j as f64 * 0.04;
                prop_assert!(ch.evaluate(t).is_finite());
                prop_assert_eq!(ch.evaluate(t).to_bits(), fresh.evaluate(t).to_bits(), "t = {}", t);
            }
        }
    }
}

#[test]
fn continuous_keys_are_a_clamped_c2_spline() {
    let c = |t, v| Key::with_rules(t, v, TangentRule::Continuous, TangentRule::Continuous);
    // (0,0), (1,1), (3,3): the ends flat; the middle 2 m (1 + 1/2) = 3 (1/1 + 2/4): 1.5.
    let ch = Channel::from_keys([c(0.0, 0.0), c(1.0, 1.0), c(3.0, 3.0)]).unwrap();
    let slopes: Vec<f64> = ch.keys().iter().map(|k| k.tangent_out).collect();
    assert_eq!(slopes, vec![0.0, 1.5, 0.0]);
    // The second derivative is continuous at the middle key (from both sides' cubics).
    let second = |t: f64| {
        let h = 1e-4;
        (ch.evaluate(t + h) - 2.0 * ch.evaluate(t) + ch.evaluate(t - h)) / (h * h)
    };
    assert!((second(1.0 - 2e-4) - second(1.0 + 2e-4)).abs() < 1e-2);
    // An edit re-solves the whole run.
    let mut edited = ch.clone();
    edited.set_value(2, 1.0).unwrap();
    let fresh = Channel::from_keys([c(0.0, 0.0), c(1.0, 1.0), c(3.0, 1.0)]).unwrap();
    assert_eq!(edited.keys(), fresh.keys());
}

#[test]
fn plateau_is_flat_at_ends_and_turning_points_and_never_overshoots() {
    let keys = [(0.0, 0.0), (1.0, 1.0), (2.0, 3.0), (3.0, 2.0), (4.0, 2.5)];
    let ch = walk(&keys, TangentRule::Plateau).with_extrapolation(Extrapolation::Linear, Extrapolation::Linear);
    let k = ch.keys();
    // Ends flat even with linear extrapolation (so the curve holds past them).
    assert_eq!((k[0].tangent_out, k[4].tangent_in), (0.0, 0.0));
    assert_eq!(ch.evaluate(-1.0), 0.0);
    // Key 1: secants 1 and 2, smooth 1.5, within 3 * min = 3: kept.
    assert_eq!(k[1].tangent_out, 1.5);
    // Key 2 is a peak, key 3 a trough: flat.
    assert_eq!((k[2].tangent_in, k[3].tangent_out), (0.0, 0.0));
    // No span leaves the values of its keys.
    for w in keys.windows(2) {
        let (lo, hi) = (w[0].1.min(w[1].1), w[0].1.max(w[1].1));
        for i in 0..=100 {
            let v = ch.evaluate(w[0].0 + (w[1].0 - w[0].0) * i as f64 / 100.0);
            assert!((lo - 1e-12..=hi + 1e-12).contains(&v), "{v} outside [{lo}, {hi}]");
        }
    }
}

#[test]
fn blender_rules_set_handle_lengths_and_follow_edits() {
    let mut ch = walk(&[(0.0, 0.0), (1.0, 1.0), (3.0, 0.0)], TangentRule::BlenderAuto);
    let k = ch.keys()[1];
    // Secants 1 and -0.5: mean 0.25; handles 1/2.5614 and 2/2.5614 long.
    assert_eq!((k.tangent_in, k.tangent_out), (0.25, 0.25));
    assert_eq!((k.weight_in, k.weight_out), (Some(1.0 / 2.5614), Some(2.0 / 2.5614)));
    // Constant extrapolation: the ends are flat (Blender's ease at the ends).
    assert_eq!(ch.keys()[0].tangent_out, 0.0);
    // Moving the last key lengthens the middle key's outgoing handle.
    ch.move_key(2, 5.0).unwrap();
    assert_eq!(ch.keys()[1].weight_out, Some(4.0 / 2.5614));
    // Linear extrapolation keeps the one span's slope at the ends.
    ch.set_extrapolation(Extrapolation::Linear, Extrapolation::Linear);
    assert_eq!(ch.keys()[0].tangent_out, 1.0);
    // Another rule drops the length the Blender rule set.
    ch.set_rules(1, TangentRule::Smooth, TangentRule::Smooth).unwrap();
    assert_eq!((ch.keys()[1].weight_in, ch.keys()[1].weight_out), (None, None));
}

#[test]
fn continuous_keys_loop_as_a_periodic_c2_spline() {
    let keys = [(0.0, 0.0), (0.3, 1.0), (0.5, 0.2), (0.9, -0.7), (1.2, 0.0)];
    let c = |t, v| Key::with_rules(t, v, TangentRule::Continuous, TangentRule::Continuous);
    for (mode, rise) in [(Extrapolation::Cycle, 0.0), (Extrapolation::CycleOffset, 0.5)] {
        // A closed loop for `cycle`; one that rises 0.5 a copy for `cycle_offset`.
        let ch = Channel::from_keys(keys.iter().map(|&(t, v)| c(t, if t == 1.2 { v + rise } else { v })))
            .unwrap()
            .with_extrapolation(mode, mode)
            .with_loop_tangents(true);
        // The second derivative on either side of every key, the seam included (at t = 0
        // the left side is the previous copy's end), from the derivative's change over a
        // small step.
        let e = 1e-6;
        for &(t, _) in &keys[..4] {
            let left = (ch.derivative_left(t) - ch.derivative_left(t - e)) / e;
            let right = (ch.derivative(t + e) - ch.derivative(t)) / e;
            assert!(
                (left - right).abs() <= 1e-3 * (1.0 + right.abs()),
                "{mode:?} at {t}: {left} vs {right}"
            );
        }
        // One slope on both sides of the seam.
        assert!((ch.derivative_left(1.2) - ch.derivative(1.2)).abs() < 1e-12, "{mode:?}");
    }
    // Off (or with a side that does not loop), the ends are flat as before.
    let plain = Channel::from_keys(keys.iter().map(|&(t, v)| c(t, v))).unwrap();
    assert_eq!(plain.keys()[0].tangent_out, 0.0);
}
