//! A 72-channel clip (shaped like the course's wasp walk) played by 1000 instances at
//! 60 fps, sequentially and at random times, in three forms: channels with cursors,
//! the compiled clip, and baked poses; on one and two threads.
//!
//! One iteration evaluates one frame for every instance: 72,000 channel-samples.
//! The bytes of each form are printed once at the start.

use animcurve::baked::BakedClip;
use animcurve::compiled::{CompiledClip, CompiledInstance};
use animcurve::Playback;
use animcurve::{Channel, Clip, Cursor, Extrapolation, Key, Pose};
use criterion::{black_box, criterion_group, criterion_main, Criterion};

const CHANNELS: usize = 72;
const PLAYERS: usize = 1000;
/// Frames played per measured iteration (half a second at 60 fps).
const FRAMES: usize = 30;

mod common;
use common::{frame_group, frame_sets, frame_sets_by, timed, Lcg};

/// Like wasp_walk.anim: a third of the channels hold one key, the rest 5 to 9 smooth keys
/// over a 4 s cycle.
fn synthetic_clip() -> Clip {
    synthetic_clip_with(Extrapolation::Cycle)
}

/// The synthetic clip with its moving channels extrapolated by `mode` on both sides.
fn synthetic_clip_with(mode: Extrapolation) -> Clip {
    let mut rng = Lcg(3);
    let mut clip = Clip::new((0.0, 4.0));
    for c in 0..CHANNELS {
        let ch = if c % 3 == 0 {
            Channel::from_keys([Key::new(0.0, rng.unit())]).unwrap()
        } else {
            let n = 5 + (c % 5);
            let keys: Vec<Key> = (0..n)
                .map(|k| Key::new(4.0 * k as f64 / (n - 1) as f64, rng.unit() * 2.0 - 1.0))
                .collect();
            Channel::from_keys(keys).unwrap().with_extrapolation(mode, mode)
        };
        clip.push(format!("dof{c}"), ch).unwrap();
    }
    clip
}

fn channel_bytes(clip: &Clip) -> usize {
    clip.channels()
        .iter()
        .filter_map(|c| c.as_keyframe())
        .map(|c| c.len() * (std::mem::size_of::<Key>() + std::mem::size_of::<animcurve::Span>() + 8 + 4) + 160)
        .sum()
}

fn bench(c: &mut Criterion) {
    let clip = synthetic_clip();
    let compiled = CompiledClip::compile(&clip);
    let baked = BakedClip::bake(&clip, 60.0).unwrap();
    println!(
        "bytes: channels {} (keys + spans + search index), compiled {} (+ {} per instance context), baked {} ({} frames)",
        channel_bytes(&clip),
        compiled.bytes(),
        compiled.instance().bytes(),
        baked.bytes(),
        baked.frames()
    );
    let range = clip.range();
    let mut rng = Lcg(9);
    let start: Vec<f64> = (0..PLAYERS).map(|_| rng.unit() * 4.0).collect();
    let mut cursors = vec![vec![Cursor::default(); CHANNELS]; PLAYERS];
    let mut poses = vec![Pose::zeros(CHANNELS); PLAYERS];
    let mut contexts: Vec<CompiledInstance> = (0..PLAYERS).map(|_| compiled.instance()).collect();
    let mut out32 = vec![vec![0.0f32; CHANNELS]; PLAYERS];
    let mut pose_block = vec![0.0f32; CHANNELS * PLAYERS];
    // A stand-in second part for forms with one piece of per-instance state.
    let mut unit = vec![(); PLAYERS];

    let mut group = frame_group(c, "clip_72ch_1000_players", CHANNELS * PLAYERS * FRAMES);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    for order in ["sequential", "random"] {
        let sets = frame_sets(&start, range, order, FRAMES);
        for threads in [1usize, 2] {
            // One form: its name, its two parts of per-instance state (items per instance),
            // and how it plays one frame of its instances.
            macro_rules! form {
                ($name:literal, $a:ident, $a_per:expr, $b:ident, $b_per:expr, $play:expr) => {
                    group.bench_function(format!("{}/{order}/{threads}t", $name), |bench| {
                        bench.iter_custom(|iters| {
                            let t = timed(
                                &pool, threads, PLAYERS, iters, &sets, &mut $a, $a_per, &mut $b, $b_per, &$play,
                            );
                            black_box((&$a, &$b));
                            t
                        })
                    })
                };
            }
            form!(
                "channels",
                cursors,
                1,
                poses,
                1,
                |ts: &[f64], cur: &mut [Vec<Cursor>], pos: &mut [Pose]| {
                    for ((c, p), &t) in cur.iter_mut().zip(pos.iter_mut()).zip(ts) {
                        let _ = clip.evaluate_with(t, c, p);
                    }
                }
            );
            form!(
                "compiled",
                contexts,
                1,
                out32,
                1,
                |ts: &[f64], ctx: &mut [CompiledInstance], out: &mut [Vec<f32>]| {
                    for ((c, p), &t) in ctx.iter_mut().zip(out.iter_mut()).zip(ts) {
                        compiled.pose_at(t, c, p).unwrap();
                    }
                }
            );
            form!(
                "baked",
                out32,
                1,
                unit,
                1,
                |ts: &[f64], out: &mut [Vec<f32>], _: &mut [()]| {
                    for (p, &t) in out.iter_mut().zip(ts) {
                        baked.sample(t, p);
                    }
                }
            );
            // The engine's layout: all instances' poses in one block, one call per frame.
            form!(
                "compiled_batch",
                contexts,
                1,
                pose_block,
                CHANNELS,
                |ts: &[f64], ctx: &mut [CompiledInstance], out: &mut [f32]| {
                    compiled.poses_at(ts, ctx, out).unwrap()
                }
            );
            form!(
                "baked_batch",
                pose_block,
                CHANNELS,
                unit,
                1,
                |ts: &[f64], out: &mut [f32], _: &mut [()]| { baked.sample_many(ts, out) }
            );
        }
    }
    group.finish();
}

