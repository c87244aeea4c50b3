//! Any text given to the .skel reader: an error or a skeleton, never a panic or a stack
//! overflow (hierarchies of any depth); a skeleton it accepts poses at rest.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    if let Ok(skeleton) = animcurve_io::skel::parse("fuzz.skel", text) {
        let rest = skeleton.rest_dofs();
        let points = skeleton
            .joint_positions(&rest)
            .expect("the rest pose has every channel");
        assert_eq!(points.len(), skeleton.joints().len());
    }
});
