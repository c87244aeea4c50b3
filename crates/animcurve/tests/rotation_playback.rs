//! Rotation tracks in the playback forms: the compiled table within 1e-5 rad of the f64
//! tracks at any time, the baked frames played as nlerp, and scalar channels beside them
//! giving the very bits they give alone.

use animcurve::baked::BakedClip;
use animcurve::compiled::{CompiledClip, RotationRows};
use animcurve::rotation::{angle_between, AngularTangent, RotationChannel, RotationInterpolation};
use animcurve::{Channel, Clip, Extrapolation, Key, Playback};
use glam::{DQuat, DVec3};
use proptest::prelude::*;

fn quat_of(values: &[f32]) -> DQuat {
    DQuat::from_xyzw(values[1] as f64, values[2] as f64, values[3] as f64, values[0] as f64)
}

fn unit_quat() -> impl Strategy<Value = DQuat> {
    (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0)
        .prop_filter("not too short", |(x, y, z, w)| x * x + y * y + z * z + w * w > 0.01)
        .prop_map(|(x, y, z, w)| DQuat::from_xyzw(x, y, z, w).normalize())
}

fn track() -> impl Strategy<Value = RotationChannel> {
    let mode = prop::sample::select(vec![
        Extrapolation::Constant,
        Extrapolation::Linear,
        Extrapolation::Cycle,
        Extrapolation::CycleOffset,
        Extrapolation::Bounce,
    ]);
    (
        prop::collection::vec(
            (0.05f64..0.6, unit_quat(), -3.0f64..3.0, prop::bool::weighted(0.1)),
            1..8,
        ),
        prop::sample::select(RotationInterpolation::ALL.to_vec()),
        mode.clone(),
        mode,
    )
        .prop_map(|(keys, how, before, after)| {
            let mut t = 0.0;
            let mut times = Vec::new();
            for (i, k) in keys.iter().enumerate() {
                // Now and then a jump: two keys at one time.
                if !(k.3 && i > 0) {
                    t += k.0;
                }
                times.push(t);
            }
            // No three keys at one time.
            for i in 2..times.len() {
                if times[i] == times[i - 2] {
                    times[i] += 0.01;
                    for later in &mut times[i + 1..] {
                        *later += 0.01;
                    }
                }
            }
            let values = keys.iter().map(|k| k.1).collect();
            let ch = RotationChannel::with_interpolation(times, values, how).unwrap();
            let ch = match how {
                RotationInterpolation::CubicSpline => ch
                    .with_tangents(keys.iter().map(|k| (k.1 * k.2, k.1 * (-k.2))).collect())
                    .unwrap(),
                RotationInterpolation::Spline => ch
                    .with_angular_tangents(
                        keys.iter()
                            .map(|k| {
                                (
                                    AngularTangent::Smooth,
                                    AngularTangent::Fixed(DVec3::new(k.2, 0.5, -k.2)),
                                )
                            })
                            .collect(),
                    )
                    .unwrap(),
                _ => ch,
            };
            ch.with_extrapolation(before, after)
        })
}

