//! The compiled form beyond its play range: times in cycled and mirrored copies folded
//! into the table, against the `f64` channels' own extrapolation (the contract), and the
//! batch call giving the bits of one call at a time.

use animcurve::compiled::{CompiledClip, FoldMode};
use animcurve::raw::{Interpolation, RawChannel};
use animcurve::rotation::{angle_between, RotationChannel};
use animcurve::{AnyChannel, Channel, Clip, Extrapolation, Key, Playback, TangentRule};
use glam::DQuat;
use proptest::prelude::*;

const MODES: [Extrapolation; 5] = Extrapolation::ALL;

fn mode() -> impl Strategy<Value = Extrapolation> {
    prop::sample::select(MODES.to_vec())
}

/// Key times from `a` to `b` exactly, `n` of them, now and then a jump (two keys at one
/// time) inside.
fn key_times(a: f64, b: f64, n: usize, jump: bool) -> Vec<f64> {
    let mut times: Vec<f64> = (0..n).map(|i| a + (b - a) * i as f64 / (n - 1) as f64).collect();
    times[n - 1] = b;
    if jump && n >= 4 {
        times[2] = times[1];
    }
    times
}

/// A scalar channel: over exactly the range (`spans` true), or one key, or keys over a
/// shorter range.
fn scalar(a: f64, b: f64) -> impl Strategy<Value = Channel> {
    let rules = prop::sample::select(vec![TangentRule::Smooth, TangentRule::Linear, TangentRule::Flat]);
    (
        0..3usize,
        prop::collection::vec(-2.0f64..2.0, 2..7),
        any::<bool>(),
        rules,
        mode(),
        mode(),
    )
        .prop_map(move |(shape, values, jump, rule, before, after)| {
            let keys: Vec<Key> = match shape {
                0 => vec![Key::new(a + 0.3 * (b - a), values[0])],
                1 => key_times(a + 0.25 * (b - a), b, values.len(), jump)
                    .into_iter()
                    .zip(&values)
                    .map(|(t, &v)| Key::new(t, v).rules(rule, rule))
                    .collect(),
                _ => key_times(a, b, values.len(), jump)
                    .into_iter()
                    .zip(&values)
                    .map(|(t, &v)| Key::new(t, v).rules(rule, rule))
                    .collect(),
            };
            Channel::from_keys(keys).unwrap().with_extrapolation(before, after)
        })
}

/// Samples over the range (the last one at `b` or a rounding from it), linear or smooth.
fn raw(a: f64, b: f64) -> impl Strategy<Value = RawChannel> {
    (
        prop::collection::vec(-2.0f64..2.0, 2..12),
        any::<bool>(),
        mode(),
        mode(),
    )
        .prop_map(move |(values, smooth, before, after)| {
            let how = if smooth {
                Interpolation::Smooth
            } else {
                Interpolation::Linear
            };
            let period = (b - a) / (values.len() - 1) as f64;
            RawChannel::with_period(a, period, values, how)
                .unwrap()
                .with_extrapolation(before, after)
        })
}

fn unit_quat() -> impl Strategy<Value = DQuat> {
    (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0)
        .prop_filter("not too short", |(x, y, z, w)| x * x + y * y + z * z + w * w > 0.01)
        .prop_map(|(x, y, z, w)| DQuat::from_xyzw(x, y, z, w).normalize())
}

/// A rotation track keyed from `a` to `b` exactly (turns of under half a turn a span).
fn track(a: f64, b: f64) -> impl Strategy<Value = RotationChannel> {
    (prop::collection::vec(unit_quat(), 2..6), mode(), mode()).prop_map(move |(values, before, after)| {
        let times = key_times(a, b, values.len(), false);
        RotationChannel::new(times, values)
            .unwrap()
            .with_extrapolation(before, after)
    })
}

