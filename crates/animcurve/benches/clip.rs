//! A 72-channel clip (shaped like the course's wasp walk) played by 1000 instances at
//! 60 fps, sequentially and at random times, in three forms: channels with cursors,
//! the compiled clip, and baked poses; on one and two threads.
//!
//! One iteration evaluates one frame for every instance: 72,000 channel-samples.
//! The bytes of each form are printed once at the start.

use animcurve::baked::BakedClip;
use animcurve::compiled::{CompiledClip, CompiledContext};
use animcurve::{play_time, Channel, Clip, Cursor, Extrapolation, Key, PlayMode, Pose};
use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};
use rayon::prelude::*;

const CHANNELS: usize = 72;
const PLAYERS: usize = 1000;
/// Frames played per measured iteration (half a second at 60 fps).
const FRAMES: usize = 30;

mod common;
use common::Lcg;

/// Like wasp_walk.anim: a third of the channels hold one key, the rest 5 to 9 smooth keys
/// over a 4 s cycle.
fn synthetic_clip() -> Clip {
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
            Channel::from_keys(keys)
                .unwrap()
                .with_extrapolation(Extrapolation::Cycle, Extrapolation::Cycle)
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

/// The per-instance state a form plays with: `a` and `b` hold `a_per` and `b_per` items per
/// instance. One thread plays every instance; two take half the instances each (disjoint
/// parts of both, so no locking). `play` gets its instances' range and their parts.
#[allow(clippy::too_many_arguments)]
fn split<A: Send, B: Send>(
    pool: &rayon::ThreadPool,
    threads: usize,
    a: &mut [A],
    a_per: usize,
    b: &mut [B],
    b_per: usize,
    play: &(impl Fn(std::ops::Range<usize>, &mut [A], &mut [B]) + Sync),
) {
    if threads == 1 {
        play(0..PLAYERS, a, b);
        return;
    }
    let chunk = PLAYERS / threads;
    pool.install(|| {
        a.par_chunks_mut(chunk * a_per)
            .zip(b.par_chunks_mut(chunk * b_per))
            .enumerate()
            .for_each(|(k, (a, b))| play(k * chunk..(k + 1) * chunk, a, b))
    });
}

fn bench(c: &mut Criterion) {
    let clip = synthetic_clip();
    let compiled = CompiledClip::compile(&clip);
    let baked = BakedClip::bake(&clip, 60.0).unwrap();
    println!(
        "bytes: channels {} (keys + spans + search index), compiled {} (+ {} per instance context), baked {} ({} frames)",
        channel_bytes(&clip),
        compiled.bytes(),
        compiled.context().bytes(),
        baked.bytes(),
        baked.frames()
    );
    let range = clip.range();
    let mut rng = Lcg(9);
    let start: Vec<f64> = (0..PLAYERS).map(|_| rng.unit() * 4.0).collect();
    let mut cursors = vec![vec![Cursor::default(); CHANNELS]; PLAYERS];
    let mut poses = vec![Pose::zeros(CHANNELS); PLAYERS];
    let mut contexts: Vec<CompiledContext> = (0..PLAYERS).map(|_| compiled.context()).collect();
    let mut out32 = vec![vec![0.0f32; CHANNELS]; PLAYERS];
    let mut pose_block = vec![0.0f32; CHANNELS * PLAYERS];
    // A stand-in second part for forms with one piece of per-instance state.
    let mut unit = vec![(); PLAYERS];

    let mut group = c.benchmark_group("clip_72ch_1000_players");
    group.sample_size(20);
    group.warm_up_time(std::time::Duration::from_millis(500));
    group.measurement_time(std::time::Duration::from_secs(2));
    group.throughput(Throughput::Elements((CHANNELS * PLAYERS * FRAMES) as u64));
    // One iteration plays FRAMES frames for every instance (every instance per frame, as a
    // game loop does). One thread is a plain loop; two split the instances between cores.
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    for order in ["sequential", "random"] {
        let mut frame = 0u64;
        let frame_times = |frame: &mut u64| -> Vec<Vec<f64>> {
            (0..FRAMES)
                .map(|_| {
                    *frame += 1;
                    let mut r = Lcg(*frame);
                    start
                        .iter()
                        .map(|&s| {
                            let position = if order == "sequential" {
                                s + *frame as f64 / 60.0
                            } else {
                                r.unit() * 4.0
                            };
                            play_time(PlayMode::Loop, range, position)
                        })
                        .collect()
                })
                .collect()
        };
        for threads in [1usize, 2] {
            let batch = criterion::BatchSize::SmallInput;
            group.bench_function(format!("channels/{order}/{threads}t"), |b| {
                b.iter_batched(
                    || frame_times(&mut frame),
                    |frames| {
                        split(&pool, threads, &mut cursors, 1, &mut poses, 1, &|players, cur, pos| {
                            for ts in &frames {
                                for ((c, p), &t) in cur.iter_mut().zip(pos.iter_mut()).zip(&ts[players.clone()]) {
                                    let _ = clip.evaluate_with(t, c, p);
                                }
                            }
                        });
                        black_box(&poses);
                    },
                    batch,
                )
            });
            group.bench_function(format!("compiled/{order}/{threads}t"), |b| {
                b.iter_batched(
                    || frame_times(&mut frame),
                    |frames| {
                        split(&pool, threads, &mut contexts, 1, &mut out32, 1, &|players, ctx, out| {
                            for ts in &frames {
                                for ((c, p), &t) in ctx.iter_mut().zip(out.iter_mut()).zip(&ts[players.clone()]) {
                                    compiled.sample(c, t, p);
                                }
                            }
                        });
                        black_box(&out32);
                    },
                    batch,
                )
            });
            group.bench_function(format!("baked/{order}/{threads}t"), |b| {
                b.iter_batched(
                    || frame_times(&mut frame),
                    |frames| {
                        split(&pool, threads, &mut out32, 1, &mut unit, 1, &|players, out, _| {
                            for ts in &frames {
                                for (p, &t) in out.iter_mut().zip(&ts[players.clone()]) {
                                    baked.sample(t, p);
                                }
                            }
                        });
                        black_box(&out32);
                    },
                    batch,
                )
            });
            // The engine's layout: all instances' poses in one block, one call per frame.
            group.bench_function(format!("compiled_batch/{order}/{threads}t"), |b| {
                b.iter_batched(
                    || frame_times(&mut frame),
                    |frames| {
                        split(
                            &pool,
                            threads,
                            &mut contexts,
                            1,
                            &mut pose_block,
                            CHANNELS,
                            &|players, ctx, out| {
                                for ts in &frames {
                                    compiled.sample_many(ctx, &ts[players.clone()], out);
                                }
                            },
                        );
                        black_box(&pose_block);
                    },
                    batch,
                )
            });
            group.bench_function(format!("baked_batch/{order}/{threads}t"), |b| {
                b.iter_batched(
                    || frame_times(&mut frame),
                    |frames| {
                        split(
                            &pool,
                            threads,
                            &mut pose_block,
                            CHANNELS,
                            &mut unit,
                            1,
                            &|players, out, _| {
                                for ts in &frames {
                                    baked.sample_many(&ts[players.clone()], out);
                                }
                            },
                        );
                        black_box(&pose_block);
                    },
                    batch,
                )
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
