//! Players for real scenes: events (against a brute-force walk over every position),
//! root motion (against the channels' own `cycle_offset` extrapolation) and mixers
//! (against the blend formulas computed here, with glam's own slerp as the rotation
//! oracle), for every play mode, across loop wraps, backwards and at weights 0 and 1.

use std::sync::Arc;

use animcurve::clip::mixer::{Blend, Mixer, RotationBlend};
use animcurve::rotation::RotationChannel;
use animcurve::{play_time, Channel, Clip, Extrapolation, Key, PlayMode, Player, Pose, RootMotion};
use glam::{DQuat, DVec3};
use proptest::prelude::*;

/// Everything on a grid of 1/128 s, so positions and play times are exact.
const GRID: f64 = 1.0 / 128.0;

fn clip_with_markers(length_eighths: u32, markers: &[u32]) -> Clip {
    let length = length_eighths as f64 / 8.0;
    let mut clip = Clip::new((0.5, 0.5 + length));
    for (i, &m) in markers.iter().enumerate() {
        // Markers on the 1/64 grid inside the range (ends included).
        let t = 0.5 + (m as f64 / 64.0).min(length);
        clip.add_marker(format!("m{i}"), t).unwrap();
    }
    clip
}

/// Whether the marker at `m` sits at position `p`: the play mode maps `p` to `m` (a loop
/// never shows its end, so an end marker sits where it wraps: at the start's places);
/// playing once, only at `m` itself.
fn sits(mode: PlayMode, range: (f64, f64), p: f64, m: f64) -> bool {
    match mode {
        PlayMode::Once => p == m,
        PlayMode::Loop if m == range.1 => play_time(mode, range, p) == range.0,
        _ => play_time(mode, range, p) == m,
    }
}

fn brute_force(clip: &Clip, mode: PlayMode, from: f64, to: f64) -> Vec<(f64, usize)> {
    let mut out = Vec::new();
    let steps = ((to - from) / GRID).round() as i64;
    let dir = steps.signum();
    // Forward: the grid points in (from, to], in order; backward: those in [to, from).
    let points: Vec<f64> = (1..=steps.abs()).map(|k| from + (dir * k) as f64 * GRID).collect();
    for p in points {
        for (i, m) in clip.markers().iter().enumerate() {
            if sits(mode, clip.range(), p, m.time) {
                out.push((p, i));
            }
        }
    }
    out
}

fn mode() -> impl Strategy<Value = PlayMode> {
    prop::sample::select(vec![PlayMode::Once, PlayMode::Loop, PlayMode::PingPong])
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, .. ProptestConfig::default() })]

    #[test]
    fn every_marker_crossed_is_reported_once_in_order(
        length in 1u32..12,
        markers in prop::collection::vec(0u32..100, 1..5),
        mode in mode(),
        start in -400i64..400,
        steps in prop::collection::vec(-300i64..300, 1..12),
    ) {
        let clip = Arc::new(clip_with_markers(length, &markers));
        let mut player = Player::new(clip.clone()).with_mode(mode);
        player.seek(start as f64 * GRID);
        for s in steps {
            let from = player.position();
            let mut got = Vec::new();
            player.advance_with_events(s as f64 * GRID, 1_000_000, |e| got.push((e.position, e.marker))).unwrap();
            let want = brute_force(&clip, mode, from, player.position());
            prop_assert_eq!(&got, &want, "{:?} from {} by {}", mode, from, s as f64 * GRID);
        }
    }
}

#[test]
fn a_huge_step_is_refused_whole() {
    let clip = Arc::new(clip_with_markers(8, &[10, 20]));
    let mut player = Player::new(clip).with_mode(PlayMode::Loop);
    let err = player.advance_with_events(1e9, 1000, |_| {}).unwrap_err();
    assert!(err.to_string().contains("more than the limit of 1000"), "{err}");
    assert_eq!(player.position(), 0.5, "the player did not move");
    assert!(Clip::new((0.0, 1.0))
        .add_marker("late", 2.0)
        .unwrap_err()
        .to_string()
        .contains("[0, 1], found 2"));
}

fn walk_clip() -> Clip {
    // x walks 0 -> 2 over the range [0, 1] and keeps climbing in its copies; yaw turns.
    let mut clip = Clip::new((0.0, 1.0));
    let x = Channel::from_keys([Key::new(0.0, 0.0), Key::new(0.4, 0.9), Key::new(1.0, 2.0)])
        .unwrap()
        .with_extrapolation(Extrapolation::CycleOffset, Extrapolation::CycleOffset);
    let yaw = Channel::from_keys([Key::new(0.0, 0.0), Key::new(1.0, 30.0)])
        .unwrap()
        .with_extrapolation(Extrapolation::CycleOffset, Extrapolation::CycleOffset);
    let bob = Channel::from_keys([Key::new(0.0, 1.0), Key::new(0.5, 1.2), Key::new(1.0, 1.0)]).unwrap();
    clip.push("root.tx", x).unwrap();
    clip.push("root.ty", bob).unwrap();
    clip.push("root.yaw", yaw).unwrap();
    clip
}

