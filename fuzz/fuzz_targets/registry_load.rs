//! Any bytes given to the format registry (what every front end opens files with): it
//! picks a reader by content and gives an error or a clip, never a panic; a clip it
//! accepts evaluates anywhere.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(loaded) = animcurve_io::registry::parse("fuzz", data) {
        assert_eq!(Some(loaded.format()), animcurve_io::registry::detect(data));
        if let Ok(clip) = loaded.to_clip("fuzz") {
            for t in [-1.0, 0.0, 0.5, 1e9, f64::NAN] {
                for ch in clip.channels() {
                    let _ = ch.evaluate(t);
                }
            }
        }
    }
});
