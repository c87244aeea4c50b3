//! Decoding compressed motion capture: a whole frame (every channel at one frame time),
//! frame after frame and in a shuffled order, for 131_01.bvh and test_mocapbank.bvh
//! compressed at 0.01, 0.1 and 1 degree, through `PackedClip` (kept compressed in memory;
//! its bytes and the file's are printed) for the clip chosen for size and the one chosen
//! for playback. For 131_01 also each channel's own `evaluate`, the raw channels and the
//! fitted keyframes, for comparison, and the fit's speed on one core.
//! Skips (prints why) when ../shared/data is absent.

use animcurve::compress::{compress_clip_preferring, Prefer};
use animcurve::fit::fit_clip;
use animcurve::packed::PackedClip;
use animcurve::Playback;
use animcurve::{AnyChannel, Clip, Cursor};
use criterion::measurement::WallTime;
use criterion::{black_box, criterion_group, criterion_main, BenchmarkGroup, Criterion, Throughput};

fn frames(clip: &Clip, times: &[f64], out: &mut [f64]) {
    let n = clip.len();
    let mut cursors = vec![Cursor::default(); n];
    for (row, &t) in out.chunks_mut(n).zip(times) {
        for ((o, ch), c) in row.iter_mut().zip(clip.channels()).zip(cursors.iter_mut()) {
            *o = ch.sample(t, animcurve::Query::Value, c);
        }
    }
}

/// `clip` through `PackedClip`, frames in order and shuffled; prints its sizes.
fn packed_benches(
    group: &mut BenchmarkGroup<WallTime>,
    name: &str,
    tol: f64,
    clip: &Clip,
    times: &[f64],
    shuffled: &[f64],
) {
    let n = clip.len();
    let mut out = vec![0.0; n * times.len()];
    let stream = PackedClip::new(clip);
    let file: usize = clip
        .channels()
        .iter()
        .map(|c| match c {
            AnyChannel::Compressed(c) => c.bytes(),
            _ => 0,
        })
        .sum();
    let raw_bytes = 4 * n * times.len();
    eprintln!(
        "{name}/{tol}: {} bytes in memory ({:.2}x f32 raw of {raw_bytes} bytes), file {file} bytes ({:.2}x); cursor {} bytes",
        stream.bytes(),
        raw_bytes as f64 / stream.bytes() as f64,
        raw_bytes as f64 / file as f64,
        stream.instance().bytes()
    );
    for (order, times) in [("sequential", times), ("random", shuffled)] {
        let mut cursor = stream.instance();
        group.bench_function(format!("{name}_{order}/{tol}"), |b| {
            b.iter(|| {
                for (row, &t) in out.chunks_mut(n).zip(times.iter()) {
                    stream.pose_at(t, &mut cursor, row).unwrap();
                }
                black_box(&out);
            })
        });
    }
}

fn bench_file(c: &mut Criterion, dir: &std::path::Path, file: &str, everything: bool) {
    let bvh = animcurve_io::bvh::load(dir.join("bvh").join(file)).unwrap();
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
    let stem = file.trim_end_matches(".bvh");
    let mut group = c.benchmark_group(format!("decode_{stem}_whole_frames"));
    group.sample_size(20);
    group.measurement_time(std::time::Duration::from_secs(2));
    group.throughput(Throughput::Elements((n * times.len()) as u64));
    if everything {
        group.bench_function("raw_f64", |b| b.iter(|| frames(&raw, &times, black_box(&mut out))));
    }
    for tol in [0.01, 0.1, 1.0] {
        let compress = |prefer| compress_clip_preferring(&raw, |_| tol, 1.0 / 60.0, prefer, |_| {}).unwrap();
        let (sized, for_playback) = (compress(Prefer::Size), compress(Prefer::Playback));
        if everything {
            group.bench_function(format!("compressed/{tol}"), |b| {
                b.iter(|| frames(&sized, &times, black_box(&mut out)))
            });
        }
        packed_benches(&mut group, "packed", tol, &sized, &times, &shuffled);
        packed_benches(&mut group, "packed_for_playback", tol, &for_playback, &times, &shuffled);
        if everything {
            let (fitted, _) = fit_clip(&raw, |_| tol, 1.0 / 60.0, |_| {}).unwrap();
            group.bench_function(format!("fitted_keys/{tol}"), |b| {
                b.iter(|| frames(&fitted, &times, black_box(&mut out)))
            });
        }
    }
    group.finish();
    if everything {
        let mut fit = c.benchmark_group(format!("fit_{stem}"));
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
}

fn bench(c: &mut Criterion) {
    let Some(dir) = animcurve_io::shared_data::dir() else {
        return;
    };
    bench_file(c, &dir, "131_01.bvh", true);
    bench_file(c, &dir, "test_mocapbank.bvh", false);
}

criterion_group!(benches, bench);
criterion_main!(benches);