#[test]
fn root_motion_accumulates_across_loop_wraps_as_cycle_offset_does() {
    let clip = Arc::new(walk_clip());
    let root = RootMotion {
        translation: [Some(0), Some(1), None],
        heading: Some(2),
    };
    for (speed, dt) in [(1.0, 0.37), (1.0, 2.9), (-1.0, 0.23), (1.7, 0.05)] {
        let mut player = Player::new(clip.clone()).with_mode(PlayMode::Loop).with_speed(speed);
        player.seek(0.2);
        let (mut x, mut yaw, mut y) = (0.0, 0.0, 0.0);
        for _ in 0..40 {
            let d = player.advance_with_root(dt, &root);
            x += d.translation[0];
            y += d.translation[1];
            yaw += d.heading;
            assert_eq!(d.translation[2], 0.0);
        }
        let (p0, p1) = (0.2, player.position());
        let ch = |i: usize, t: f64| clip.channel(i).unwrap().evaluate(t);
        // The channel's own cycle_offset copies are the reference for the loop.
        assert!((x - (ch(0, p1) - ch(0, p0))).abs() < 1e-9, "x {x} at speed {speed}");
        assert!((yaw - (ch(2, p1) - ch(2, p0))).abs() < 1e-9, "yaw {yaw}");
        // The bob has no net change: it only moves within the loop.
        let t = |p| play_time(PlayMode::Loop, (0.0, 1.0), p);
        assert!((y - (ch(1, t(p1)) - ch(1, t(p0)))).abs() < 1e-12, "y {y}");
    }
    // Ping-pong walks back on its backward legs: no net motion over a whole cycle.
    let mut player = Player::new(clip.clone()).with_mode(PlayMode::PingPong);
    let mut x = 0.0;
    for _ in 0..20 {
        x += player.advance_with_root(0.1, &root).translation[0];
    }
    assert!(x.abs() < 1e-12, "{x}");
}

/// Two clips of different lengths with the same channels and a rotation track.
fn two_clips() -> (Arc<Clip>, Arc<Clip>) {
    let make = |length: f64, scale: f64, turn: f64| {
        let mut clip = Clip::new((0.0, length));
        for (i, name) in ["hip.ty", "arm.rz", "leg.rx"].iter().enumerate() {
            let keys = (0..=4).map(|k| Key::new(length * k as f64 / 4.0, scale * ((i + k) as f64 * 0.7).sin()));
            clip.push(*name, Channel::from_keys(keys).unwrap()).unwrap();
        }
        let q = |a: f64| DQuat::from_axis_angle(DVec3::new(1.0, 2.0, 0.5).normalize(), a);
        let track =
            RotationChannel::new(vec![0.0, length / 2.0, length], vec![q(0.0), q(turn), q(0.3 * turn)]).unwrap();
        clip.push_rotation("arm", track).unwrap();
        Arc::new(clip)
    };
    (make(1.0, 1.0, 1.2), make(0.7, 2.5, -0.8))
}

/// How far apart two rotations are, as quaternion components (q and -q are one rotation;
/// glam's `angle_between` goes through acos and cannot resolve below 1e-8).
fn gap(p: DQuat, q: DQuat) -> f64 {
    (p - q).length().min((p + q).length())
}

fn pose_at(clip: &Clip, t: f64) -> Pose {
    let mut pose = Pose::for_clip(clip);
    clip.evaluate(t, &mut pose);
    pose
}

