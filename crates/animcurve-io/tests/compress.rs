//! Compression: within tolerance on every shared BVH, round trips through .acz, errors.

use animcurve::compress::{compress, compress_clip, Method};
use animcurve::AnyChannel;
use animcurve::Playback;
use animcurve_io::{acz, bvh, shared_data};

#[test]
fn every_bvh_compresses_within_tolerance_and_round_trips() {
    for (f, b) in shared_data::bvhs() {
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
            let mut cursor = playback.instance();
            let mut row = vec![0.0; n];
            for frame in 0..b.frames() {
                let t = frame as f64 * b.frame_time;
                playback.pose_at(t, &mut cursor, &mut row).unwrap();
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
    let (bytes, v2) = (acz::to_bytes(&packed).unwrap(), acz::to_bytes_v2(&packed).unwrap());
    let err = acz::from_bytes("c.acz", b"NOPE").unwrap_err().to_string();
    assert_eq!(
        err,
        "c.acz: byte 0: expected the magic 'ACZ4', 'ACZ3', 'ACZ2' or 'ACZ1' (an animcurve compressed clip, format version 4, 3, 2 or 1), found 4 more bytes"
    );
    // Version 3 (written) and version 2 (on request) hold the same clip; version 1 is
    // version 2 without the trailing checksum: it still reads, to the same clip.
    assert_eq!((&bytes[..4], &v2[..4]), (b"ACZ4".as_slice(), b"ACZ2".as_slice()));
    assert!(bytes.len() < v2.len(), "{} vs {}", bytes.len(), v2.len());
    // (A file holds no compression report: compare what was read.)
    let clip = acz::from_bytes("c.acz", &bytes).unwrap();
    assert_eq!(acz::from_bytes("c.acz", &v2).unwrap(), clip);
    let v1 = [b"ACZ1".as_slice(), &v2[4..v2.len() - 4]].concat();
    assert_eq!(acz::from_bytes("c.acz", &v1).unwrap(), clip);
    assert_eq!(acz::to_bytes(&clip).unwrap(), bytes);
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
    // Every single-bit flip anywhere in a version 3 or 2 file is refused as damage.
    for file in [&bytes, &v2] {
        for bit in 0..file.len() * 8 {
            let mut flipped = file.clone();
            flipped[bit / 8] ^= 1 << (bit % 8);
            let e = acz::from_bytes("c.acz", &flipped).unwrap_err().to_string();
            assert!(e.contains("the file is damaged") || bit < 32, "bit {bit}: {e}");
        }
        for cut in [3, 12, file.len() - 1] {
            assert!(acz::from_bytes("c.acz", &file[..cut]).is_err(), "cut at {cut}");
        }
    }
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
        if matches!(c.method(), Method::Predictive { .. } | Method::PredictiveRange { .. }) {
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

/// `body` (a version 3 file without its checksum) with the checksum appended.
fn sealed(body: &[u8]) -> Vec<u8> {
    [body, &crc32fast::hash(body).to_le_bytes()].concat()
}

#[test]
fn version_4_shares_what_channels_share_and_refuses_what_it_cannot_hold() {
    // Two channels with one timing and one pair of modes, names sharing "hip.": the clip
    // header holds the timing and the modes once, the second name is its suffix.
    let mut clip = animcurve::Clip::new((0.0, 1.0));
    for (name, values) in [("hip.x", [0.0, 1.0, 3.0]), ("hip.y", [2.0, 2.0, 2.0])] {
        clip.push(name, compress(0.0, 0.5, &values, 0.01).unwrap()).unwrap();
    }
    let bytes = acz::to_bytes(&clip).unwrap();
    let body = &bytes[..bytes.len() - 4];
    // magic, count 2, range, flags 3, start, period, count 3, modes 0.
    assert_eq!(&body[..4], b"ACZ4");
    assert_eq!((body[4], body[21]), (2, 3), "{body:?}");
    assert_eq!((body[38], body[39]), (3, 0));
    // The first name whole: prefix 0, suffix 5, "hip.x".
    assert_eq!(&body[40..47], b"\0\x05hip.x");
    let second = body
        .windows(3)
        .rposition(|w| w == b"\x04\x01y")
        .expect("the second name as prefix 4 and 'y'");
    let read = acz::from_bytes("s.acz", &bytes).unwrap();
    assert_eq!(read.names(), clip.names());
    for (a, b) in read.channels().iter().zip(clip.channels()) {
        assert_eq!(a.evaluate(0.7).to_bits(), b.evaluate(0.7).to_bits());
    }
    let refused = |edit: &dyn Fn(&mut Vec<u8>), wanted: &str| {
        let mut b = body.to_vec();
        edit(&mut b);
        let e = acz::from_bytes("s.acz", &sealed(&b)).unwrap_err().to_string();
        assert!(e.contains(wanted), "{wanted}: {e}");
    };
    refused(
        &|b| b[21] = 8,
        "byte 21: expected clip flags 0-7 (shared timing 1, shared modes 2, markers 4)",
    );
    refused(&|b| b[39] = 0x55, "byte 39: expected two extrapolation codes 0-4");
    refused(
        &|b| b[second] = 9,
        "the length of the name's prefix (at most 5; it reads 9)",
    );
    refused(&|b| b[47] |= 0x80, "byte 47: expected a method byte");
    refused(&|b| b[4] = 0x7f, "the file claims 127 channels but its");
    refused(
        &|b| b.truncate(b.len() - 1),
        "expected the data length (1 bytes), found the end of the file",
    );
    refused(&|b| b.push(0), "expected the end of the file, found 1 more bytes");
    // A varint that never ends.
    refused(
        &|b| b.splice(4..5, [0xff; 11]).for_each(drop),
        "the channel count as a varint of at most ten bytes",
    );
    // Names are checked as UTF-8 once whole (a prefix may end inside a character).
    refused(&|b| b[44] = 0xff, "expected a UTF-8 channel name");
}

#[test]
fn version_4_keeps_markers_after_the_channels_in_time_order() {
    let mut clip = animcurve::Clip::new((0.0, 1.0));
    clip.push("x", compress(0.0, 0.5, &[0.0, 1.0, 3.0], 0.01).unwrap())
        .unwrap();
    let plain = acz::to_bytes(&clip).unwrap();
    clip.add_marker("step", 0.25).unwrap();
    clip.add_marker("land", 0.75).unwrap();
    let bytes = acz::to_bytes(&clip).unwrap();
    let body = &bytes[..bytes.len() - 4];
    // Flag 4, and after the channel: count 2, then each name (length, bytes) and time.
    assert_eq!(body[21], plain[21] | 4);
    let tail = [
        &[2u8, 4][..],
        b"step",
        &0.25f64.to_le_bytes(),
        &[4],
        b"land",
        &0.75f64.to_le_bytes(),
    ]
    .concat();
    assert!(body.ends_with(&tail), "{body:?}");
    assert_eq!(body.len(), plain.len() - 4 + tail.len());
    let read = acz::from_bytes("m.acz", &bytes).unwrap();
    assert_eq!(read.markers(), clip.markers());
    let refused = |edit: &dyn Fn(&mut Vec<u8>), wanted: &str| {
        let mut b = body.to_vec();
        edit(&mut b);
        let e = acz::from_bytes("m.acz", &sealed(&b)).unwrap_err().to_string();
        assert!(e.contains(wanted), "{wanted}: {e}");
    };
    let at = body.len() - tail.len();
    // Out of order, outside the range, not UTF-8, more than the bytes hold.
    refused(
        &|b| b.splice(at + 6..at + 14, 0.9f64.to_le_bytes()).for_each(drop),
        "marker 'land': expected markers in time order, found 0.75 after 0.9",
    );
    refused(
        &|b| b.splice(at + 19..at + 27, 2.0f64.to_le_bytes()).for_each(drop),
        "marker 'land': a marker's time must lie in the clip's range [0, 1], found 2",
    );
    refused(&|b| b[at + 2] = 0xff, "expected a UTF-8 marker name");
    refused(&|b| b[at] = 4, "the marker count (at most 3; it reads 4)");
    // Version 3 has no markers flag.
    refused(
        &|b| b[..4].copy_from_slice(b"ACZ3"),
        "byte 21: expected clip flags 0-3 (shared timing 1, shared modes 2)",
    );
}

#[test]
fn version_4_stores_f32_grids_and_the_fitted_predictor_which_older_versions_refuse() {
    // Two swings at 30 fps under a fine tolerance: the acceleration carries over from frame
    // to frame, which the chooser's fitted predictor (order 3) follows best.
    let values: Vec<f64> = (0..400)
        .map(|i| {
            let t = i as f64 / 30.0;
            40.0 * (1.3 * t).sin() + 15.0 * (3.1 * t + 0.4).sin()
        })
        .collect();
    let c = compress(0.0, 1.0 / 30.0, &values, 0.001).unwrap();
    let method = c.report().method;
    assert!(
        matches!(
            method,
            Method::Predictive { order: 3 } | Method::PredictiveRange { order: 3 }
        ),
        "{method}"
    );
    let (.., min, step, _) = c.parts();
    assert_eq!((f64::from(min as f32), f64::from(step as f32)), (min, step));
    let mut clip = animcurve::Clip::new((0.0, 13.3));
    clip.push("swing", c.clone()).unwrap();
    let bytes = acz::to_bytes(&clip).unwrap();
    let body = &bytes[..bytes.len() - 4];
    let at = body.windows(5).position(|w| w == b"swing").unwrap() + 5;
    // The method byte: code, min and step stored, both as f32; the order; then 4 + 4 bytes.
    assert_eq!(body[at], acz::method_code(method) | 0x10 | 0x20 | 0x40);
    assert_eq!(body[at + 1], 3);
    assert_eq!(&body[at + 2..at + 6], &(min as f32).to_le_bytes());
    assert_eq!(&body[at + 6..at + 10], &(step as f32).to_le_bytes());
    let read = acz::from_bytes("s.acz", &bytes).unwrap();
    for (i, v) in values.iter().enumerate() {
        let t = i as f64 / 30.0;
        let got = read.channels()[0].evaluate(t);
        assert_eq!(got.to_bits(), c.sample_value(i).to_bits());
        assert!((got - v).abs() <= 0.001, "sample {i}: {got} against {v}");
    }
    // Version 3 knew neither the flag nor the order; version 2 cannot write them.
    let mut old = body.to_vec();
    old[..4].copy_from_slice(b"ACZ3");
    let e = acz::from_bytes("s.acz", &sealed(&old)).unwrap_err().to_string();
    assert!(
        e.contains(&format!(
            "byte {at}: expected a method byte (code in the low four bits, 0x10 min, 0x20 step)"
        )),
        "{e}"
    );
    let e = acz::to_bytes_v2(&clip).unwrap_err().to_string();
    assert!(
        e.contains("which format version 2 has no code for (write version 4)"),
        "{e}"
    );
}
