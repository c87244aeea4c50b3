//! Fitting real motion capture: every shared BVH, several tolerances, the error checked
//! independently of the fit's own report (through a saved and reloaded .anim file).

use animcurve::fit::fit_clip;
use animcurve_io::{anim, anim_to_clip, bvh, shared_data};

#[test]
fn every_bvh_fits_within_tolerance_and_survives_a_save() {
    let files = shared_data::files("bvh", "bvh");
    if files.is_empty() {
        println!("SKIP: no BVH files in the shared data");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    for f in &files {
        let b = bvh::load(f).unwrap();
        let clip = b.to_clip().unwrap();
        for tol in [0.01, 0.1, 1.0] {
            let (fitted, reports) = fit_clip(&clip, |_| tol, 1.0 / 60.0, |_| {}).unwrap();
            let kept: usize = reports.iter().map(|r| r.keys).sum();
            let samples: usize = reports.iter().map(|r| r.samples).sum();
            assert!(
                kept * 4 < samples,
                "{}: {kept} keys for {samples} samples at {tol}",
                f.display()
            );
            // Save as .anim, load it back, and compare with every frame of the source.
            let out = dir.path().join("fit.anim");
            let channels = fitted
                .channels()
                .iter()
                .map(|c| c.as_keyframe().unwrap().clone())
                .collect();
            anim::save(&out, &anim::AnimFile::course(Some(fitted.range()), channels)).unwrap();
            let back = anim_to_clip(&anim::load(&out).unwrap());
            let n = b.channel_count();
            let mut worst = 0.0f64;
            for frame in 0..b.frames() {
                let t = frame as f64 * b.frame_time;
                for c in 0..n {
                    worst = worst.max((back.channels()[c].evaluate(t) - b.data[frame * n + c]).abs());
                }
            }
            assert!(worst <= tol, "{} at tolerance {tol}: error {worst}", f.display());
        }
    }
}
