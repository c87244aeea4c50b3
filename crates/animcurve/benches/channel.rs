//! One channel of 1000 keys evaluated at 1e6 times, for each span search.
//!
//! `make bench` runs this; docs/benchmarks.md quotes the medians. Per-sample cost is
//! the reported time divided by the batch size (criterion's `thrpt` line gives it as
//! elements per second).

use animcurve::{play_time, Channel, Cursor, Extrapolation, Key, PlayMode, SpanSearch};
use criterion::{black_box, criterion_group, criterion_main, BatchSize, Criterion, Throughput};

const KEYS: usize = 1000;
const SAMPLES: usize = 1_000_000;

mod common;
use common::Lcg;

/// 1000 smooth keys with gaps of `0.5..1.5 x mean_gap` seconds, cycling on both sides.
fn channel(mean_gap: f64) -> Channel {
    let mut rng = Lcg(7);
    let mut t = 0.0;
    let keys: Vec<Key> = (0..KEYS)
        .map(|_| {
            t += mean_gap * (0.5 + rng.unit());
            Key::new(t, rng.unit() * 2.0 - 1.0)
        })
        .collect();
    Channel::from_keys(keys)
        .unwrap()
        .with_extrapolation(Extrapolation::Cycle, Extrapolation::Cycle)
}

/// A baking loop: 1e6 sequential times `time(i)` in blocks of 1024, the block buffers
/// reused, so the batch call is measured rather than memory bandwidth.
fn blocks_of_1024(b: &mut criterion::Bencher, ch: &Channel, time: impl Fn(usize) -> f64) {
    let mut block = vec![0.0; 1024];
    let mut values = vec![0.0; 1024];
    b.iter(|| {
        let mut cursor = Cursor::default();
        for first in (0..SAMPLES).step_by(1024) {
            for (k, t) in block.iter_mut().enumerate() {
                *t = time(first + k);
            }
            ch.evaluate_many_with(&block, &mut values, &mut cursor);
            black_box(&values);
        }
    })
}

