//! The compiled mixer: each layer's blend equal to its formula computed here from the
//! layers' own compiled poses, and the whole stack within the compiled bound of the `f64`
//! mixer playing the same clips at the same times.

use std::sync::Arc;

use animcurve::clip::mixer::{Blend, Mixer, MixerError, RotationBlend};
use animcurve::compiled::{CompiledClip, RotationRows};
use animcurve::compiled_mixer::CompiledMixer;
use animcurve::rotation::{angle_between, RotationChannel};
use animcurve::{Channel, Clip, Extrapolation, Key, PlayMode, Playback, Player, Pose};
use glam::DQuat;
use proptest::prelude::*;

/// Three channels (one held) and two rotation tracks over `(0, 2)`, from `seed`.
fn clip(seed: f64) -> Clip {
    let mut clip = Clip::new((0.0, 2.0));
    for c in 0..3 {
        let keys: Vec<Key> = if c == 1 {
            vec![Key::new(0.0, seed)]
        } else {
            (0..5)
                .map(|k| Key::new(0.5 * k as f64, ((k + c) as f64 * 1.7 + seed).sin() * 2.0))
                .collect()
        };
        let ch = Channel::from_keys(keys)
            .unwrap()
            .with_extrapolation(Extrapolation::Cycle, Extrapolation::Cycle);
        clip.push(format!("c{c}"), ch).unwrap();
    }
    for r in 0..2 {
        let q = |k: f64| DQuat::from_euler(glam::EulerRot::ZYX, seed + k, 0.3 * k * (r + 1) as f64, -0.2 * k);
        // Three keys of large turns, or, for half the seeds, keys every 0.05 s.
        let track = if (seed * 10.0) as i64 % 2 == 0 {
            RotationChannel::new(vec![0.0, 0.8, 2.0], vec![q(0.0), q(1.0), q(0.4)]).unwrap()
        } else {
            let times: Vec<f64> = (0..=40).map(|i| 0.05 * i as f64).collect();
            let values = times.iter().map(|t| q(0.5 * (2.0 * t).sin())).collect();
            RotationChannel::new(times, values).unwrap()
        };
        clip.push_rotation(format!("j{r}"), track).unwrap();
    }
    clip
}

fn quat(p: &[f32]) -> DQuat {
    DQuat::from_xyzw(p[1] as f64, p[2] as f64, p[3] as f64, p[0] as f64)
}

fn compiled_pose(clip: &CompiledClip, t: f64) -> Vec<f32> {
    let mut pose = vec![0f32; clip.channels()];
    clip.pose_at(t, &mut clip.instance(), &mut pose).unwrap();
    pose
}

