//! Clips, players, the compiled and baked forms.

use animcurve::Playback;
use std::sync::Arc;

use animcurve::baked::BakedClip;
use animcurve::compiled::CompiledClip;
use animcurve::{
    play_time, step_players, AnyChannel, Channel, Clip, ClipError, Cursor, ExpressionChannel, Extrapolation,
    Interpolation, Key, PlayMode, Player, Pose, RawChannel, TangentRule,
};
use proptest::prelude::*;

fn modes() -> impl Strategy<Value = Extrapolation> {
    prop::sample::select(Extrapolation::ALL.to_vec())
}

fn rule() -> impl Strategy<Value = TangentRule> {
    prop::sample::select(vec![
        TangentRule::Flat,
        TangentRule::Linear,
        TangentRule::Smooth,
        TangentRule::Clamped,
        TangentRule::Mean,
    ])
}

fn keyframe_channel() -> impl Strategy<Value = AnyChannel> {
    (
        prop::collection::vec(
            (0.05f64..1.0, -3.0f64..3.0, rule(), rule(), prop::bool::weighted(0.15)),
            1..10,
        ),
        modes(),
        modes(),
    )
        .prop_map(|(raw, b, a)| {
            let mut t = -0.5;
            let keys: Vec<Key> = raw
                .into_iter()
                .map(|(gap, v, rin, rout, step)| {
                    t += gap;
                    Key::new(t, v).rules(rin, if step { TangentRule::Step } else { rout })
                })
                .collect();
            Channel::from_keys(keys).unwrap().with_extrapolation(b, a).into()
        })
}

fn raw_channel() -> impl Strategy<Value = AnyChannel> {
    (
        prop::collection::vec(-2.0f64..2.0, 1..30),
        5.0f64..60.0,
        prop::sample::select(vec![Interpolation::Step, Interpolation::Linear, Interpolation::Smooth]),
        modes(),
        modes(),
    )
        .prop_map(|(v, rate, interp, b, a)| {
            RawChannel::new(0.1, rate, v, interp)
                .unwrap()
                .with_extrapolation(b, a)
                .into()
        })
}

fn clip() -> impl Strategy<Value = Clip> {
    clip_with_formula(Just(true))
}

/// Keyframe and raw channels, and a formula channel where `formula` says so.
fn clip_with_formula(formula: impl Strategy<Value = bool>) -> impl Strategy<Value = Clip> {
    (
        prop::collection::vec(prop_oneof![3 => keyframe_channel(), 1 => raw_channel()], 1..8),
        formula,
    )
        .prop_map(|(channels, formula)| {
            let mut clip = Clip::new((0.0, 2.0));
            for (i, c) in channels.into_iter().enumerate() {
                clip.push(format!("c{i}"), c).unwrap();
            }
            if formula {
                clip.push("formula", ExpressionChannel::parse("0.3*sin(2*pi*t) + 0.1*t").unwrap())
                    .unwrap();
            }
            clip
        })
}

