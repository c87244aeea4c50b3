//! Interchange, in and out: importing and exporting Fox.glb (three clips on a 24-joint
//! skin), and a one-minute BVH (the shared 21.5 s 0005_2FeetJump001 at 120 fps, its
//! frames repeated to 7200, as scripts/minute_bvh.py writes it) fitted for glTF and
//! written, then read back. Skipped with a message when the shared data is absent.

use animcurve_io::gltf::{self, ExportOptions};
use criterion::{black_box, criterion_group, criterion_main, Criterion};

const MINUTE_FRAMES: usize = 7200;

/// The BVH text with its frames repeated to `frames`.
fn repeated(text: &str, frames: usize) -> String {
    let (head, motion) = text.split_once("MOTION").expect("a MOTION section");
    let lines: Vec<&str> = motion.lines().map(str::trim).filter(|l| !l.is_empty()).collect();
    let frame_time = lines
        .iter()
        .find(|l| l.starts_with("Frame Time"))
        .expect("a frame time");
    let samples: Vec<&str> = lines.iter().copied().filter(|l| !l.starts_with("Frame")).collect();
    let mut out = format!("{head}MOTION\nFrames: {frames}\n{frame_time}\n");
    for i in 0..frames {
        out.push_str(samples[i % samples.len()]);
        out.push('\n');
    }
    out
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("interchange");
    group.sample_size(20);
    if let Some(fox) = animcurve_io::shared_data::file("gltf/Fox.glb") {
        let bytes = std::fs::read(&fox).unwrap();
        group.bench_function("import Fox.glb", |b| {
            b.iter(|| black_box(gltf::parse("Fox.glb", black_box(&bytes), None).unwrap()))
        });
        let file = gltf::parse("Fox.glb", &bytes, None).unwrap();
        group.bench_function("export Fox.glb (3 animations)", |b| {
            b.iter(|| {
                for a in &file.animations {
                    let rig = file.rig_for(&a.clip);
                    let options = ExportOptions {
                        name: a.name.clone(),
                        range: None,
                        sample_rate: None,
                    };
                    black_box(gltf::export(&rig, &a.clip, &options).unwrap().to_glb());
                }
            })
        });
    } else {
        println!("SKIP: no Fox.glb in the shared data");
    }
    let Some(source) = animcurve_io::shared_data::file("bvh/0005_2FeetJump001.bvh") else {
        println!("SKIP: no 0005_2FeetJump001.bvh in the shared data");
        return;
    };
    let text = repeated(&std::fs::read_to_string(source).unwrap(), MINUTE_FRAMES);
    let bvh = animcurve_io::bvh::parse("minute.bvh", &text).unwrap();
    let times: Vec<f64> = (0..bvh.frames()).map(|f| f as f64 * bvh.frame_time).collect();
    let (rig, tracks) = bvh.rig().rotation_clip(&bvh.to_clip().unwrap(), &times).unwrap();
    let tolerance = 0.1f64.to_radians();
    let fit_positions = |clip: &animcurve::Clip| {
        animcurve::fit::fit_clip(clip, animcurve::fit::tolerance_by_name(0.1, None), 1.0 / 60.0, |_| {}).unwrap()
    };
    group.sample_size(10);
    group.bench_function("minute BVH: fit for glTF (0.1 units, 0.1 deg)", |b| {
        b.iter(|| {
            let (clip, _) = fit_positions(&tracks);
            black_box(gltf::export::fit_rotations_for_gltf(&clip, tolerance, |_| {}).unwrap())
        })
    });
    let (clip, _) = fit_positions(&tracks);
    let (fitted, _) = gltf::export::fit_rotations_for_gltf(&clip, tolerance, |_| {}).unwrap();
    let options = ExportOptions {
        name: "minute".into(),
        range: None,
        sample_rate: None,
    };
    group.bench_function("minute BVH: export the fit as .glb", |b| {
        b.iter(|| black_box(gltf::export(&rig, &fitted, &options).unwrap().to_glb()))
    });
    let glb = gltf::export(&rig, &fitted, &options).unwrap().to_glb();
    println!("minute BVH fitted: {} bytes of .glb", glb.len());
    group.bench_function("minute BVH: import the fitted .glb", |b| {
        b.iter(|| black_box(gltf::parse("minute.glb", black_box(&glb), None).unwrap()))
    });
    group.bench_function("minute BVH: export the raw samples as .glb", |b| {
        b.iter(|| {
            black_box(
                gltf::export(&bvh.rig(), &bvh.to_clip().unwrap(), &options)
                    .unwrap()
                    .to_glb(),
            )
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
