//! Any bytes given to the format registry (what every front end opens files with): it
//! picks a reader by content and gives an error or a clip, never a panic; a clip it
//! accepts evaluates anywhere, compiles, plays, poses its rig and writes every format
//! (what the mutated-files test does, `crates/animcurve-io/tests/support/exercise.rs`).
#![no_main]
use libfuzzer_sys::fuzz_target;

#[path = "../../crates/animcurve-io/tests/support/exercise.rs"]
mod exercise;

fuzz_target!(|data: &[u8]| {
    if let Ok(loaded) = animcurve_io::registry::parse("fuzz", data) {
        assert_eq!(Some(loaded.format()), animcurve_io::registry::detect(data));
    }
    exercise::exercise("fuzz", data, &[]);
});