fn clip_of(tracks: &[RotationChannel], range: (f64, f64)) -> Clip {
    let mut clip = Clip::new(range);
    clip.push(
        "x",
        Channel::from_keys([Key::new(0.0, 1.0), Key::new(0.7, -2.0)]).unwrap(),
    )
    .unwrap();
    for (i, t) in tracks.iter().enumerate() {
        clip.push_rotation(format!("j{i}.rotation"), t.clone()).unwrap();
    }
    clip
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn compiled_rotations_stay_within_the_bound(
        tracks in prop::collection::vec(track(), 1..4),
        start in -1.0f64..0.5,
        length in 0.1f64..4.0,
        us in prop::collection::vec(-0.5f64..1.5, 20),
    ) {
        let clip = clip_of(&tracks, (start, start + length));
        let compiled = CompiledClip::compile(&clip);
        // Without copies the table holds every track (none left to exact evaluation); a
        // copy's seam can fall a rounding away from its knot and send a track there.
        let copies = tracks.iter().any(|t| {
            let (b, a) = t.extrapolation();
            ![b, a].iter().all(|m| matches!(m, Extrapolation::Constant | Extrapolation::Linear))
        });
        if !copies {
            prop_assert_eq!(compiled.exact_rotations(), 0);
        }
        let mut instance = compiled.instance();
        let mut pose = vec![0f32; compiled.channels()];
        prop_assert_eq!(pose.len(), 1 + 4 * tracks.len());
        // Random times, the knots themselves, and the batch call on the same times.
        let mut times: Vec<f64> = us.iter().map(|u| start + u * length).collect();
        for t in &tracks {
            times.extend(t.times().iter().copied());
        }
        let mut batch = vec![0f32; times.len() * compiled.channels()];
        compiled.poses_at(&times, &mut vec![compiled.instance(); times.len()], &mut batch).unwrap();
        for (i, &t) in times.iter().enumerate() {
            compiled.pose_at(t, &mut instance, &mut pose).unwrap();
            prop_assert_eq!(&pose[..], &batch[i * pose.len()..(i + 1) * pose.len()], "t = {}", t);
            for (r, track) in tracks.iter().enumerate() {
                let exact = track.evaluate(t);
                let got = quat_of(&pose[1 + 4 * r..]);
                // Unit to the f32 rounding (the runtime normalizes with one Newton step,
                // which the compile-time bound on the table's lengths makes enough).
                let n: f64 = pose[1 + 4 * r..5 + 4 * r].iter().map(|&x| x as f64 * x as f64).sum();
                prop_assert!((n - 1.0).abs() <= 5e-7, "track {} at t = {}: length squared {}", r, t, n);
                let e = angle_between(got, exact);
                // The f32 rounding of an exact value is itself about 1e-7 rad.
                prop_assert!(e <= 1e-5, "track {} at t = {}: {} rad ({:?} vs {:?})", r, t, e, got, exact);
            }
        }
    }

    #[test]
    fn baked_rotations_are_the_nlerp_of_their_frames(tracks in prop::collection::vec(track(), 1..3), rate in 5.0f64..60.0, us in prop::collection::vec(0.0f64..1.0, 10)) {
        let clip = clip_of(&tracks, (0.0, 2.0));
        let baked = BakedClip::bake(&clip, rate).unwrap();
        let mut pose = vec![0f32; baked.channels()];
        for u in us {
            let t = u * 2.0;
            baked.pose_at(t, &mut Default::default(), &mut pose).unwrap();
            let f = ((t * rate).floor() as usize).min(baked.frames() - 2);
            let w = t * rate - f as f64;
            for (r, track) in tracks.iter().enumerate() {
                // Independently: the two frames' rotations from the f64 track, the second in
                // the first one's hemisphere, mixed and normalized.
                let (a, b) = (track.evaluate(f as f64 / rate), track.evaluate((f + 1) as f64 / rate));
                let b = if a.dot(b) < 0.0 { -b } else { b };
                let want = (a * (1.0 - w) + b * w).normalize();
                let got = quat_of(&pose[1 + 4 * r..]);
                prop_assert!(angle_between(got, want) <= 2e-6, "t = {}: {:?} vs {:?}", t, got, want);
            }
        }
        // Back to a clip: the tracks keyed at the frames, played as nlerp, give the same.
        let back = baked.to_clip().unwrap();
        prop_assert_eq!(back.rotation_count(), tracks.len());
        prop_assert_eq!(back.rotations()[0].interpolation(), RotationInterpolation::Nlerp);
    }
}

#[test]
fn scalar_channels_give_the_same_bits_beside_rotation_tracks() {
    let mut alone = Clip::new((0.0, 3.0));
    for (i, k) in [0.3, 1.1, 2.9].iter().enumerate() {
        alone
            .push(
                format!("c{i}"),
                Channel::from_keys([Key::new(0.0, 0.0), Key::new(*k, 1.0 + *k), Key::new(3.0, -1.0)]).unwrap(),
            )
            .unwrap();
    }
    // Keys where the channels have theirs, turns small enough for linear rows without
    // extra knots: the same knots, the same table columns for the scalars. (Larger turns
    // add knots for the rotations, and the scalars' rows are then cut there too: other
    // bits, the same bound.)
    let mut both = alone.clone();
    let turn = RotationChannel::new(
        vec![0.0, 0.3, 1.1, 2.9, 3.0],
        [0.0, 0.02, 0.005, 0.015, 0.01].map(DQuat::from_rotation_y).to_vec(),
    )
    .unwrap();
    both.push_rotation("r", turn.clone()).unwrap();
    let (a, b) = (CompiledClip::compile(&alone), CompiledClip::compile(&both));
    assert_eq!(b.exact_rotations(), 0);
    assert_eq!((b.rotation_rows(), b.segments()), (RotationRows::Linear, a.segments()));
    let (mut pa, mut pb) = (vec![0f32; 3], vec![0f32; 7]);
    let (ba, bb) = (
        BakedClip::bake(&alone, 30.0).unwrap(),
        BakedClip::bake(&both, 30.0).unwrap(),
    );
    for i in 0..=300 {
        let t = i as f64 * 0.01 + 0.003;
        a.pose_at(t, &mut a.instance(), &mut pa).unwrap();
        b.pose_at(t, &mut b.instance(), &mut pb).unwrap();
        assert_eq!(pa[..], pb[..3], "t = {t}");
        assert!(angle_between(quat_of(&pb[3..]), turn.evaluate(t)) <= 1e-5, "t = {t}");
        ba.pose_at(t, &mut Default::default(), &mut pa).unwrap();
        bb.pose_at(t, &mut Default::default(), &mut pb).unwrap();
        assert_eq!(pa[..], pb[..3], "t = {t}");
    }
}

