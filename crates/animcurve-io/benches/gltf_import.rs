//! Importing glTF: Fox.glb (three clips on a 24-joint skin) from bytes in memory to clips,
//! nodes and skins. Skipped with a message when the shared data is absent.

use criterion::{black_box, criterion_group, criterion_main, Criterion};

fn bench(c: &mut Criterion) {
    let Some(fox) = animcurve_io::shared_data::file("gltf/Fox.glb") else {
        println!("SKIP: no Fox.glb in the shared data");
        return;
    };
    let bytes = std::fs::read(&fox).unwrap();
    let mut group = c.benchmark_group("gltf_import");
    group.sample_size(30);
    group.bench_function("Fox.glb", |b| {
        b.iter(|| black_box(animcurve_io::gltf::parse("Fox.glb", black_box(&bytes), None).unwrap()))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