/// 1000 instances of the 72-channel clip looping at 60 fps: one player each, against a
/// mixer of two layers each (the clip and a copy half a cycle on, blended at 0.4), every
/// frame advancing and writing the pose. One thread.
fn bench_mixer(c: &mut Criterion) {
    use animcurve::clip::mixer::{Blend, Mixer};
    use animcurve::{PlayMode, Player};
    use std::sync::Arc;
    let clip = Arc::new(synthetic_clip());
    let mut group = frame_group(c, "mixer_72ch_1000_instances", CHANNELS * PLAYERS);
    let mut rng = Lcg(5);
    let starts: Vec<f64> = (0..PLAYERS).map(|_| rng.unit() * 4.0).collect();
    let player = |t: f64| {
        let mut p = Player::new(clip.clone()).with_mode(PlayMode::Loop);
        p.seek(t);
        p
    };
    let mut players: Vec<Player> = starts.iter().map(|&t| player(t)).collect();
    let mut mixers: Vec<Mixer> = starts
        .iter()
        .map(|&t| {
            let mut m = Mixer::new(&clip);
            m.add_layer(player(t), Blend::Override);
            m.add_layer(player(t + 2.0), Blend::Override);
            m.set_weight(1, 0.4).unwrap();
            m
        })
        .collect();
    let mut poses = vec![Pose::for_clip(&clip); PLAYERS];
    group.bench_function("one_clip_player", |b| {
        b.iter(|| {
            for (p, pose) in players.iter_mut().zip(poses.iter_mut()) {
                p.advance(1.0 / 60.0);
                p.evaluate(pose);
            }
            black_box(&poses);
        })
    });
    group.bench_function("two_layer_mixer", |b| {
        b.iter(|| {
            for (m, pose) in mixers.iter_mut().zip(poses.iter_mut()) {
                m.advance(1.0 / 60.0);
                m.evaluate(pose);
            }
            black_box(&poses);
        })
    });
    // The compiled forms: one clip a frame per instance, against a two-layer compiled
    // mixer (the clip and a copy half a cycle on, at 0.4); the same clip times each.
    use animcurve::compiled_mixer::CompiledMixer;
    let compiled = Arc::new(CompiledClip::compile(&clip));
    let mut compiled_mixers: Vec<CompiledMixer> = (0..PLAYERS)
        .map(|_| {
            let mut m = CompiledMixer::new(&compiled);
            m.add_layer(compiled.clone(), Blend::Override).unwrap();
            m.add_layer(compiled.clone(), Blend::Override).unwrap();
            m.set_weight(1, 0.4).unwrap();
            m
        })
        .collect();
    let mut instances: Vec<Vec<CompiledInstance>> = compiled_mixers.iter().map(|m| m.instances()).collect();
    let mut out = vec![vec![0f32; CHANNELS]; PLAYERS];
    let range = clip.range();
    let mut clock = 0.0;
    group.bench_function("compiled_one_clip", |b| {
        b.iter(|| {
            clock += 1.0 / 60.0;
            for ((s, instance), pose) in starts.iter().zip(instances.iter_mut()).zip(out.iter_mut()) {
                let t = animcurve::play_time(PlayMode::Loop, range, s + clock);
                compiled.pose_at(t, &mut instance[0], pose).unwrap();
            }
            black_box(&out);
        })
    });
    group.bench_function("compiled_two_layer_mixer", |b| {
        b.iter(|| {
            clock += 1.0 / 60.0;
            for (((s, m), instance), pose) in starts
                .iter()
                .zip(compiled_mixers.iter_mut())
                .zip(instances.iter_mut())
                .zip(out.iter_mut())
            {
                let t = [
                    animcurve::play_time(PlayMode::Loop, range, s + clock),
                    animcurve::play_time(PlayMode::Loop, range, s + clock + 2.0),
                ];
                m.pose_at(&t, instance, pose).unwrap();
            }
            black_box(&out);
        })
    });
    group.finish();
}

