//! The compiled playback form on real files: the course's keyframed walk and mocap.

use animcurve::compiled::CompiledClip;
use animcurve::Clip;
use animcurve::Playback;
use animcurve_io::{anim, anim_to_clip, bvh, shared_data};

/// Every channel within the compiled form's bound at `times`; returns the worst error.
fn check(clip: &Clip, name: &str) -> f64 {
    let compiled = CompiledClip::compile(clip);
    let mut ctx = compiled.instance();
    let mut pose = vec![0.0f32; compiled.len()];
    let (a, b) = clip.range();
    let mut worst: f64 = 0.0;
    for i in 0..=997 {
        let t = a + (b - a) * (i as f64 / 997.0) * 1.2 - 0.1 * (b - a);
        compiled.pose_at(t, &mut ctx, &mut pose).unwrap();
        for (c, ch) in clip.channels().iter().enumerate() {
            let want = ch.evaluate(t);
            let err = (pose[c] as f64 - want).abs();
            assert!(
                err <= 1e-5 * want.abs() + 1e-6,
                "{name} channel {c} at t={t}: {} vs {want}",
                pose[c]
            );
            worst = worst.max(err);
        }
    }
    println!(
        "{name}: {} channels, {} evaluated exactly, {} bytes, worst error {worst:e}",
        compiled.len(),
        compiled.exact_channels(),
        compiled.bytes()
    );
    worst
}

#[test]
fn the_course_walk_and_mocap_compile_within_the_bound() {
    let Some(dir) = shared_data::dir() else { return };
    let wasp = anim::load(dir.join("cse169/wasp_walk/wasp_walk.anim")).unwrap();
    check(&anim_to_clip(&wasp), "wasp_walk.anim");
    for path in shared_data::files("bvh", "bvh").into_iter().take(2) {
        let clip = bvh::load(&path).unwrap().to_clip().unwrap();
        check(&clip, &path.display().to_string());
    }
}