fn looping_clip() -> impl Strategy<Value = Clip> {
    (-3.0f64..3.0, 0.2f64..5.0).prop_flat_map(|(a, length)| {
        let b = a + length;
        (
            prop::collection::vec(scalar(a, b), 1..9),
            prop::option::of(raw(a, b)),
            prop::collection::vec(track(a, b), 0..3),
        )
            .prop_map(move |(channels, samples, tracks)| {
                let mut clip = Clip::new((a, b));
                for (i, c) in channels.into_iter().enumerate() {
                    clip.push(format!("c{i}"), c).unwrap();
                }
                if let Some(samples) = samples {
                    clip.push("samples", samples).unwrap();
                }
                for (i, t) in tracks.into_iter().enumerate() {
                    clip.push_rotation(format!("r{i}"), t).unwrap();
                }
                clip
            })
    })
}

/// Within the compiled bound of the f64 value, or of a one-sided value beside a jump.
fn close_enough(ch: &AnyChannel, t: f64, got: f32) -> bool {
    let ok = |want: f64| (got as f64 - want).abs() <= 1e-5 * want.abs() + 1e-6;
    let eps = 1e-6 * (1.0 + t.abs());
    ok(ch.evaluate(t)) || ok(ch.evaluate(t - eps)) || ok(ch.evaluate(t + eps))
}

fn quat_of(values: &[f32]) -> DQuat {
    DQuat::from_xyzw(values[1] as f64, values[2] as f64, values[3] as f64, values[0] as f64)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn folded_copies_match_the_f64_channels(
        clip in looping_clip(),
        us in prop::collection::vec(prop_oneof![4 => -40.0f64..40.0, 1 => -3.0f64..4.0], 1..60),
        order in 0..3u8,
    ) {
        let compiled = CompiledClip::compile(&clip);
        let (a, b) = clip.range();
        let mut times: Vec<f64> = us.iter().map(|u| a + u * (b - a)).collect();
        // Knots of the copies themselves: a key time moved by whole periods.
        for ch in clip.channels() {
            if let Some((t0, _)) = ch.key_range() {
                times.push(t0 + 3.0 * (b - a));
                times.push(t0 - 2.0 * (b - a));
            }
        }
        match order {
            0 => times.sort_by(f64::total_cmp),
            1 => times.sort_by(|x, y| y.total_cmp(x)),
            _ => {}
        }
        let n = compiled.channels();
        let mut batch = vec![0f32; times.len() * n];
        compiled.poses_at(&times, &mut vec![compiled.instance(); times.len()], &mut batch).unwrap();
        let mut instance = compiled.instance();
        let mut pose = vec![0f32; n];
        for (i, &t) in times.iter().enumerate() {
            compiled.pose_at(t, &mut instance, &mut pose).unwrap();
            let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            prop_assert_eq!(bits(&pose), bits(&batch[i * n..(i + 1) * n]), "t = {}", t);
            for (c, ch) in clip.channels().iter().enumerate() {
                prop_assert!(close_enough(ch, t, pose[c]),
                    "channel {} ({:?}) at t = {}: compiled {} vs f64 {} (folds {:?})",
                    c, ch.extrapolation(), t, pose[c], ch.evaluate(t), compiled.fold_modes());
            }
            for (r, track) in clip.rotations().iter().enumerate() {
                let got = quat_of(&pose[clip.len() + 4 * r..]);
                let e = angle_between(got, track.evaluate(t));
                prop_assert!(e <= 1e-5, "track {} ({:?}) at t = {}: {} rad", r, track.extrapolation(), t, e);
            }
        }
    }
}

/// Channels keyed over exactly `(0, 2)` with the given modes on both sides, and one held.
fn clip_with(modes: &[Extrapolation]) -> Clip {
    let mut clip = Clip::new((0.0, 2.0));
    for (i, &m) in modes.iter().enumerate() {
        let keys = [Key::new(0.0, i as f64), Key::new(0.7, 1.0), Key::new(2.0, -1.0)];
        clip.push(
            format!("c{i}"),
            Channel::from_keys(keys).unwrap().with_extrapolation(m, m),
        )
        .unwrap();
    }
    clip.push("held", Channel::from_keys([Key::new(0.5, 3.0)]).unwrap())
        .unwrap();
    clip
}

