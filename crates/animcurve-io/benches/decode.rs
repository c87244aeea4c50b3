//! Decoding compressed motion capture: a whole frame (every channel at one frame time),
//! frame after frame and in a shuffled order, for 131_01.bvh compressed at 0.01, 0.1 and 1
//! degree, through each channel's `evaluate` and through `PackedClip` (kept compressed in
//! memory; its bytes are printed). Also the raw channels and the fitted keyframes of the
//! same clip, for comparison.
//! Skips (prints why) when ../shared/data is absent.

use animcurve::compress::compress_clip;
use animcurve::fit::fit_clip;
use animcurve::packed::PackedClip;
use animcurve::{Clip, Cursor};
use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};

fn frames(clip: &Clip, times: &[f64], out: &mut [f64]) {
    let n = clip.len();
    let mut cursors = vec![Cursor::default(); n];
    for (row, &t) in out.chunks_mut(n).zip(times) {
        for ((o, ch), c) in row.iter_mut().zip(clip.channels()).zip(cursors.iter_mut()) {
            *o = ch.sample(t, animcurve::Query::Value, c);
        }
    }
}

fn bench(c: &mut Criterion) {
    let Some(dir) = animcurve_io::shared_data::dir() else {
        return;
    };
    let bvh = animcurve_io::bvh::load(dir.join("bvh/131_01.bvh")).unwrap();
    let raw = bvh.to_clip().unwrap();
    let times: Vec<f64> = (0..bvh.frames()).map(|f| f as f64 * bvh.frame_time).collect();
    let n = raw.len();
    let mut shuffled = times.clone();
    let mut seed = 9u64;
    for i in (1..shuffled.len()).rev() {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        shuffled.swap(i, (seed >> 33) as usize % (i + 1));
    }
    let mut out = vec![0.0; n * times.len()];
    let mut group = c.benchmark_group("decode_131_01_whole_frames");
    group.sample_size(20);
    group.measurement_time(std::time::Duration::from_secs(2));
    group.throughput(Throughput::Elements((n * times.len()) as u64));
    group.bench_function("raw_f64", |b| b.iter(|| frames(&raw, &times, black_box(&mut out))));
    for tol in [0.01, 0.1, 1.0] {
        let packed = compress_clip(&raw, |_| tol, 1.0 / 60.0, |_| {}).unwrap();
        group.bench_function(format!("compressed/{tol}"), |b| {
            b.iter(|| frames(&packed, &times, black_box(&mut out)))
        });
        // Kept compressed in memory: frame after frame, and frames in a shuffled order.
        let stream = PackedClip::new(&packed);
        eprintln!(
            "packed/{tol}: {} bytes in memory, {:.2}x f32 raw ({} bytes); cursor {} bytes",
            stream.bytes(),
            (4 * n * times.len()) as f64 / stream.bytes() as f64,
            4 * n * times.len(),
            stream.cursor().bytes()
        );
        for (order, times) in [("sequential", &times), ("random", &shuffled)] {
            let mut cursor = stream.cursor();
            group.bench_function(format!("packed_{order}/{tol}"), |b| {
                b.iter(|| {
                    for (row, &t) in out.chunks_mut(n).zip(times.iter()) {
                        stream.decode(t, &mut cursor, row).unwrap();
                    }
                    black_box(&out);
                })
            });
        }
        let (fitted, _) = fit_clip(&raw, |_| tol, 1.0 / 60.0, |_| {}).unwrap();
        group.bench_function(format!("fitted_keys/{tol}"), |b| {
            b.iter(|| frames(&fitted, &times, black_box(&mut out)))
        });
    }
    group.finish();
    let mut fit = c.benchmark_group("fit_131_01");
    fit.sample_size(10);
    fit.throughput(Throughput::Elements((n * times.len()) as u64));
    for tol in [0.01, 0.1, 1.0] {
        fit.bench_function(format!("one_thread/{tol}"), |b| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
            b.iter(|| pool.install(|| fit_clip(&raw, |_| tol, 1.0 / 60.0, |_| {}).unwrap()))
        });
    }
    fit.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
