//! Compression and packing, next to the code they test: every method chosen where it is
//! smallest, the hand-written Rice stream, and the packed form giving exactly what each
//! channel evaluates (a property test over any samples, tolerance, choice and mode).
//! The tests that read the shared BVH files or the `.acz` format live in `animcurve-io`.

use animcurve::compress::{compress, CompressedChannel, Method};
use animcurve::Playback;

#[test]
fn each_method_is_chosen_where_it_is_smallest() {
    let flat = compress(0.0, 0.1, &[2.0, 2.004, 1.997, 2.001], 0.01).unwrap();
    assert_eq!(flat.method(), Method::Constant);
    let smooth: Vec<f64> = (0..400).map(|i| (i as f64 * 0.01).sin()).collect();
    let c = compress(0.0, 1.0 / 120.0, &smooth, 0.001).unwrap();
    assert!(
        matches!(c.method(), Method::Resampled { .. } | Method::ResampledDelta { .. }),
        "{}",
        c.method()
    );
    // White noise cannot be resampled; fixed point or delta takes it.
    let mut s = 7u64;
    let noise: Vec<f64> = (0..300)
        .map(|_| {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64 * 100.0
        })
        .collect();
    let c = compress(0.0, 0.01, &noise, 0.05).unwrap();
    assert!(
        matches!(
            c.method(),
            Method::Fixed { .. } | Method::Delta { .. } | Method::Quantize16
        ),
        "{}",
        c.method()
    );
    assert!(c.report().max_error <= 0.05);
    // A zero tolerance keeps every bit.
    let exact = compress(0.0, 0.01, &noise, 0.0).unwrap();
    assert_eq!(exact.method(), Method::Raw64);
    assert!(noise.iter().enumerate().all(|(i, v)| exact.sample_value(i) == *v));
}

#[test]
fn chosen_for_playback_no_channel_is_resampled_and_the_tolerance_holds() {
    use animcurve::compress::{compress_preferring, Prefer};
    let smooth: Vec<f64> = (0..400).map(|i| (i as f64 * 0.01).sin() * 30.0).collect();
    let sized = compress_preferring(0.0, 1.0 / 120.0, &smooth, 0.1, Prefer::Size).unwrap();
    assert!(
        matches!(sized.method(), Method::Resampled { .. } | Method::ResampledDelta { .. }),
        "{}",
        sized.method()
    );
    let played = compress_preferring(0.0, 1.0 / 120.0, &smooth, 0.1, Prefer::Playback).unwrap();
    assert!(
        !matches!(
            played.method(),
            Method::Resampled { .. } | Method::ResampledDelta { .. }
        ),
        "{}",
        played.method()
    );
    let worst = smooth
        .iter()
        .enumerate()
        .map(|(i, v)| (played.sample_value(i) - v).abs())
        .fold(0.0, f64::max);
    assert!(worst <= 0.1, "{worst}");
    assert!(played.bytes() >= sized.bytes());
}

#[test]
fn predictive_rice_decodes_a_stream_written_by_hand() {
    // q = [0, 1, 3, 3] with the order-2 predictor: predictions 0, 2*1-0 = 2, 2*3-1 = 5, so
    // errors 1, 1, -2, zigzagged 2, 2, 3. Rice k = 1: "10" + "0", "10" + "0", "10" + "1".
    // Bits after q[0] (32 zero bits): k = 1 as 5 bits (1,0,0,0,0), then 1,0,0, 1,0,0, 1,0,1,
    // then zero padding: bytes 0x21 (1,0,0,0,0,1,0,0) and 0x29 (1,0,0,1,0,1,0,0).
    let data = vec![0, 0, 0, 0, 0x21, 0x29];
    let ends = (animcurve::Extrapolation::Constant, animcurve::Extrapolation::Constant);
    let open = |count: usize, order: u8, data: &[u8]| {
        CompressedChannel::from_stored(animcurve::compress::CompressedParts {
            start: 0.0,
            period: 0.1,
            count,
            method: Method::Predictive { order },
            min: 1.0,
            step: 0.5,
            data: data.to_vec(),
            extrapolation: ends,
        })
    };
    let decoded = |c: &CompressedChannel| (0..4).map(|i| c.sample_value(i)).collect::<Vec<_>>();
    assert_eq!(decoded(&open(4, 2, &data).unwrap()), vec![1.0, 1.5, 2.5, 2.5]);
    // The same stream read with the order-1 predictor means other numbers: 0, 1, 2, 0.
    assert_eq!(decoded(&open(4, 1, &data).unwrap()), vec![1.0, 1.5, 2.0, 1.0]);
    // Cut short, or claiming more samples than the bits can hold: an error, no allocation.
    let short = open(4, 2, &data[..5]);
    assert!(
        matches!(short, Err(animcurve::compress::CompressError::Corrupt(ref m)) if m.contains("ends early")),
        "{short:?}"
    );
    assert!(matches!(
        open(4_000_000_000, 2, &data),
        Err(animcurve::compress::CompressError::Corrupt(_))
    ));
}

