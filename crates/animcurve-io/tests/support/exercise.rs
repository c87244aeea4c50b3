//! What a front end does with a file it was given, for the mutated-files test
//! (`tests/mutated_files.rs`) and the `registry_load` fuzz target (`fuzz/`), which
//! include this file: read it as a rig and as a clip, evaluate the clip anywhere, compile
//! and play it, pose the rig and write every format. Only panics matter here; refusals
//! are the point.

use animcurve::compiled::CompiledClip;
use animcurve::{AnyChannel, Clip, Playback, Pose};
use animcurve_io::gltf::export::{export, ExportOptions};
use animcurve_io::gltf::ExternalBuffers;
use animcurve_io::registry::{parse_rig_with, parse_with};

/// The most keys and samples a read clip may hold for its writers to be run too: a file may
/// rightly declare millions of samples in a few bytes (a constant compressed channel), and
/// writing them out is slow, not wrong.
const WRITTEN_POINTS: usize = 20_000;

/// A clip's keys and samples, scalar and rotation.
fn points(clip: &Clip) -> usize {
    let scalar: usize = clip
        .channels()
        .iter()
        .map(|c| match c {
            AnyChannel::Keyframe(k) => k.len(),
            AnyChannel::Raw(r) => r.len(),
            AnyChannel::Compressed(c) => c.len(),
            AnyChannel::Expression(_) => 1,
        })
        .sum();
    scalar + clip.rotations().iter().map(|r| r.times().len()).sum::<usize>()
}

/// Everything a front end does with `bytes` read as the file `name`, with `buffers` as a
/// `.gltf`'s separate buffer files.
pub fn exercise(name: &str, bytes: &[u8], buffers: &[(String, Vec<u8>)]) {
    let rig = parse_rig_with(name, bytes, ExternalBuffers::Given(buffers)).ok();
    if let Some(rig) = &rig {
        let _ = rig.rig().world_matrices(&[0.5; 64]);
    }
    let Ok(loaded) = parse_with(name, bytes, ExternalBuffers::Given(buffers)) else {
        return;
    };
    let Ok(clip) = loaded.to_clip(name) else {
        return;
    };
    let (a, b) = clip.range();
    let mut pose = Pose::for_clip(&clip);
    for t in [a, b, 0.5 * (a + b), a - 3.3, b + 7.1, f64::NAN, 1e300, -1e300] {
        clip.evaluate(t, &mut pose);
    }
    let compiled = CompiledClip::compile(&clip);
    let mut instance = compiled.instance();
    let mut row = vec![0f32; compiled.channels()];
    for t in [a, b, 0.5 * (a + b), a - 3.3, b + 7.1] {
        compiled.pose_at(t, &mut instance, &mut row).unwrap();
    }
    if points(&clip) > WRITTEN_POINTS {
        return;
    }
    if let Some(rig) = &rig {
        let rig = rig.rig_for(&clip);
        let _ = rig.world_matrices_with(&pose.values, &pose.rotations);
        let options = ExportOptions {
            name: "mutant".into(),
            range: None,
            sample_rate: None,
        };
        let _ = export(&rig, &clip, &options).map(|e| e.to_glb());
    }
    let _ = animcurve_io::anim::from_clip(&clip, None).map(|a| animcurve_io::anim::to_string(&a));
    let _ = animcurve_io::usda::to_text(&clip, 24.0);
}