#[test]
fn long_turns_are_split_and_stay_within_the_bound() {
    let mut clip = Clip::new((0.0, 2.0));
    let turn = RotationChannel::new(
        vec![0.0, 0.5, 2.0],
        vec![
            DQuat::IDENTITY,
            DQuat::from_rotation_y(2.0),
            DQuat::from_rotation_x(-1.0),
        ],
    )
    .unwrap()
    .with_angular_tangents(vec![(AngularTangent::Smooth, AngularTangent::Smooth); 3])
    .unwrap();
    clip.push_rotation("r", turn.clone()).unwrap();
    let compiled = CompiledClip::compile(&clip);
    // Turns of 2 and about 2.2 rad: at least ceil(2 / 0.3) + ceil(2.2 / 0.3) segments.
    assert!(compiled.bytes() >= 15 * 16 * 4, "{}", compiled.bytes());
    assert_eq!(compiled.exact_rotations(), 0);
    let mut pose = [0f32; 4];
    let mut worst = 0.0f64;
    for i in 0..=2000 {
        let t = i as f64 * 0.001;
        compiled.pose_at(t, &mut compiled.instance(), &mut pose).unwrap();
        worst = worst.max(angle_between(quat_of(&pose), turn.evaluate(t)));
    }
    assert!(worst <= 1e-5, "{worst}");
}

/// The worst angle over `(a, b)` between `track` and the compiled clip's first track (the
/// clip has no scalar channels).
fn worst_angle(compiled: &CompiledClip, track: &RotationChannel, (a, b): (f64, f64)) -> f64 {
    let mut pose = vec![0f32; compiled.channels()];
    let mut instance = compiled.instance();
    (1..2000)
        .map(|i| {
            let t = a + (b - a) * i as f64 / 2000.0;
            compiled.pose_at(t, &mut instance, &mut pose).unwrap();
            angle_between(quat_of(&pose), track.evaluate(t))
        })
        .fold(0.0, f64::max)
}

#[test]
fn the_rows_follow_the_keys() {
    // A capture: a key every 1/120 s, turning up to 0.01 rad a key. Linear rows hold it
    // with a segment per key.
    let mut rng = 1u64;
    let mut unit = move || {
        rng = rng.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (rng >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let mut q = DQuat::IDENTITY;
    let mut keys = Vec::new();
    for _ in 0..=120 {
        keys.push(q);
        let axis = DVec3::new(unit(), unit(), unit()).normalize();
        q = (DQuat::from_axis_angle(axis, 0.02 * unit()) * q).normalize();
    }
    let times: Vec<f64> = (0..=120).map(|k| k as f64 / 120.0).collect();
    let capture = RotationChannel::new(times, keys).unwrap();
    let compiled = compiled_alone(&capture, (0.0, 1.0));
    assert_eq!(
        (compiled.rotation_rows(), compiled.segments()),
        (RotationRows::Linear, 120)
    );

    // Sparse keys of fast turns (1.5 rad a second, slerp): linear rows need several times
    // the cubic rows' knots. Eight such tracks fill a cubic block (128 numbers a row
    // against a linear row's 72), so the linear table would be past twice the cubic's
    // bytes: cubic rows. One such track alone has its cubic block padded to eight tracks
    // (128 numbers against 24): linear rows, within twice the bytes and reading a fifth.
    let turn = |r: usize| {
        let tilt = DQuat::from_rotation_z(0.1 * r as f64);
        RotationChannel::new(
            vec![0.0, 1.0, 2.0],
            vec![
                tilt,
                tilt * DQuat::from_rotation_y(1.5),
                tilt * DQuat::from_rotation_x(-1.5),
            ],
        )
        .unwrap()
    };
    let mut eight = Clip::new((0.0, 2.0));
    for r in 0..8 {
        eight.push_rotation(format!("r{r}"), turn(r)).unwrap();
    }
    let compiled = CompiledClip::compile(&eight);
    assert_eq!(
        (compiled.rotation_rows(), compiled.exact_rotations()),
        (RotationRows::Cubic, 0)
    );
    let linear = CompiledClip::compile_as(&eight, RotationRows::Linear);
    assert!(
        linear.bytes() > 2 * compiled.bytes(),
        "{} vs {}",
        linear.bytes(),
        compiled.bytes()
    );
    let alone = compiled_alone(&turn(0), (0.0, 2.0));
    assert_eq!(
        (alone.rotation_rows(), alone.exact_rotations()),
        (RotationRows::Linear, 0)
    );
}

/// `track` alone in a clip over `range`, compiled, and checked within the bound there.
fn compiled_alone(track: &RotationChannel, range: (f64, f64)) -> CompiledClip {
    let mut clip = Clip::new(range);
    clip.push_rotation("r", track.clone()).unwrap();
    let compiled = CompiledClip::compile(&clip);
    let worst = worst_angle(&compiled, track, range);
    assert!(worst <= 1e-5, "{worst} rad");
    compiled
}