#[test]
fn packed_frames_decode_to_exactly_what_each_channel_evaluates() {
    use animcurve::compress::Method;
    use animcurve::Extrapolation::*;
    // Channels of every method, two timings, every extrapolation mode, a raw channel among
    // them; times on samples, between them, forwards, backwards, jumping, outside the range
    // and not finite; two cursors playing differently.
    let mut s = 5u64;
    let mut unit = move || {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let modes = [Constant, Linear, Cycle, CycleOffset, Bounce];
    let mut clip = animcurve::Clip::new((0.0, 2.0));
    let mut methods = std::collections::HashSet::new();
    for k in 0..40 {
        let n = 150 + 37 * (k % 3);
        let period = if k % 2 == 0 { 1.0 / 30.0 } else { 0.04 };
        let values: Vec<f64> = (0..n)
            .map(|i| match k % 5 {
                0 => 3.0 + unit() * 1e-4,
                1 => (i as f64 * 0.1).sin() * 10.0,
                2 => unit() * 50.0,
                3 => (i as f64 * 0.02).sin() * 40.0 + (i as f64 * 0.3).cos(),
                _ => i as f64 * 0.5 + unit() * 0.01,
            })
            .collect();
        let tolerance = [0.001, 0.01, 0.3, 1e-9, 0.05][(k + k / 5) % 5];
        let c = compress(0.0, period, &values, tolerance)
            .unwrap()
            .with_extrapolation(modes[k % 5], modes[(k / 5) % 5]);
        methods.insert(std::mem::discriminant(&c.method()));
        clip.push(format!("c{k}"), c).unwrap();
    }
    // Methods the chooser takes less often, built from parts: the bits least significant first.
    let pack = |fields: &[u64], bits: usize| {
        let mut out = vec![0u8; (fields.len() * bits).div_ceil(8)];
        for (i, f) in fields.iter().enumerate() {
            for b in 0..bits {
                out[(i * bits + b) / 8] |= (((f >> b) & 1) as u8) << ((i * bits + b) % 8);
            }
        }
        out
    };
    let grid: Vec<u64> = (0..200)
        .map(|i| (2000.0 + (i as f64 * 0.05).sin() * 1900.0) as u64)
        .collect();
    let mut deltas = vec![0u64];
    deltas.extend(grid.windows(2).map(|w| (w[1] as i64 - w[0] as i64) as u64 & 1023));
    let raw32: Vec<u8> = grid.iter().flat_map(|&g| (g as f32 * 0.25).to_le_bytes()).collect();
    for (name, method, data) in [
        ("fixed", Method::Fixed { bits: 12 }, pack(&grid, 12)),
        ("delta", Method::Delta { bits: 10 }, pack(&deltas, 10)),
        ("quantize16", Method::Quantize16, pack(&grid, 16)),
        ("raw32", Method::Raw32, raw32),
    ] {
        let c = animcurve::compress::CompressedChannel::from_stored(animcurve::compress::CompressedParts {
            start: 0.0,
            period: 0.02,
            count: 200,
            method,
            min: -3.0,
            step: 0.01,
            data,
            extrapolation: (Cycle, Bounce),
        })
        .unwrap();
        methods.insert(std::mem::discriminant(&c.method()));
        clip.push(name, c).unwrap();
    }
    clip.push(
        "raw",
        animcurve::RawChannel::new(0.0, 30.0, vec![1.0, 2.0, 4.0], animcurve::Interpolation::Linear).unwrap(),
    )
    .unwrap();
    assert_eq!(methods.len(), 10, "every method is in the clip: {methods:?}");
    let packed = animcurve::packed::PackedClip::new(&clip);
    let (mut forward, mut jumping) = (packed.instance(), packed.instance());
    let mut frame = vec![0.0; clip.len()];
    let mut times: Vec<f64> = (0..400).map(|i| -0.3 + i as f64 * 0.0137).collect();
    times.extend((0..200).map(|f| f as f64 / 30.0));
    times.extend((0..200).map(|f| f as f64 * 0.04));
    // Backwards, and jumping about, and far outside (cycled copies).
    times.extend((0..60).rev().map(|f| f as f64 / 30.0 + 0.004));
    times.extend((0..80).map(|i| ((i * 37) % 61) as f64 / 30.0));
    times.extend((0..80).map(|i| -20.0 + i as f64 * 0.77));
    times.extend([f64::NAN, f64::INFINITY, -f64::INFINITY, 1e9, 0.0, 2.0]);
    let check = |frame: &[f64], t: f64| {
        for (c, ch) in clip.channels().iter().enumerate() {
            assert_eq!(
                frame[c].to_bits(),
                ch.evaluate(t).to_bits(),
                "{} at t={t}",
                clip.names()[c]
            );
        }
    };
    for (i, &t) in times.iter().enumerate() {
        packed.pose_at(t, &mut forward, &mut frame).unwrap();
        check(&frame, t);
        let other = times[(i * 7919) % times.len()];
        packed.pose_at(other, &mut jumping, &mut frame).unwrap();
        check(&frame, other);
    }
    // A frame of the wrong length is refused; a cursor of another clip is reset, not trusted.
    assert!(packed.pose_at(0.5, &mut forward, &mut frame[1..]).is_err());
    let mut stranger = animcurve::packed::PackedClip::new(&clip).instance();
    packed.pose_at(0.5, &mut stranger, &mut frame).unwrap();
    check(&frame, 0.5);
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(200))]
    /// Any samples (1 to 120 of them: one segment, a part of one, several), any tolerance, both
    /// choices, any extrapolation: whole frames through `PackedClip` are each channel's
    /// `evaluate`, bit for bit, at times on, between and outside the samples, in any order.
    #[test]
    fn packed_frames_are_evaluate_for_any_samples(
        columns in proptest::collection::vec(
            (1usize..120, -50.0f64..50.0, 0.0f64..3.0, 0.0f64..0.3, 0usize..4),
            1..6,
        ),
        tolerance in proptest::sample::select(vec![0.0, 1e-6, 0.003, 0.05, 0.5]),
        playback in proptest::bool::ANY,
        modes in (0usize..5, 0usize..5),
        times in proptest::collection::vec(-3.0f64..6.0, 1..40),
    ) {
        use animcurve::compress::{compress_preferring, Prefer};
        use animcurve::Extrapolation::*;
        let all = [Constant, Linear, Cycle, CycleOffset, Bounce];
        let mut clip = animcurve::Clip::new((0.0, 1.0));
        // Two timings: even columns one, odd another.
        for (k, &(n, offset, slope, wiggle, shape)) in columns.iter().enumerate() {
            let period = if k % 2 == 0 { 1.0 / 30.0 } else { 0.045 };
            let n = if k % 2 == 0 { columns[0].0 } else { n };
            let values: Vec<f64> = (0..n)
                .map(|i| {
                    let x = i as f64;
                    match shape {
                        0 => offset,
                        1 => offset + slope * x,
                        2 => offset + (x * wiggle).sin() * 20.0,
                        _ => offset + ((i * 7919) % 13) as f64 * wiggle,
                    }
                })
                .collect();
            let prefer = if playback { Prefer::Playback } else { Prefer::Size };
            let c = compress_preferring(0.25, period, &values, tolerance, prefer)
                .unwrap()
                .with_extrapolation(all[modes.0], all[modes.1]);
            clip.push(format!("c{k}"), c).unwrap();
        }
        let packed = animcurve::packed::PackedClip::new(&clip);
        let mut cursor = packed.instance();
        let mut frame = vec![0.0; clip.len()];
        let mut order: Vec<f64> = times.clone();
        order.extend((0..60).map(|f| 0.25 + f as f64 / 30.0));
        for t in order {
            packed.pose_at(t, &mut cursor, &mut frame).unwrap();
            for (c, ch) in clip.channels().iter().enumerate() {
                proptest::prop_assert_eq!(frame[c].to_bits(), ch.evaluate(t).to_bits(), "channel {} at t={}", c, t);
            }
        }
    }
}
