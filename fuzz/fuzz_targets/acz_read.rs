//! Any bytes given to the .acz reader: an error or a clip, never a panic or a huge
//! allocation; a clip it accepts evaluates anywhere, writes (as version 3) and reads back
//! to the same clip, and as version 2 a version 2 file writes back to the same bytes (a
//! version 1 file to the same body under a new magic and a checksum).
#![no_main]
use animcurve::Playback;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(clip) = animcurve_io::acz::from_bytes("fuzz.acz", data) {
        let written = animcurve_io::acz::to_bytes(&clip).expect("a read clip writes");
        assert_eq!(
            animcurve_io::acz::from_bytes("again.acz", &written).expect("a written clip reads"),
            clip
        );
        let v2 = animcurve_io::acz::to_bytes_v2(&clip).expect("a read clip writes as version 2");
        if data.starts_with(b"ACZ2") {
            assert_eq!(v2, data);
        } else if data.starts_with(b"ACZ1") {
            assert_eq!(&v2[4..v2.len() - 4], &data[4..]);
        }
        // Packing is linear in the samples a clip claims (up to 2^24 a channel in a few
        // bytes); past 100,000 the target checks reading only, so the fuzzer stays fast.
        let samples: usize = clip
            .channels()
            .iter()
            .map(|c| match c {
                animcurve::AnyChannel::Compressed(c) => c.len(),
                _ => 0,
            })
            .sum();
        if samples > 100_000 {
            return;
        }
        let packed = animcurve::packed::PackedClip::new(&clip);
        let mut cursor = packed.instance();
        let mut frame = vec![0.0; clip.len()];
        for t in [-1.0, 0.0, 0.5, 3.0, 1e9, f64::NAN, f64::INFINITY] {
            for ch in clip.channels() {
                let _ = ch.evaluate(t);
            }
            let _ = packed.pose_at(t, &mut cursor, &mut frame);
        }
    }
});
