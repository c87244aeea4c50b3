//! What the C ABI costs over the Rust calls it wraps (argument checks, the panic guard, a
//! call the compiler cannot inline): the channel bench's 1000-key curve, 1e6 samples,
//! through both, in one harness. `cargo bench -p animcurve-capi --bench abi`.

use std::ptr;

use animcurve::{Channel, Cursor, Extrapolation, Key};
use animcurve_c::*;
use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};

const KEYS: usize = 1000;
const SAMPLES: usize = 1_000_000;

// The channel bench's generator, so the curve and times are the same numbers.
#[path = "../../animcurve/benches/common/mod.rs"]
#[allow(dead_code)]
mod common;
use common::Lcg;

/// `benches/channel.rs`'s curve: 1000 smooth keys `0.5..1.5 x mean_gap` apart, cycling.
fn keys(mean_gap: f64) -> Vec<(f64, f64)> {
    let mut rng = Lcg(7);
    let mut t = 0.0;
    (0..KEYS)
        .map(|_| {
            t += mean_gap * (0.5 + rng.unit());
            (t, rng.unit() * 2.0 - 1.0)
        })
        .collect()
}

fn rust_channel(keys: &[(f64, f64)]) -> Channel {
    Channel::from_keys(keys.iter().map(|&(t, v)| Key::new(t, v)))
        .unwrap()
        .with_extrapolation(Extrapolation::Cycle, Extrapolation::Cycle)
}

fn c_channel(keys: &[(f64, f64)]) -> *mut ac_channel {
    let mut ch = ptr::null_mut();
    // SAFETY: every pointer is ours and live; the words are NUL-terminated.
    unsafe {
        assert_eq!(ac_channel_new(&mut ch), ac_status::AC_OK);
        for &(t, v) in keys {
            assert_eq!(ac_channel_insert_key(ch, t, v, ptr::null_mut()), ac_status::AC_OK);
        }
        let cycle = c"cycle".as_ptr();
        assert_eq!(ac_channel_set_extrapolation(ch, cycle, cycle), ac_status::AC_OK);
    }
    ch
}

fn bench(c: &mut Criterion) {
    let long = keys(SAMPLES as f64 / 60.0 / KEYS as f64);
    let short = keys(0.1);
    let (rust_long, rust_short) = (rust_channel(&long), rust_channel(&short));
    let (c_long, c_short) = (c_channel(&long), c_channel(&short));
    let frames: Vec<f64> = (0..SAMPLES).map(|i| long[0].0 + i as f64 / 60.0).collect();
    let mut rng = Lcg(11);
    let (t0, t1) = (short[0].0, short[KEYS - 1].0);
    let random: Vec<f64> = (0..SAMPLES).map(|_| t0 + (t1 - t0) * rng.unit()).collect();
    let mut out = vec![0.0; SAMPLES];

    let mut group = c.benchmark_group("abi_channel_1000_keys");
    group.sample_size(10);
    group.warm_up_time(std::time::Duration::from_millis(500));
    group.measurement_time(std::time::Duration::from_secs(2));
    group.throughput(Throughput::Elements(SAMPLES as u64));
    group.bench_function("rust/cursor/in_range_60fps", |b| {
        b.iter(|| {
            let mut cursor = Cursor::default();
            for (o, &t) in out.iter_mut().zip(&frames) {
                *o = rust_long.evaluate_with(t, &mut cursor);
            }
            black_box(&out);
        })
    });
    group.bench_function("c/cursor/in_range_60fps", |b| {
        let mut cursor = ptr::null_mut();
        // SAFETY: live handles, one thread; `out` has room for every sample.
        unsafe { ac_cursor_new(&mut cursor) };
        b.iter(|| {
            for (o, &t) in out.iter_mut().zip(&frames) {
                unsafe { ac_channel_sample(c_long, cursor, AC_QUERY_VALUE, t, o) };
            }
            black_box(&out);
        });
        unsafe { ac_cursor_free(cursor) };
    });
    group.bench_function("rust/batch/in_range_60fps", |b| {
        b.iter(|| {
            rust_long.evaluate_many_with(&frames, &mut out, &mut Cursor::default());
            black_box(&out);
        })
    });
    group.bench_function("c/batch/in_range_60fps", |b| {
        b.iter(|| {
            // SAFETY: as above.
            unsafe { ac_channel_evaluate_many(c_long, AC_QUERY_VALUE, frames.as_ptr(), SAMPLES, out.as_mut_ptr()) };
            black_box(&out);
        })
    });
    group.bench_function("rust/evaluate/random", |b| {
        b.iter(|| {
            for (o, &t) in out.iter_mut().zip(&random) {
                *o = rust_short.evaluate(t);
            }
            black_box(&out);
        })
    });
    group.bench_function("c/evaluate/random", |b| {
        b.iter(|| {
            for (o, &t) in out.iter_mut().zip(&random) {
                // SAFETY: as above.
                unsafe { ac_channel_evaluate(c_short, AC_QUERY_VALUE, t, o) };
            }
            black_box(&out);
        })
    });
    group.finish();
    // SAFETY: made above, freed once.
    unsafe {
        ac_channel_free(c_long);
        ac_channel_free(c_short);
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
