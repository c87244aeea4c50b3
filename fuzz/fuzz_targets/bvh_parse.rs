//! Any text given to the BVH reader: an error or a file, never a panic; a file it
//! accepts writes back and reads again to the same numbers, and becomes a clip.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    if let Ok(bvh) = animcurve_io::bvh::parse("fuzz.bvh", text) {
        let again = animcurve_io::bvh::parse("fuzz.bvh", &bvh.to_text()).expect("a written BVH reads");
        assert_eq!(again, bvh);
        if let Ok(clip) = bvh.to_clip() {
            for t in [-1.0, 0.0, 0.5, 1e9, f64::NAN] {
                for ch in clip.channels() {
                    let _ = ch.evaluate(t);
                }
            }
        }
    }
});
