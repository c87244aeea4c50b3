//! Compression: within tolerance on every shared BVH, round trips through .acz, errors.

use animcurve::compress::{compress, compress_clip, Method};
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
        "c.acz: byte 0: expected the magic 'ACZ1' (an animcurve compressed clip, format version 1), found 4 more bytes"
    );
    let mut extra = bytes.clone();
    extra.push(0);
    assert!(acz::from_bytes("c.acz", &extra)
        .unwrap_err()
        .to_string()
        .contains("expected the end of the file, found 1 more bytes"));
    let mut bad_method = bytes.clone();
    let method_at = 4 + 4 + 16 + 2 + 1 + 8 + 8 + 4 + 2;
    bad_method[method_at] = 99;
    assert!(acz::from_bytes("c.acz", &bad_method)
        .unwrap_err()
        .to_string()
        .contains(&format!("byte {method_at}: expected a method code 0-7")));
    for cut in [3, 12, bytes.len() - 1] {
        assert!(acz::from_bytes("c.acz", &bytes[..cut]).is_err(), "cut at {cut}");
    }
}
