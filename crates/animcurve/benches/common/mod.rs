//! What the benchmarks share: a deterministic generator, so every run measures the same
//! data, and the game-loop harness that times a frame of every instance.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// A 64-bit linear congruential generator (Knuth's MMIX constants).
pub struct Lcg(pub u64);

impl Lcg {
    /// A uniform number in `[0, 1)`.
    pub fn unit(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A group of frame benchmarks as every game-loop bench sets it up: 20 samples, half a
/// second of warm-up, two seconds measured, `elements` channel- or joint-samples an
/// iteration.
#[allow(dead_code)] // each bench uses its own part
pub fn frame_group<'a>(
    c: &'a mut criterion::Criterion,
    name: &str,
    elements: usize,
) -> criterion::BenchmarkGroup<'a, criterion::measurement::WallTime> {
    let mut group = c.benchmark_group(name);
    group.sample_size(20);
    group.warm_up_time(Duration::from_millis(500));
    group.measurement_time(Duration::from_secs(2));
    group.throughput(criterion::Throughput::Elements(elements as u64));
    group
}

/// Frames of times kept ready: iterations cycle through them (240 frames of sequential
/// play, then the clip loops back; or 240 frames of random times).
const FRAME_SETS: usize = 8;

/// The frame sets a form plays: per set `frames` frames of every instance's clip time, the
/// instances starting at `start` and playing on at 60 fps (`"sequential"`), or at random
/// times (`"random"`), looped into `range`.
#[allow(dead_code)] // each bench uses its own part
pub fn frame_sets(start: &[f64], range: (f64, f64), order: &str, frames: usize) -> Vec<Vec<Vec<f64>>> {
    use animcurve::{play_time, PlayMode};
    let mut r = Lcg(17);
    let length = range.1 - range.0;
    frame_sets_by(start, frames, |s, frame| {
        let position = if order == "sequential" {
            s + frame / 60.0
        } else {
            range.0 + r.unit() * length
        };
        play_time(PlayMode::Loop, range, position)
    })
}

/// Frame sets with each instance's time at a frame given by `time(its start, frame index)`.
#[allow(dead_code)] // each bench uses its own part
pub fn frame_sets_by(start: &[f64], frames: usize, mut time: impl FnMut(f64, f64) -> f64) -> Vec<Vec<Vec<f64>>> {
    (0..FRAME_SETS)
        .map(|set| {
            (0..frames)
                .map(|f| {
                    let frame = (set * frames + f) as f64;
                    start.iter().map(|&s| time(s, frame)).collect()
                })
                .collect()
        })
        .collect()
}

/// Wall time of `iters` iterations of a frame set's frames, each frame played for every instance
/// (as a game loop does) by `play(their times, a part, b part)`. `a` and `b` hold
/// `a_per` and `b_per` items per instance.
///
/// One thread is a plain loop. Two take half the instances each, always the same half
/// (`broadcast` runs once on each pool thread, by index), so an instance's state stays in
/// one core's cache from frame to frame, as a job system with affinity keeps it; both
/// threads stay up for the whole run and meet at a spinning barrier after every frame,
/// as a game's frame does. Timing the whole run, not one wake-up of the pool per
/// iteration, measures the play and not the scheduler of this virtual machine.
#[allow(clippy::too_many_arguments, dead_code)]
pub fn timed<A: Send, B: Send>(
    pool: &rayon::ThreadPool,
    threads: usize,
    players: usize,
    iters: u64,
    sets: &[Vec<Vec<f64>>],
    a: &mut [A],
    a_per: usize,
    b: &mut [B],
    b_per: usize,
    play: &(impl Fn(&[f64], &mut [A], &mut [B]) + Sync),
) -> Duration {
    let frames = || (0..iters as usize).flat_map(|i| sets[i % sets.len()].iter());
    if threads == 1 {
        let start = Instant::now();
        for ts in frames() {
            play(ts, a, b);
        }
        return start.elapsed();
    }
    assert_eq!(threads, pool.current_num_threads());
    let chunk = players / threads;
    let parts: Vec<Mutex<(&mut [A], &mut [B])>> = a
        .chunks_mut(chunk * a_per)
        .zip(b.chunks_mut(chunk * b_per))
        .map(Mutex::new)
        .collect();
    let arrived = AtomicUsize::new(0);
    let start = Instant::now();
    pool.broadcast(|ctx| {
        let k = ctx.index();
        let mut part = parts[k].lock().unwrap();
        let (a, b) = &mut *part;
        for (f, ts) in frames().enumerate() {
            play(&ts[k * chunk..(k + 1) * chunk], a, b);
            arrived.fetch_add(1, Ordering::AcqRel);
            while arrived.load(Ordering::Acquire) < (f + 1) * threads {
                std::hint::spin_loop();
            }
        }
    });
    start.elapsed()
}