/// The f64 nlerp from `a` toward `b` on the shorter arc.
fn nlerp(a: DQuat, b: DQuat, w: f64) -> DQuat {
    let b = if a.dot(b) < 0.0 { -b } else { b };
    (a * (1.0 - w) + b * w).normalize()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(150))]

    #[test]
    fn each_layer_blends_by_its_formula(
        t in (0.01f64..1.99, 0.01f64..1.99),
        w in prop::sample::select(vec![0.0, 0.35, 1.0]),
        additive in any::<bool>(),
        masked in any::<bool>(),
        reference in 0.0f64..2.0,
    ) {
        let (a, b) = (Arc::new(CompiledClip::compile(&clip(0.1))), Arc::new(CompiledClip::compile(&clip(0.9))));
        let mut mixer = CompiledMixer::new(&a);
        mixer.add_layer(a.clone(), Blend::Override).unwrap();
        let blend = if additive { Blend::Additive } else { Blend::Override };
        mixer.add_layer(b.clone(), blend).unwrap();
        mixer.set_weight(1, w).unwrap();
        mixer.set_reference_time(1, reference).unwrap();
        let (mask, rmask) = ([1.0, 0.5, 0.0], [0.25, 1.0]);
        if masked {
            mixer.set_mask(1, &mask, &rmask).unwrap();
        }
        let mut pose = vec![0f32; mixer.columns()];
        mixer.pose_at(&[t.0, t.1], &mut mixer.instances(), &mut pose).unwrap();
        let (pa, pb, pr) = (compiled_pose(&a, t.0), compiled_pose(&b, t.1), compiled_pose(&b, reference));
        for c in 0..3 {
            let wc = if masked { w * mask[c] } else { w } as f32;
            let want = if wc == 0.0 {
                pa[c]
            } else if additive {
                pa[c] + wc * (pb[c] - pr[c])
            } else if wc >= 1.0 {
                pb[c]
            } else {
                pa[c] + wc * (pb[c] - pa[c])
            };
            prop_assert_eq!(pose[c].to_bits(), want.to_bits(), "channel {}", c);
        }
        for r in 0..2 {
            let wr = if masked { w * rmask[r] } else { w };
            let (qa, qb, qr) = (quat(&pa[3 + 4 * r..]), quat(&pb[3 + 4 * r..]), quat(&pr[3 + 4 * r..]));
            let want = if wr == 0.0 {
                qa
            } else if additive {
                (qa * nlerp(DQuat::IDENTITY, qr.conjugate() * qb, wr)).normalize()
            } else {
                nlerp(qa, qb, wr)
            };
            let e = angle_between(quat(&pose[3 + 4 * r..]), want);
            prop_assert!(e < 1e-6, "track {}: {} rad", r, e);
        }
    }

    #[test]
    fn the_stack_plays_as_the_f64_mixer(
        t in (0.01f64..1.99, 0.01f64..1.99),
        w in (0.0f64..1.0, 0.0f64..1.0),
        additive in any::<bool>(),
    ) {
        let clips = [Arc::new(clip(0.2)), Arc::new(clip(1.3))];
        // The sparse keys as cubic rows, the dense ones as compiling picks (linear rows):
        // a layer of each kind of table.
        let tables = [
            Arc::new(CompiledClip::compile_as(&clips[0], RotationRows::Cubic)),
            Arc::new(CompiledClip::compile(&clips[1])),
        ];
        let rows = tables.iter().map(|c| c.rotation_rows()).collect::<Vec<_>>();
        prop_assert_eq!(rows, vec![RotationRows::Cubic, RotationRows::Linear], "a layer of each kind of table");
        let blend = if additive { Blend::Additive } else { Blend::Override };
        let mut compiled = CompiledMixer::new(&CompiledClip::compile(&clips[0]));
        let mut exact = Mixer::new(&clips[0]).with_rotation_blend(RotationBlend::Nlerp);
        for (k, (clip, time)) in clips.iter().zip([t.0, t.1]).enumerate() {
            let how = if k == 0 { Blend::Override } else { blend };
            compiled.add_layer(tables[k].clone(), how).unwrap();
            let mut player = Player::new(clip.clone()).with_mode(PlayMode::Loop);
            player.seek(time);
            exact.add_layer(player, how);
        }
        for (k, weight) in [w.0, w.1].into_iter().enumerate() {
            compiled.set_weight(k, weight).unwrap();
            exact.set_weight(k, weight).unwrap();
        }
        let mut pose = vec![0f32; compiled.columns()];
        compiled.pose_at(&[t.0, t.1], &mut compiled.instances(), &mut pose).unwrap();
        let mut want = Pose::for_clip(&clips[0]);
        exact.evaluate(&mut want);
        for (c, &v) in want.values.iter().enumerate() {
            prop_assert!((pose[c] as f64 - v).abs() <= 1e-5 * v.abs() + 2e-6, "channel {}: {} vs {}", c, pose[c], v);
        }
        if !additive {
            // Additive rotations: the f64 mixer scales by slerp, the compiled one by nlerp.
            for (r, &q) in want.rotations.iter().enumerate() {
                let e = angle_between(quat(&pose[3 + 4 * r..]), q);
                prop_assert!(e <= 2e-5, "track {}: {} rad", r, e);
            }
        }
    }
}

#[test]
fn a_mixer_refuses_what_does_not_fit() {
    let mut mixer = CompiledMixer::new(&CompiledClip::compile(&clip(0.0)));
    let mut other = Clip::new((0.0, 1.0));
    other
        .push("x", Channel::from_keys([Key::new(0.0, 1.0)]).unwrap())
        .unwrap();
    let e = mixer
        .add_layer(Arc::new(CompiledClip::compile(&other)), Blend::Override)
        .unwrap_err();
    assert_eq!(
        e.to_string(),
        "the layer has 1 channel and 0 rotation tracks; the mixer's poses have 3 channels and 2 rotation tracks"
    );
    mixer
        .add_layer(Arc::new(CompiledClip::compile(&clip(0.0))), Blend::Override)
        .unwrap();
    assert_eq!(
        mixer.set_weight(0, 1.5).unwrap_err().to_string(),
        "a layer weight must be a number from 0 to 1, found 1.5"
    );
    assert_eq!(mixer.set_weight(3, 0.5).unwrap_err(), MixerError::NoLayer(3, 1));
    assert_eq!(
        MixerError::NoLayer(3, 1).to_string(),
        "no layer 3: the mixer has 1 layer"
    );
    assert_eq!(
        MixerError::NoLayer(5, 2).to_string(),
        "no layer 5: the mixer has 2 layers"
    );
    assert!(mixer.set_mask(0, &[1.0], &[1.0, 1.0]).is_err());
    assert!(mixer.set_reference_time(0, f64::NAN).is_err());
    let mut pose = vec![0f32; mixer.columns()];
    let e = mixer
        .pose_at(&[0.5, 0.7], &mut mixer.instances(), &mut pose)
        .unwrap_err();
    assert_eq!(e.to_string(), "the layer times holds 2 values; it needs 1");
    // Every layer at weight 0: the rest pose.
    mixer.set_weight(0, 0.0).unwrap();
    pose.fill(7.0);
    mixer.pose_at(&[0.5], &mut mixer.instances(), &mut pose).unwrap();
    assert_eq!(pose, [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
}