fn bench(c: &mut Criterion) {
    // A 100 s curve (keys ~0.1 s apart) and one long enough that 1e6 frames at 60 fps
    // (16,667 s) stay inside its key range (keys ~16.7 s apart).
    let short = channel(0.1);
    let long = channel(SAMPLES as f64 / 60.0 / KEYS as f64);
    let (t0, t1) = short.key_range().unwrap();
    let (l0, _) = long.key_range().unwrap();
    let mut rng = Lcg(11);
    let frames = |start: f64, step: f64| -> Vec<f64> { (0..SAMPLES).map(|i| start + i as f64 * step).collect() };
    let random: Vec<f64> = (0..SAMPLES).map(|_| t0 + (t1 - t0) * rng.unit()).collect();
    let cases: Vec<(&str, &Channel, Vec<f64>)> = vec![
        ("in_range_60fps", &long, frames(l0, 1.0 / 60.0)),
        ("dense_1000_per_span", &short, frames(t0, (t1 - t0) / SAMPLES as f64)),
        ("steps_0.25s", &short, frames(t0, 0.25)),
        ("cycled_60fps", &short, frames(t0, 1.0 / 60.0)),
        ("random", &short, random.clone()),
    ];
    let mut out = vec![0.0; SAMPLES];

    // Sequential playback as a player does it: the time computed each frame, the value
    // used at once. No 16 MB of input and output arrays to stream through memory.
    let mut generated = c.benchmark_group("channel_1000_keys_generated_times");
    generated.sample_size(10);
    generated.warm_up_time(std::time::Duration::from_millis(500));
    generated.measurement_time(std::time::Duration::from_secs(2));
    generated.throughput(Throughput::Elements(SAMPLES as u64));
    for (name, ch, step) in [
        ("in_range_60fps", &long, 1.0 / 60.0),
        ("dense_1000_per_span", &short, (t1 - t0) / SAMPLES as f64),
    ] {
        let origin = ch.key_range().unwrap().0;
        generated.bench_function(format!("cursor/{name}"), |b| {
            b.iter(|| {
                let mut cursor = Cursor::default();
                let mut sum = 0.0;
                for i in 0..SAMPLES {
                    sum += ch.evaluate_with(origin + i as f64 * step, &mut cursor);
                }
                black_box(sum)
            })
        });
    }
    // A baking loop: 1e6 sequential times in blocks of 1024, the block buffers reused, so
    // the batch call is measured rather than memory bandwidth.
    for (name, ch, step) in [
        ("in_range_60fps", &long, 1.0 / 60.0),
        ("dense_1000_per_span", &short, (t1 - t0) / SAMPLES as f64),
    ] {
        let origin = ch.key_range().unwrap().0;
        generated.bench_function(format!("cursor_batch_blocks_of_1024/{name}"), |b| {
            blocks_of_1024(b, ch, |i| origin + i as f64 * step)
        });
    }
    generated.finish();

    // The same 1e6 precomputed times read from memory, the values consumed as they are made
    // (evaluated into one 1024-value buffer that stays in L1, handed to black_box), against the floor
    // of streaming the arrays: copying 8 MB of times into 8 MB of values costs what it costs
    // whatever computes the values.
    let mut streamed = c.benchmark_group("channel_1000_keys_streamed");
    streamed.sample_size(10);
    streamed.warm_up_time(std::time::Duration::from_millis(500));
    streamed.measurement_time(std::time::Duration::from_secs(2));
    streamed.throughput(Throughput::Elements(SAMPLES as u64));
    for (name, ch, times) in cases.iter().take(2) {
        streamed.bench_function(format!("cursor_batch_consumed/{name}"), |b| {
            let mut values = vec![0.0; 1024];
            b.iter(|| {
                let mut cursor = Cursor::default();
                for block in times.chunks(1024) {
                    let v = &mut values[..block.len()];
                    ch.evaluate_many_with(block, v, &mut cursor);
                    black_box(&*v);
                }
            })
        });
    }
    streamed.bench_function("memory_floor_copy_times_to_values", |b| {
        let times = &cases[0].2;
        b.iter(|| {
            out.copy_from_slice(black_box(times));
            black_box(&out);
        })
    });
    streamed.finish();

    let mut group = c.benchmark_group("channel_1000_keys");
    group.sample_size(10);
    group.warm_up_time(std::time::Duration::from_millis(500));
    group.measurement_time(std::time::Duration::from_secs(2));
    group.throughput(Throughput::Elements(SAMPLES as u64));
    for (name, ch, times) in &cases {
        group.bench_function(format!("cursor/{name}"), |b| {
            b.iter(|| {
                let mut cursor = Cursor::default();
                for (o, &t) in out.iter_mut().zip(times) {
                    *o = ch.evaluate_with(t, &mut cursor);
                }
                black_box(&out);
            })
        });
        group.bench_function(format!("cursor_batch/{name}"), |b| {
            b.iter(|| {
                ch.evaluate_many_with(times, &mut out, &mut Cursor::default());
                black_box(&out);
            })
        });
        group.bench_function(format!("evaluate/{name}"), |b| {
            b.iter(|| {
                for (o, &t) in out.iter_mut().zip(times) {
                    *o = ch.evaluate(t);
                }
                black_box(&out);
            })
        });
        for (search_name, search) in [("binary", SpanSearch::Binary), ("grid", SpanSearch::Grid)] {
            group.bench_function(format!("{search_name}/{name}"), |b| {
                b.iter(|| {
                    for (o, &t) in out.iter_mut().zip(times) {
                        *o = ch.evaluate_searching(t, search);
                    }
                    black_box(&out);
                })
            });
        }
    }
    group.finish();

    // The linear scan walks ~500 keys a sample: measured on 1e4 times to keep the run short.
    let mut linear = c.benchmark_group("channel_1000_keys_linear_scan");
    linear.sample_size(10);
    linear.throughput(Throughput::Elements(10_000));
    linear.bench_function("linear/random", |b| {
        b.iter_batched(
            || random[..10_000].to_vec(),
            |times| {
                times
                    .iter()
                    .map(|&t| short.evaluate_searching(t, SpanSearch::Linear))
                    .sum::<f64>()
            },
            BatchSize::LargeInput,
        )
    });
    linear.finish();

    // Loops: the 100 s curve played at 60 fps for 1e6 frames through its copies (about
    // 166 of them) in each cycling mode, forwards and backwards, against the same frames
    // folded into the key range as a player folds them (`play_time`: a loop's or a ping
    // pong's local times, in the order they are played; `in_range` for the cycles
    // forwards, `in_range_backwards`, `in_range_pingpong` and its backwards for the
    // others): the copy a cursor remembers should make every mode cost what in-range play
    // of the same samples costs. Every case reads its times from an array made
    // beforehand, so none pays for computing them (the fold's remainder would cost
    // in-range play alone about 3 ns a sample). Each reference meets the keys at the
    // phases its copies do: folding the frame's index instead (one phase 166 times, whose
    // span crossings the branch predictor learns) read 0.8 times the batch cost, and a
    // ping pong's phases, forwards and mirrored, are harder to predict than a loop's.
    let mut loops = c.benchmark_group("channel_1000_keys_loops_60fps");
    loops.sample_size(10);
    loops.warm_up_time(std::time::Duration::from_millis(500));
    loops.measurement_time(std::time::Duration::from_secs(2));
    loops.throughput(Throughput::Elements(SAMPLES as u64));
    let folded = move |i: usize| play_time(PlayMode::Loop, (t0, t1), t0 + i as f64 / 60.0);
    // (name, the channel's modes on both sides, direction, the player's fold or none)
    let modes = [
        ("in_range", Extrapolation::Constant, 1.0, Some(PlayMode::Loop)),
        (
            "in_range_backwards",
            Extrapolation::Constant,
            -1.0,
            Some(PlayMode::Loop),
        ),
        (
            "in_range_pingpong",
            Extrapolation::Constant,
            1.0,
            Some(PlayMode::PingPong),
        ),
        (
            "in_range_pingpong_backwards",
            Extrapolation::Constant,
            -1.0,
            Some(PlayMode::PingPong),
        ),
        ("cycle", Extrapolation::Cycle, 1.0, None),
        ("cycle_offset", Extrapolation::CycleOffset, 1.0, None),
        ("bounce", Extrapolation::Bounce, 1.0, None),
        ("cycle_backwards", Extrapolation::Cycle, -1.0, None),
        ("bounce_backwards", Extrapolation::Bounce, -1.0, None),
    ];
    for (name, mode, direction, fold) in modes {
        let ch = short.clone().with_extrapolation(mode, mode);
        // (Whole blocks of 1024 for the batch loop: a few times past the million.)
        let times: Vec<f64> = (0..SAMPLES.next_multiple_of(1024))
            .map(|i| {
                let t = if direction > 0.0 {
                    t0 + i as f64 / 60.0
                } else {
                    t1 - i as f64 / 60.0
                };
                fold.map_or(t, |fold| play_time(fold, (t0, t1), t))
            })
            .collect();
        loops.bench_function(format!("cursor/{name}"), |b| {
            b.iter(|| {
                let mut cursor = Cursor::default();
                let mut sum = 0.0;
                for &t in &times[..SAMPLES] {
                    sum += ch.evaluate_with(t, &mut cursor);
                }
                black_box(sum)
            })
        });
        loops.bench_function(format!("cursor_batch_blocks_of_1024/{name}"), |b| {
            blocks_of_1024(b, &ch, |i| times[i])
        });
    }
    loops.finish();

    // Weighted tangents: the same 100 s curve with every handle 0.2 to 0.6 of its span
    // (Bezier spans, solved for the parameter per sample) beside the Hermite one.
    let weighted = {
        let mut rng = Lcg(13);
        let keys: Vec<Key> = short
            .keys()
            .iter()
            .enumerate()
            .map(|(i, k)| {
                let gap =
                    |j: usize| (short.keys()[j.min(KEYS - 1)].time - short.keys()[j.saturating_sub(1)].time).abs();
                let w = |g: f64, u: f64| g * (0.2 + 0.4 * u);
                Key::fixed(k.time, k.value, k.tangent_in, k.tangent_out)
                    .weights(Some(w(gap(i), rng.unit())), Some(w(gap(i + 1), rng.unit())))
            })
            .collect();
        Channel::from_keys(keys)
            .unwrap()
            .with_extrapolation(Extrapolation::Cycle, Extrapolation::Cycle)
    };
    let mut bezier = c.benchmark_group("channel_1000_keys_weighted");
    bezier.sample_size(10);
    bezier.warm_up_time(std::time::Duration::from_millis(500));
    bezier.measurement_time(std::time::Duration::from_secs(2));
    bezier.throughput(Throughput::Elements(SAMPLES as u64));
    // Steady play inside the range too (60 fps, a cursor on a span for about six
    // samples, the loops' fold of the time): what a weighted span costs when no search
    // hides it.
    // And the same frames unfolded, through the channel's cycled copies (the loops'
    // `cycle` beside their `in_range`).
    let in_range_60fps: Vec<f64> = (0..SAMPLES).map(folded).collect();
    let cycle_60fps: Vec<f64> = (0..SAMPLES).map(|i| t0 + i as f64 / 60.0).collect();
    for (name, times) in [
        ("steps_0.25s", frames(t0, 0.25)),
        ("random", random.clone()),
        ("in_range_60fps", in_range_60fps),
        ("cycle_60fps", cycle_60fps),
    ] {
        for (kind, ch) in [("hermite", &short), ("weighted", &weighted)] {
            bezier.bench_function(format!("cursor/{kind}/{name}"), |b| {
                b.iter(|| {
                    let mut cursor = Cursor::default();
                    for (o, &t) in out.iter_mut().zip(&times) {
                        *o = ch.evaluate_with(t, &mut cursor);
                    }
                    black_box(&out);
                })
            });
            // (Whole blocks: the last wraps to the first times, a few hundred past the
            // million.)
            let whole: Vec<f64> = times
                .iter()
                .cycle()
                .take(SAMPLES.next_multiple_of(1024))
                .copied()
                .collect();
            bezier.bench_function(format!("cursor_batch_blocks_of_1024/{kind}/{name}"), |b| {
                blocks_of_1024(b, ch, |i| whole[i])
            });
        }
    }
    bezier.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