/// Within tolerance of the f64 value, or of a one-sided value next to a discontinuity.
fn close_enough(ch: &AnyChannel, t: f64, got: f32) -> bool {
    let ok = |want: f64| (got as f64 - want).abs() <= 1e-5 * want.abs() + 1e-6;
    let eps = 1e-6 * (1.0 + t.abs());
    ok(ch.evaluate(t)) || ok(ch.evaluate(t - eps)) || ok(ch.evaluate(t + eps))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn compiled_matches_the_f64_channels(clip in clip_with_formula(any::<bool>()), times in prop::collection::vec(-20.0f64..30.0, 1..80), sequential in any::<bool>()) {
        let compiled = CompiledClip::compile(&clip);
        let mut ctx = compiled.instance();
        let mut pose = vec![0.0f32; compiled.len()];
        let mut times = times;
        if sequential { times.sort_by(f64::total_cmp); }
        for t in times {
            compiled.pose_at(t, &mut ctx, &mut pose).unwrap();
            for (ch, &v) in clip.channels().iter().zip(&pose) {
                prop_assert!(close_enough(ch, t, v), "{} at t={}: compiled {} vs f64 {}", ch.kind(), t, v, ch.evaluate(t));
            }
        }
    }

    #[test]
    fn a_batch_of_compiled_poses_is_bit_identical_to_one_at_a_time(
        clip in clip_with_formula(any::<bool>()),
        times in prop::collection::vec(prop_oneof![8 => -5.0f64..15.0, 1 => Just(1.0), 1 => Just(f64::NAN), 1 => Just(f64::INFINITY)], 0..700),
        sequential in any::<bool>(),
    ) {
        // Up to 700 instances: several groups of the batch, a last one partly filled.
        let compiled = CompiledClip::compile(&clip);
        let c = compiled.len();
        let mut times = times;
        if sequential { times.sort_by(f64::total_cmp); }
        let mut contexts = vec![compiled.instance(); times.len()];
        let mut batch = vec![0.0f32; times.len() * c];
        compiled.poses_at(&times, &mut contexts, &mut batch).unwrap();
        let mut ctx = compiled.instance();
        for (k, &t) in times.iter().enumerate() {
            let mut one = vec![0.0f32; c];
            compiled.pose_at(t, &mut ctx, &mut one).unwrap();
            for j in 0..c {
                prop_assert_eq!(batch[k * c + j].to_bits(), one[j].to_bits(), "time {} channel {}", t, j);
            }
        }
    }

    #[test]
    fn a_batch_of_baked_poses_is_bit_identical_to_one_at_a_time(clip in clip(), rate in 0.5f64..120.0, times in prop::collection::vec(prop_oneof![-5.0f64..15.0, Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY)], 0..40)) {
        let baked = BakedClip::bake(&clip, rate).unwrap();
        let c = baked.len();
        let mut batch = vec![0.0f32; times.len() * c];
        baked.sample_many(&times, &mut batch);
        for (k, &t) in times.iter().enumerate() {
            let mut one = vec![0.0f32; c];
            baked.sample(t, &mut one);
            for j in 0..c {
                prop_assert_eq!(batch[k * c + j].to_bits(), one[j].to_bits(), "time {} channel {}", t, j);
            }
        }
    }

    #[test]
    fn baked_frames_hold_the_clip_values(clip in clip(), rate in 10.0f64..120.0, f in 0.0f64..1.0) {
        let baked = BakedClip::bake(&clip, rate).unwrap();
        let frame = ((baked.frames() - 1) as f64 * f) as usize;
        let t = baked.start() + frame as f64 / rate;
        let row = baked.frame(frame).unwrap();
        let mut pose = Pose::default();
        clip.evaluate(t, &mut pose);
        for (&b, &v) in row.iter().zip(pose.iter()) {
            prop_assert_eq!(b, v as f32);
        }
        // Between two frames: their straight-line mix.
        if frame + 1 < baked.frames() {
            let mut mid = vec![0.0f32; baked.len()];
            baked.sample(t + 0.25 / rate, &mut mid);
            let next = baked.frame(frame + 1).unwrap();
            for ((&m, &a), &b) in mid.iter().zip(row).zip(next) {
                prop_assert!((m - (a + 0.25 * (b - a))).abs() <= 1e-6 * (1.0 + a.abs().max(b.abs())));
            }
        }
        // And back to raw channels with the same numbers.
        let raw = baked.to_clip().unwrap();
        prop_assert_eq!(raw.len(), clip.len());
        prop_assert_eq!(raw.channels()[0].evaluate(t) as f32, row[0]);
    }
}

