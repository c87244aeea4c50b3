//! Any bytes given to the .anim loader: an error or a clip, never a panic; a clip it
//! accepts saves and loads back to the same keys.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    if let Ok(anim) = animcurve_io::anim::parse("fuzz.anim", text) {
        let again =
            animcurve_io::anim::parse("fuzz.anim", &animcurve_io::anim::to_string(&anim)).expect("a saved file loads");
        assert_eq!(again.channels, anim.channels);
        for ch in &anim.channels {
            for t in [-1e9, -1.0, 0.0, 0.5, 3.0, 1e9, f64::NAN, f64::INFINITY] {
                let _ = ch.evaluate(t);
            }
        }
    }
});
