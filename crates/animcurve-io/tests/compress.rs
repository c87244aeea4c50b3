//! Compression: within tolerance on every shared BVH, round trips through .acz, errors.

use animcurve::compress::{compress, compress_clip, CompressedChannel, Method};
use animcurve::AnyChannel;
use animcurve_io::{acz, bvh, shared_data};

#[test]
fn every_bvh_compresses_within_tolerance_and_round_trips() {
    let files = shared_data::files("bvh", "bvh");
    if files.is_empty() {
        println!("SKIP: no BVH files in the shared data");
        return;
    }
    for f in &files {
        let b = bvh::load(f).unwrap();
        let clip = b.to_clip().unwrap();
        let n = b.channel_count();
        for tol in [0.01, 0.1, 1.0] {
            let packed = compress_clip(&clip, |_| tol, 1.0 / 60.0, |_| {}).unwrap();
            let back = acz::from_bytes("x.acz", &acz::to_bytes(&packed).unwrap()).unwrap();
            let mut worst = 0.0f64;
            let (mut bytes, raw) = (0usize, 4 * n * b.frames());
            for (c, ch) in back.channels().iter().enumerate() {
                let AnyChannel::Compressed(cc) = ch else {
                    panic!("not compressed")
                };
                bytes += cc.bytes();
                for frame in 0..b.frames() {
                    worst = worst.max((cc.sample_value(frame) - b.data[frame * n + c]).abs());
                    let t = frame as f64 * b.frame_time;
                    worst = worst.max((ch.evaluate(t) - b.data[frame * n + c]).abs());
                }
            }
            assert!(worst <= tol, "{} at {tol}: error {worst}", f.display());
            // Kept compressed for playback: every frame, in order, the same bits as the
            // channels, and far smaller than the f32 samples.
            let playback = animcurve::packed::PackedClip::new(&back);
            let mut cursor = playback.cursor();
            let mut row = vec![0.0; n];
            for frame in 0..b.frames() {
                let t = frame as f64 * b.frame_time;
                playback.decode(t, &mut cursor, &mut row).unwrap();
                for (c, ch) in back.channels().iter().enumerate() {
                    assert_eq!(
                        row[c].to_bits(),
                        ch.evaluate(t).to_bits(),
                        "{} channel {c} frame {frame}",
                        f.display()
                    );
                }
            }
            assert!(
                playback.bytes() * 3 < raw,
                "{} at {tol}: {} bytes in memory vs {raw} as f32",
                f.display(),
                playback.bytes()
            );
            assert!(
                bytes * 2 < raw,
                "{} at {tol}: {bytes} bytes vs {raw} as f32",
                f.display()
            );
        }
    }
}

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
    let sized = compress_preferring(0.0, 1.0 / 120.0, &smooth, 0.01, Prefer::Size).unwrap();
    assert!(
        matches!(sized.method(), Method::Resampled { .. } | Method::ResampledDelta { .. }),
        "{}",
        sized.method()
    );
    let played = compress_preferring(0.0, 1.0 / 120.0, &smooth, 0.01, Prefer::Playback).unwrap();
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
    assert!(worst <= 0.01, "{worst}");
    assert!(played.bytes() >= sized.bytes());
}

/// A version 1 file of one raw64 channel with these samples, written byte by byte.
fn raw64_v1(samples: &[f64]) -> Vec<u8> {
    let mut b = b"ACZ1".to_vec();
    b.extend(1u32.to_le_bytes());
    b.extend(0f64.to_le_bytes());
    b.extend(1f64.to_le_bytes());
    b.extend(1u16.to_le_bytes());
    b.push(b'x');
    b.extend(0f64.to_le_bytes());
    b.extend(0.5f64.to_le_bytes());
    b.extend((samples.len() as u32).to_le_bytes());
    b.extend([0, 4, 6]); // constant before, bounce after, raw64
    b.extend(0u16.to_le_bytes());
    b.push(0);
    b.extend(0f64.to_le_bytes());
    b.extend(0f64.to_le_bytes());
    b.extend((8 * samples.len() as u32).to_le_bytes());
    for v in samples {
        b.extend(v.to_le_bytes());
    }
    b
}