#[test]
fn a_two_layer_blend_is_the_weighted_formula_in_every_mode() {
    let (walk, run) = two_clips();
    for mode in [PlayMode::Once, PlayMode::Loop, PlayMode::PingPong] {
        for w in [0.0, 0.35, 1.0] {
            for rotation_blend in [RotationBlend::Slerp, RotationBlend::Nlerp] {
                let mut mixer = Mixer::new(&walk).with_rotation_blend(rotation_blend);
                mixer.add_layer(Player::new(walk.clone()).with_mode(mode), Blend::Override);
                mixer.add_layer(
                    Player::new(run.clone()).with_mode(mode).with_speed(1.3),
                    Blend::Override,
                );
                mixer.set_weight(1, w).unwrap();
                let mut pose = Pose::default();
                let mut position = 0.0;
                for _ in 0..30 {
                    mixer.advance(0.11);
                    position += 0.11;
                    mixer.evaluate(&mut pose);
                    // The players' clip times (play_time of their positions, 0.11 s a step,
                    // the run 1.3 times as fast), to the ulp.
                    let (ta, tb) = (
                        mixer.player(0).unwrap().clip_time(),
                        mixer.player(1).unwrap().clip_time(),
                    );
                    assert!((ta - play_time(mode, walk.range(), position)).abs() < 1e-12);
                    assert!((tb - play_time(mode, run.range(), position * 1.3)).abs() < 1e-12);
                    let (a, b) = (pose_at(&walk, ta), pose_at(&run, tb));
                    for i in 0..3 {
                        let want = (1.0 - w) * a[i] + w * b[i];
                        assert!((pose[i] - want).abs() <= 1e-12, "{mode:?} w={w} channel {i}");
                    }
                    let want = match rotation_blend {
                        RotationBlend::Slerp => a.rotations[0].slerp(b.rotations[0], w),
                        RotationBlend::Nlerp => a.rotations[0].lerp(b.rotations[0], w),
                    };
                    let want = want.normalize();
                    let gap = gap(pose.rotations[0], want);
                    assert!(gap <= 1e-12, "{mode:?} {rotation_blend:?} w={w}: {gap}");
                    if w == 0.0 {
                        assert_eq!(pose.values, a.values, "weight 0 leaves the base exactly");
                    }
                    if w == 1.0 {
                        assert_eq!(pose.values, b.values, "weight 1 is the layer exactly");
                    }
                }
            }
        }
    }
}

#[test]
fn additive_masked_synced_and_faded_layers() {
    let (walk, run) = two_clips();
    let mut mixer = Mixer::new(&walk);
    mixer.add_layer(Player::new(walk.clone()).with_mode(PlayMode::Loop), Blend::Override);
    mixer.add_layer(Player::new(run.clone()).with_mode(PlayMode::Loop), Blend::Additive);
    mixer.set_weight(1, 0.5).unwrap();
    mixer.set_reference_time(1, 0.2).unwrap();
    mixer
        .set_mask(1, |name| if name.starts_with("arm") { 1.0 } else { 0.0 })
        .unwrap();
    mixer.sync(1, Some(0)).unwrap();
    let reference = pose_at(&run, 0.2);
    let mut pose = Pose::default();
    for step in 1..=25 {
        mixer.advance(0.13);
        mixer.evaluate(&mut pose);
        let t = mixer.player(0).unwrap().clip_time();
        assert!((t - play_time(PlayMode::Loop, (0.0, 1.0), 0.13 * step as f64)).abs() < 1e-12);
        let a = pose_at(&walk, t);
        // Synced: the run at the walk's phase.
        let b = pose_at(&run, mixer.player(1).unwrap().clip_time());
        assert!((mixer.player(1).unwrap().clip_time() - t * 0.7).abs() < 1e-12);
        assert!(
            (pose[1] - (a[1] + 0.5 * (b[1] - reference[1]))).abs() < 1e-12,
            "arm adds"
        );
        assert_eq!(pose[0], a[0], "the hip is masked out");
        let delta = reference.rotations[0].conjugate() * b.rotations[0];
        let want = a.rotations[0] * DQuat::IDENTITY.slerp(delta, 0.5);
        assert!(gap(pose.rotations[0], want) < 1e-12, "{}", gap(pose.rotations[0], want));
    }
    // A crossfade reaches its target along the ease curve, exactly at the end.
    let mut fade = Mixer::new(&walk);
    fade.add_layer(Player::new(walk.clone()), Blend::Override);
    fade.add_layer(Player::new(run.clone()), Blend::Override);
    fade.set_weight(1, 0.0).unwrap();
    fade.crossfade(0, 1, 1.0).unwrap();
    fade.advance(0.5);
    assert!(
        (fade.weight(1).unwrap() - 0.5).abs() < 1e-12,
        "smooth-step is half way at half time"
    );
    fade.advance(0.6);
    assert_eq!((fade.weight(0), fade.weight(1)), (Some(0.0), Some(1.0)));
    assert!(fade.set_weight(2, 0.5).unwrap_err().to_string().contains("no layer 2"));
    assert!(fade
        .set_weight(1, 1.5)
        .unwrap_err()
        .to_string()
        .contains("from 0 to 1, found 1.5"));
    assert!(fade.sync(0, Some(0)).is_err());
}