/// The compiled clip played through its channels' own extrapolation: 1000 instances at
/// 60 fps ten copies after the range (forwards, or backwards), times not folded by a
/// player, against the same frames folded into the range; cycle and bounce clips.
fn bench_compiled_loops(c: &mut Criterion) {
    let mut group = frame_group(c, "compiled_loops_72ch_1000", CHANNELS * PLAYERS * FRAMES);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let mut rng = Lcg(9);
    let start: Vec<f64> = (0..PLAYERS).map(|_| rng.unit() * 4.0).collect();
    for (name, mode) in [("cycle", Extrapolation::Cycle), ("bounce", Extrapolation::Bounce)] {
        let clip = synthetic_clip_with(mode);
        let compiled = CompiledClip::compile(&clip);
        let mut contexts: Vec<CompiledInstance> = (0..PLAYERS).map(|_| compiled.instance()).collect();
        let mut pose_block = vec![0.0f32; CHANNELS * PLAYERS];
        let mut poses = vec![vec![0.0f32; CHANNELS]; PLAYERS];
        for (play, direction, folded) in [
            ("in_range", 1.0, true),
            ("copies", 1.0, false),
            ("copies_backwards", -1.0, false),
        ] {
            let mode = if name == "cycle" {
                animcurve::PlayMode::Loop
            } else {
                animcurve::PlayMode::PingPong
            };
            // The same positions either way: ten copies on, folded by a player or not.
            let sets = frame_sets_by(&start, FRAMES, |s, frame| {
                let t = 40.0 + s + direction * frame / 60.0;
                if folded {
                    animcurve::play_time(mode, clip.range(), t)
                } else {
                    t
                }
            });
            group.bench_function(format!("{name}/{play}/batch"), |bench| {
                bench.iter_custom(|iters| {
                    let play = |ts: &[f64], ctx: &mut [CompiledInstance], out: &mut [f32]| {
                        compiled.poses_at(ts, ctx, out).unwrap()
                    };
                    timed(
                        &pool,
                        1,
                        PLAYERS,
                        iters,
                        &sets,
                        &mut contexts,
                        1,
                        &mut pose_block,
                        CHANNELS,
                        &play,
                    )
                })
            });
            group.bench_function(format!("{name}/{play}/one_call"), |bench| {
                bench.iter_custom(|iters| {
                    let play = |ts: &[f64], ctx: &mut [CompiledInstance], out: &mut [Vec<f32>]| {
                        for ((c, p), &t) in ctx.iter_mut().zip(out.iter_mut()).zip(ts) {
                            compiled.pose_at(t, c, p).unwrap();
                        }
                    };
                    timed(&pool, 1, PLAYERS, iters, &sets, &mut contexts, 1, &mut poses, 1, &play)
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench, bench_mixer, bench_compiled_loops);
criterion_main!(benches);