#[test]
fn play_modes_map_positions_by_hand() {
    let range = (1.0, 3.0);
    let table = [
        (PlayMode::Once, 0.0, 1.0),
        (PlayMode::Once, 2.5, 2.5),
        (PlayMode::Once, 9.0, 3.0),
        (PlayMode::Loop, 3.0, 1.0),
        (PlayMode::Loop, 4.5, 2.5),
        (PlayMode::Loop, 0.5, 2.5),
        (PlayMode::Loop, -1.0, 1.0),
        (PlayMode::PingPong, 2.0, 2.0),
        (PlayMode::PingPong, 3.5, 2.5),
        (PlayMode::PingPong, 5.5, 1.5),
        (PlayMode::PingPong, 0.5, 1.5),
    ];
    for (mode, position, want) in table {
        assert_eq!(play_time(mode, range, position), want, "{mode:?} at {position}");
    }
    assert!(play_time(PlayMode::Loop, range, f64::INFINITY).is_nan());
    assert_eq!(play_time(PlayMode::Once, range, f64::INFINITY), 3.0);
    assert_eq!(play_time(PlayMode::Loop, (2.0, 2.0), 7.0), 2.0);
    // Far from zero, still exact: 1e9 + 0.5 s into a 2 s loop.
    assert_eq!(play_time(PlayMode::Loop, (0.0, 2.0), 1e9 + 0.5), 0.5);
}

#[test]
fn clips_refuse_duplicates_and_wrong_lengths() {
    let mut clip = Clip::new((0.0, 1.0));
    clip.push("a", Channel::new()).unwrap();
    assert_eq!(
        clip.push("a", Channel::new()).unwrap_err(),
        ClipError::DuplicateName("a".into())
    );
    let mut pose = Pose::default();
    let err = clip.evaluate_with(0.0, &mut [], &mut pose).unwrap_err();
    assert_eq!(err.to_string(), "the cursors has 0 entries but the clip has 1 channel");
    assert!(Clip::with_range((1.0, 0.0)).is_err());
    assert!(Clip::with_range((0.0, f64::NAN)).is_err());
    assert_eq!(clip.index_of("a"), Some(0));
}

fn stress_clip() -> Clip {
    let mut clip = Clip::new((0.0, 4.0));
    for c in 0..24 {
        let keys: Vec<Key> = (0..9)
            .map(|k| Key::new(k as f64 * 0.5, ((c * 7 + k * 3) % 11) as f64 * 0.1))
            .collect();
        let modes = Extrapolation::ALL;
        let ch = Channel::from_keys(keys)
            .unwrap()
            .with_extrapolation(modes[c % 5], modes[(c / 5) % 5]);
        clip.push(format!("dof{c}"), ch).unwrap();
    }
    clip.push(
        "raw",
        RawChannel::new(
            0.0,
            30.0,
            (0..121).map(|i| (i as f64 * 0.1).sin()).collect(),
            Interpolation::Smooth,
        )
        .unwrap(),
    )
    .unwrap();
    clip
}

#[test]
fn ten_thousand_players_on_two_threads_match_single_threaded_evaluation() {
    let clip = Arc::new(stress_clip());
    let mut state = 0x853c49e6748fea9bu64;
    let mut rnd = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let modes = [PlayMode::Once, PlayMode::Loop, PlayMode::PingPong];
    let mut players: Vec<Player> = (0..10_000)
        .map(|i| {
            let mut p = Player::new(clip.clone())
                .with_speed(rnd() * 6.0 - 3.0)
                .with_mode(modes[i % 3]);
            p.seek(rnd() * 40.0 - 20.0);
            p
        })
        .collect();
    let mut poses = vec![Pose::for_clip(&clip); players.len()];
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    let mut fresh = Pose::default();
    for step in 0..5 {
        pool.install(|| step_players(&mut players, &mut poses, 1.0 / 60.0 + step as f64 * 0.37));
        for (p, pose) in players.iter().zip(&poses) {
            clip.evaluate(p.clip_time(), &mut fresh);
            assert_eq!(
                pose.values.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                fresh.values.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                "player at {}",
                p.position()
            );
        }
    }
    // Every player kept its own cursors: the clip has no per-instance state to race on.
    assert_eq!(Arc::strong_count(&clip), 10_001);
}

