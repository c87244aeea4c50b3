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

#[test]
fn every_shared_bvh_as_rotation_tracks_compiles_within_the_bound() {
    use animcurve::rotation::angle_between;
    use glam::DQuat;
    for (path, b) in shared_data::bvhs() {
        let (rig, clip) = (b.rig(), b.to_clip().unwrap());
        let (_, tracks) = rig.rotation_clip(&clip, &b.frame_times()).unwrap();
        let started = std::time::Instant::now();
        let compiled = CompiledClip::compile(&tracks);
        let took = started.elapsed();
        assert_eq!(compiled.exact_rotations(), 0, "{}", path.display());
        let (mut ctx, mut pose) = (compiled.instance(), vec![0f32; compiled.channels()]);
        let (a, z) = tracks.range();
        let n = tracks.len();
        let mut worst = 0f64;
        for i in 1..2000 {
            let t = a + (z - a) * i as f64 / 2000.0;
            compiled.pose_at(t, &mut ctx, &mut pose).unwrap();
            for (r, track) in tracks.rotations().iter().enumerate() {
                let p = &pose[n + 4 * r..n + 4 * r + 4];
                let got = DQuat::from_xyzw(p[1] as f64, p[2] as f64, p[3] as f64, p[0] as f64);
                worst = worst.max(angle_between(got, track.evaluate(t)));
            }
        }
        assert!(worst <= 1e-5, "{}: {worst} rad", path.display());
        println!(
            "{}: {} tracks, {:?} rows, {} segments for {} frames, {} bytes, worst {worst:.2e} rad, compiled in {:.0} ms",
            path.file_name().unwrap().to_string_lossy(),
            tracks.rotation_count(),
            compiled.rotation_rows(),
            compiled.segments(),
            b.frame_times().len(),
            compiled.bytes(),
            took.as_secs_f64() * 1e3
        );
    }
}
