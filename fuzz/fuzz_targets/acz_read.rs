//! Any bytes given to the .acz reader: an error or a clip, never a panic or a huge
//! allocation; a clip it accepts evaluates anywhere and writes back to the same bytes.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(clip) = animcurve_io::acz::from_bytes("fuzz.acz", data) {
        assert_eq!(animcurve_io::acz::to_bytes(&clip).expect("a read clip writes"), data);
        for ch in clip.channels() {
            for t in [-1.0, 0.0, 0.5, 3.0, 1e9, f64::NAN, f64::INFINITY] {
                let _ = ch.evaluate(t);
            }
        }
    }
});