#[test]
fn non_finite_samples_are_refused_and_codes_are_fixed_numbers() {
    let clip = acz::from_bytes("r.acz", &raw64_v1(&[1.0, 2.0, 3.0])).unwrap();
    // The extrapolation codes are the numbers the format documents, whatever order
    // `Extrapolation::ALL` lists the modes in: 4 is bounce.
    assert_eq!(
        clip.channels()[0].extrapolation(),
        (animcurve::Extrapolation::Constant, animcurve::Extrapolation::Bounce)
    );
    assert_eq!(clip.channels()[0].evaluate(1.25), 2.5);
    let documented = [
        (animcurve::Extrapolation::Constant, 0),
        (animcurve::Extrapolation::Linear, 1),
        (animcurve::Extrapolation::Cycle, 2),
        (animcurve::Extrapolation::CycleOffset, 3),
        (animcurve::Extrapolation::Bounce, 4),
    ];
    for (mode, code) in documented {
        assert_eq!(acz::extrapolation_code(mode), code);
        assert_eq!(acz::extrapolation_from_code(code), Some(mode));
    }
    assert_eq!(acz::extrapolation_from_code(5), None);
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let e = acz::from_bytes("r.acz", &raw64_v1(&[1.0, bad, 3.0]))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("r.acz: channel 0 ('x'): sample 1 decodes to") && e.contains("samples must be finite"),
            "{e}"
        );
    }
    // A channel count the bytes cannot hold is refused before anything else.
    let mut many = raw64_v1(&[1.0]);
    many[4..8].copy_from_slice(&u32::MAX.to_le_bytes());
    let e = acz::from_bytes("r.acz", &many).unwrap_err().to_string();
    assert!(
        e.contains("byte 4: the file claims 4294967295 channels but its 81 bytes hold at most 1"),
        "{e}"
    );
}