#[test]
fn the_fold_follows_what_the_channels_repeat() {
    use Extrapolation::*;
    let plan = |modes: &[Extrapolation]| {
        let c = CompiledClip::compile(&clip_with(modes));
        (c.fold_modes(), c.exact_on_folds())
    };
    assert_eq!(
        plan(&[Cycle, Cycle]),
        ((FoldMode::Cycle, FoldMode::Cycle), [(0, 0), (0, 0)])
    );
    assert_eq!(
        plan(&[Bounce, Bounce, Cycle]),
        ((FoldMode::Bounce, FoldMode::Bounce), [(1, 0), (1, 0)])
    );
    // A climbing copy does not repeat the range: evaluated exactly there.
    assert_eq!(
        plan(&[Cycle, CycleOffset]),
        ((FoldMode::Cycle, FoldMode::Cycle), [(1, 0), (1, 0)])
    );
    // Nothing repeats: no fold.
    assert_eq!(
        plan(&[Constant, Linear]),
        ((FoldMode::None, FoldMode::None), [(0, 0), (0, 0)])
    );
    // Only the held channel: it folds under any mode.
    assert_eq!(plan(&[]), ((FoldMode::Cycle, FoldMode::Cycle), [(0, 0), (0, 0)]));
}

#[test]
fn a_mirrored_copy_plays_the_range_backwards() {
    use Extrapolation::*;
    let clip = clip_with(&[Bounce]);
    let compiled = CompiledClip::compile(&clip);
    let mut instance = compiled.instance();
    let mut pose = [0f32; 2];
    // 2.5 is in the first copy after the range, mirrored: local 1.5. -0.5 mirrors to 0.5.
    // 4.5 is in the second, forwards again: local 0.5.
    for (t, local) in [(2.5, 1.5), (-0.5, 0.5), (4.5, 0.5), (-2.5, 1.5)] {
        compiled.pose_at(t, &mut instance, &mut pose).unwrap();
        let want = clip.channels()[0].evaluate(local);
        assert!((pose[0] as f64 - want).abs() < 1e-6, "t = {t}: {} vs {want}", pose[0]);
        assert_eq!(pose[1], 3.0);
    }
}

/// An instance handed from clip to clip plays each one's own copies: the copy it
/// remembers from another clip (a different length, or the same range mirrored) is not
/// taken for this one's, one call at a time or in a batch.
#[test]
fn an_instance_from_another_clip_plays_this_clips_copies() {
    use Extrapolation::*;
    let ramp = |length: f64, mode: Extrapolation| {
        let mut clip = Clip::new((0.0, length));
        let ch = Channel::from_keys([Key::new(0.0, 0.0), Key::new(length, length)]).unwrap();
        clip.push("x", ch.with_extrapolation(mode, mode)).unwrap();
        CompiledClip::compile(&clip)
    };
    let (four, three, four_bounced) = (ramp(4.0, Cycle), ramp(3.0, Cycle), ramp(4.0, Bounce));
    // Each pair: a time played on the first clip, then one on the second with the same
    // instance, where the first's copy would put the second's time inside the range
    // (41 then 42.5: local 2.5 by the first's copy, 0.5 by its own; 45 in a mirrored
    // copy, then 45.5: 2.5 mirrored, 1.5 by its own; and the same before the range).
    let plays = [
        (&four, 41.0, &three, 42.5),
        (&four_bounced, 45.0, &four, 45.5),
        (&four, -39.0, &three, -37.5),
        (&four_bounced, -43.0, &four, -42.5),
    ];
    for (first, t0, second, t1) in plays {
        let (mut pose, mut fresh) = ([0f32], [0f32]);
        second.pose_at(t1, &mut second.instance(), &mut fresh).unwrap();
        let local = t1.rem_euclid(second.range().1);
        assert!(
            (fresh[0] as f64 - local).abs() < 1e-5,
            "t = {t1}: {} vs {local}",
            fresh[0]
        );

        let mut instance = first.instance();
        first.pose_at(t0, &mut instance, &mut pose).unwrap();
        let mut batch_instance = vec![instance.clone()];
        second.pose_at(t1, &mut instance, &mut pose).unwrap();
        assert_eq!(pose[0].to_bits(), fresh[0].to_bits(), "one call at {t1} after {t0}");
        second.poses_at(&[t1], &mut batch_instance, &mut pose).unwrap();
        assert_eq!(pose[0].to_bits(), fresh[0].to_bits(), "a batch at {t1} after {t0}");
    }
}
