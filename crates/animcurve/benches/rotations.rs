//! A 50-joint clip of rotation tracks (a 4 s loop keyed at 30 fps, slerp between keys)
//! played by 1000 instances at 60 fps, sequentially (from random starts, and from whole frames,
//! where every other frame falls on a key) and at random times: the f64 tracks, the compiled
//! clip (f32, within 1e-5 rad) and baked poses (nlerp of 60 fps frames); one
//! pose at a time and all instances in one call; on one and two threads.
//!
//! One iteration evaluates one frame for every instance: 50,000 joint-samples, so the
//! per-sample figure is nanoseconds per joint-sample.

use animcurve::baked::BakedClip;
use animcurve::compiled::{CompiledClip, CompiledInstance};
use animcurve::rotation::{euler_to_quat, EulerOrder, RotationChannel};
use animcurve::{Clip, Cursor, Extrapolation, Playback, Pose};
use criterion::{black_box, criterion_group, criterion_main, Criterion};

const JOINTS: usize = 50;
const PLAYERS: usize = 1000;
/// Frames played per measured iteration (half a second at 60 fps).
const FRAMES: usize = 30;

mod common;
use common::{frame_group, frame_sets, timed, Lcg};

/// Each joint swings on three sines of its own (up to 60 degrees, one to three cycles in
/// the loop), keyed every 1/30 s, cycled.
fn synthetic_clip() -> Clip {
    let mut rng = Lcg(5);
    let mut clip = Clip::new((0.0, 4.0));
    let order: EulerOrder = "ZXY".parse().unwrap();
    for j in 0..JOINTS {
        let waves: Vec<(f64, f64, f64)> = (0..3)
            .map(|_| {
                (
                    rng.unit() * 1.0,
                    1.0 + (rng.unit() * 3.0).floor(),
                    rng.unit() * std::f64::consts::TAU,
                )
            })
            .collect();
        let times: Vec<f64> = (0..=120).map(|k| k as f64 / 30.0).collect();
        let values = times
            .iter()
            .map(|&t| {
                let a = |i: usize| waves[i].0 * (std::f64::consts::TAU * waves[i].1 * t / 4.0 + waves[i].2).sin();
                euler_to_quat([a(0), a(1), a(2)], order)
            })
            .collect();
        let track = RotationChannel::new(times, values)
            .unwrap()
            .with_extrapolation(Extrapolation::Cycle, Extrapolation::Cycle);
        clip.push_rotation(format!("joint{j}.rotation"), track).unwrap();
    }
    clip
}

fn bench(c: &mut Criterion) {
    let clip = synthetic_clip();
    let compiled = CompiledClip::compile(&clip);
    let baked = BakedClip::bake(&clip, 60.0).unwrap();
    assert_eq!(compiled.exact_rotations(), 0, "the table holds every track");
    println!(
        "bytes: compiled {} ({:?} rows, {} segments; + {} per instance), baked {} ({} frames)",
        compiled.bytes(),
        compiled.rotation_rows(),
        compiled.segments(),
        compiled.instance().bytes(),
        baked.bytes(),
        baked.frames()
    );
    let values = compiled.channels();
    let range = clip.range();
    let mut rng = Lcg(9);
    let start: Vec<f64> = (0..PLAYERS).map(|_| rng.unit() * 4.0).collect();
    let mut cursors = vec![Vec::<Cursor>::new(); PLAYERS];
    let mut poses = vec![Pose::for_clip(&clip); PLAYERS];
    let mut contexts: Vec<CompiledInstance> = (0..PLAYERS).map(|_| compiled.instance()).collect();
    let mut out32 = vec![vec![0.0f32; values]; PLAYERS];
    let mut pose_block = vec![0.0f32; values * PLAYERS];
    let mut unit = vec![(); PLAYERS];

    let mut group = frame_group(c, "rotations_50j_1000_players", JOINTS * PLAYERS * FRAMES);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    // "aligned": sequential play from whole frames, so every other frame of the 30 fps keys
    // falls exactly on a key (a clip played from its start, or at its own rate).
    let aligned: Vec<f64> = start.iter().map(|s| (s * 60.0).floor() / 60.0).collect();
    for order in ["sequential", "random", "aligned"] {
        let sets = if order == "aligned" {
            frame_sets(&aligned, range, "sequential", FRAMES)
        } else {
            frame_sets(&start, range, order, FRAMES)
        };
        for threads in [1usize, 2] {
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
                "tracks_f64",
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
            form!(
                "compiled_batch",
                contexts,
                1,
                pose_block,
                values,
                |ts: &[f64], ctx: &mut [CompiledInstance], out: &mut [f32]| {
                    compiled.poses_at(ts, ctx, out).unwrap()
                }
            );
            form!(
                "baked_batch",
                pose_block,
                values,
                unit,
                1,
                |ts: &[f64], out: &mut [f32], _: &mut [()]| { baked.sample_many(ts, out) }
            );
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