#[test]
fn corrupt_files_say_which_byte() {
    let packed = compress_clip(
        &{
            let mut c = animcurve::Clip::new((0.0, 1.0));
            c.push(
                "a",
                animcurve::RawChannel::new(
                    0.0,
                    10.0,
                    (0..11).map(|i| i as f64).collect(),
                    animcurve::Interpolation::Linear,
                )
                .unwrap(),
            )
            .unwrap();
            c
        },
        |_| 0.01,
        0.1,
        |_| {},
    )
    .unwrap();
    let bytes = acz::to_bytes(&packed).unwrap();
    let err = acz::from_bytes("c.acz", b"NOPE").unwrap_err().to_string();
    assert_eq!(
        err,
        "c.acz: byte 0: expected the magic 'ACZ2' or 'ACZ1' (an animcurve compressed clip, format version 2 or 1), found 4 more bytes"
    );
    // Version 1 is version 2 without the trailing checksum: it still reads, to the same clip.
    assert_eq!(&bytes[..4], b"ACZ2");
    let v1 = [b"ACZ1".as_slice(), &bytes[4..bytes.len() - 4]].concat();
    assert_eq!(
        acz::from_bytes("c.acz", &v1).unwrap(),
        acz::from_bytes("c.acz", &bytes).unwrap()
    );
    // Structure errors, on version 1 (in version 2 the checksum speaks first).
    let mut extra = v1.clone();
    extra.push(0);
    assert!(acz::from_bytes("c.acz", &extra)
        .unwrap_err()
        .to_string()
        .contains("expected the end of the file, found 1 more bytes"));
    let mut bad_method = v1.clone();
    let method_at = 4 + 4 + 16 + 2 + 1 + 8 + 8 + 4 + 2;
    bad_method[method_at] = 99;
    assert!(acz::from_bytes("c.acz", &bad_method)
        .unwrap_err()
        .to_string()
        .contains(&format!("byte {method_at}: expected a method code 0-8")));
    // Every single-bit flip anywhere in a version 2 file is refused as damage.
    for bit in 0..bytes.len() * 8 {
        let mut flipped = bytes.clone();
        flipped[bit / 8] ^= 1 << (bit % 8);
        let e = acz::from_bytes("c.acz", &flipped).unwrap_err().to_string();
        assert!(e.contains("the file is damaged") || bit < 32, "bit {bit}: {e}");
    }
    for cut in [3, 12, bytes.len() - 1] {
        assert!(acz::from_bytes("c.acz", &bytes[..cut]).is_err(), "cut at {cut}");
    }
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
fn mocap_at_fine_tolerances_goes_predictive_and_round_trips() {
    let Some(dir) = shared_data::dir() else { return };
    let clip = bvh::load(dir.join("bvh/131_01.bvh")).unwrap().to_clip().unwrap();
    let mut predictive = 0;
    // The first 24 channels keep the debug-build test short.
    for (name, ch) in clip.names().iter().zip(clip.channels()).take(24) {
        let AnyChannel::Raw(r) = ch else { continue };
        let c = compress(r.start(), r.period(), r.values(), 0.01).unwrap();
        for (i, v) in r.values().iter().enumerate() {
            assert!((c.sample_value(i) - v).abs() <= 0.01, "{name} sample {i}");
        }
        if matches!(c.method(), Method::Predictive { .. }) {
            predictive += 1;
            // Through the file format and back, bit for bit.
            let mut one = animcurve::Clip::new(clip.range());
            one.push(name.clone(), c.clone()).unwrap();
            let back = acz::from_bytes("p.acz", &acz::to_bytes(&one).unwrap()).unwrap();
            let AnyChannel::Compressed(b) = &back.channels()[0] else {
                panic!("not compressed")
            };
            assert_eq!(b.parts(), c.parts());
            assert!((0..r.len()).all(|i| b.sample_value(i).to_bits() == c.sample_value(i).to_bits()));
        }
    }
    // Motion capture at a hundredth of a degree: the tolerance tube beats every other method
    // on most channels (measured: all but the constant ones).
    assert!(predictive * 2 > 24, "{predictive} of 24 channels");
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
    let mut methods = std::collections::BTreeSet::new();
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
        methods.insert(animcurve_io::acz::method_code(c.method()));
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
        methods.insert(animcurve_io::acz::method_code(c.method()));
        clip.push(name, c).unwrap();
    }
    clip.push(
        "raw",
        animcurve::RawChannel::new(0.0, 30.0, vec![1.0, 2.0, 4.0], animcurve::Interpolation::Linear).unwrap(),
    )
    .unwrap();
    assert_eq!(methods.len(), 9, "every method is in the clip: {methods:?}");
    let packed = animcurve::packed::PackedClip::new(&clip);
    let (mut forward, mut jumping) = (packed.cursor(), packed.cursor());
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
        packed.decode(t, &mut forward, &mut frame).unwrap();
        check(&frame, t);
        let other = times[(i * 7919) % times.len()];
        packed.decode(other, &mut jumping, &mut frame).unwrap();
        check(&frame, other);
    }
    // A frame of the wrong length is refused; a cursor of another clip is reset, not trusted.
    assert!(packed.decode(0.5, &mut forward, &mut frame[1..]).is_err());
    let mut stranger = animcurve::packed::PackedClip::new(&clip).cursor();
    packed.decode(0.5, &mut stranger, &mut frame).unwrap();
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
        let mut cursor = packed.cursor();
        let mut frame = vec![0.0; clip.len()];
        let mut order: Vec<f64> = times.clone();
        order.extend((0..60).map(|f| 0.25 + f as f64 / 30.0));
        for t in order {
            packed.decode(t, &mut cursor, &mut frame).unwrap();
            for (c, ch) in clip.channels().iter().enumerate() {
                proptest::prop_assert_eq!(frame[c].to_bits(), ch.evaluate(t).to_bits(), "channel {} at t={}", c, t);
            }
        }
    }
}