#[test]
fn a_foreign_cursor_costs_a_search_never_a_wrong_value() {
    let clip = stress_clip();
    let mut cursors = vec![Cursor::default(); clip.len()];
    let mut pose = Pose::default();
    let mut fresh = Pose::default();
    for t in [3.9, 0.1, 2.2, -5.0, 17.3] {
        clip.evaluate_with(t, &mut cursors, &mut pose).unwrap();
        clip.evaluate(t, &mut fresh);
        assert_eq!(pose, fresh);
    }
}

/// Knots 10 us apart in a 2 s clip: the segment grid is capped, so cells hold several
/// knots and the search scans; every time still lands on the right segment.
#[test]
fn compiled_search_with_crowded_knots() {
    let keys = [(0.3, 0.0), (0.30001, 1.0), (0.30002, -1.0), (0.7, 0.5), (1.9, 2.0)];
    let ch = Channel::from_keys(keys.iter().map(|&(t, v)| Key::new(t, v))).unwrap();
    let mut clip = Clip::new((0.0, 2.0));
    clip.push("x", ch.clone()).unwrap();
    let compiled = CompiledClip::compile(&clip);
    let mut times: Vec<f64> = (0..=4000).map(|i| i as f64 * 0.0005).collect();
    times.extend((0..300).map(|i| 0.2999 + i as f64 * 1e-6));
    times.extend(keys.iter().map(|k| k.0));
    lands_on_the_right_segment(&compiled, &ch, &times);
}

/// The one-channel `compiled` clip of `ch` at `times`, one pose a call and in a batch:
/// the same bits, within the compiled form's bound of the channel.
fn lands_on_the_right_segment(compiled: &CompiledClip, ch: &Channel, times: &[f64]) {
    let mut contexts = vec![compiled.instance(); times.len()];
    let mut batch = vec![0.0f32; times.len()];
    compiled.poses_at(times, &mut contexts, &mut batch).unwrap();
    let mut ctx = compiled.instance();
    for (&t, &b) in times.iter().zip(&batch) {
        let mut one = [0.0f32];
        compiled.pose_at(t, &mut ctx, &mut one).unwrap();
        let want = ch.evaluate(t);
        assert_eq!(b.to_bits(), one[0].to_bits(), "t = {t}");
        assert!(
            (b as f64 - want).abs() <= 1e-5 * want.abs() + 1e-6,
            "t = {t}: {b} vs {want}"
        );
    }
}

/// More segments than the grid's cells may be (a million: here 1.1 million keys a
/// microsecond apart, in a clip of 10,000 s): compiling used to panic on the cap, and the
/// cells over the clump hold 10,000 knots each, which the search crosses by bisection.
#[test]
fn compiled_search_past_the_grid_cap() {
    let n: u64 = 1_100_000;
    let keys = (0..n).map(|i| Key::new(i as f64 * 1e-6, ((i * 7919) % 1000) as f64 / 1000.0));
    let ch = Channel::from_keys(keys).unwrap();
    let mut clip = Clip::new((0.0, 1e4));
    clip.push("x", ch.clone()).unwrap();
    let compiled = CompiledClip::compile(&clip);
    assert_eq!(compiled.exact_channels(), 0, "tabulated, not left to the exact path");
    let mut rng = 0x2545_f491_4f6c_dd1du64;
    let mut times: Vec<f64> = (0..4000)
        .map(|_| {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            (rng % 1_200_000) as f64 * 1e-6 + 0.25e-6
        })
        .collect();
    times.extend([0.0, 1.099999, 5.0, 9999.0]);
    lands_on_the_right_segment(&compiled, &ch, &times);
}
