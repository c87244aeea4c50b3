//! glTF import on small files written here by hand: normalized integer outputs decoded as
//! the specification says, weights by target, and bad files refused with the accessor,
//! sampler or channel named (never a panic).

use animcurve::rotation::angle_between;
use animcurve_io::gltf;
use base64::Engine as _;
use glam::DQuat;

/// A glTF with one node, one animation of one channel: `times` (f32) and `output` bytes
/// of `count` elements of `kind` / `component`, `normalized`.
fn one_channel(
    path: &str,
    how: &str,
    times: &[f32],
    output: &[u8],
    kind: &str,
    component: u32,
    count: usize,
) -> String {
    let mut bytes: Vec<u8> = times.iter().flat_map(|t| t.to_le_bytes()).collect();
    let offset = bytes.len();
    bytes.extend_from_slice(output);
    while !bytes.len().is_multiple_of(4) {
        bytes.push(0);
    }
    // One vertex for the mesh the weights animate (and its two morph targets).
    let position = bytes.len();
    bytes.extend_from_slice(&[0u8; 12]);
    let uri = base64::engine::general_purpose::STANDARD.encode(&bytes);
    let normalized = component != 5126;
    format!(
        r#"{{"asset":{{"version":"2.0"}},"nodes":[{{"name":"joint","mesh":0}}],"meshes":[{{"primitives":[{{"attributes":{{"POSITION":2}},"targets":[{{"POSITION":2}},{{"POSITION":2}}]}}],"weights":[0,0]}}],
        "buffers":[{{"byteLength":{len},"uri":"data:application/octet-stream;base64,{uri}"}}],
        "bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":{tl}}},{{"buffer":0,"byteOffset":{offset},"byteLength":{ol}}},{{"buffer":0,"byteOffset":{position},"byteLength":12}}],
        "accessors":[{{"bufferView":0,"componentType":5126,"count":{n},"type":"SCALAR","min":[{min}],"max":[{max}]}},
                     {{"bufferView":1,"componentType":{component},"normalized":{normalized},"count":{count},"type":"{kind}"}},
                     {{"bufferView":2,"componentType":5126,"count":1,"type":"VEC3","min":[0,0,0],"max":[0,0,0]}}],
        "animations":[{{"name":"a","samplers":[{{"input":0,"output":1,"interpolation":"{how}"}}],"channels":[{{"sampler":0,"target":{{"node":0,"path":"{path}"}}}}]}}]}}"#,
        len = bytes.len(),
        tl = 4 * times.len(),
        ol = output.len(),
        n = times.len(),
        min = times[0],
        max = times[times.len() - 1],
    )
}

#[test]
fn normalized_short_rotations_and_byte_weights_decode_as_the_specification_says() {
    // Rotations as signed shorts: max(c / 32767, -1); a quarter turn about z is
    // (0, 0, 23170, 23170) to rounding.
    let shorts: Vec<u8> = [0i16, 0, 0, 32767, 0, 0, 23170, 23170]
        .iter()
        .flat_map(|c| c.to_le_bytes())
        .collect();
    let text = one_channel("rotation", "LINEAR", &[0.0, 1.0], &shorts, "VEC4", 5122, 2);
    let g = gltf::parse("shorts.gltf", text.as_bytes(), None).unwrap();
    let track = &g.animations[0].clip.rotations()[0];
    assert!(angle_between(track.evaluate(1.0), DQuat::from_rotation_z(std::f64::consts::FRAC_PI_2)) < 1e-4);
    assert!(angle_between(track.evaluate(0.5), DQuat::from_rotation_z(std::f64::consts::FRAC_PI_4)) < 1e-4);
    // Weights as unsigned bytes, two targets a key: c / 255.
    let text = one_channel("weights", "STEP", &[0.0, 1.0], &[255, 0, 51, 102], "SCALAR", 5121, 4);
    let g = gltf::parse("bytes.gltf", text.as_bytes(), None).unwrap();
    let clip = &g.animations[0].clip;
    assert_eq!(clip.names(), ["joint.weights.0", "joint.weights.1"]);
    let w = |i: usize, t: f64| clip.channels()[i].evaluate(t);
    assert_eq!((w(0, 0.5), w(1, 0.5)), (1.0, 0.0));
    assert!((w(0, 1.0) - 0.2).abs() < 1e-7 && (w(1, 1.0) - 0.4).abs() < 1e-7);
    // Clamped outside the keys.
    assert_eq!(w(0, -5.0), 1.0);
}

#[test]
fn cubicspline_translations_are_hermite_with_per_second_tangents() {
    // Two keys 2 s apart, 0 -> 1 on x with out-tangent 1.5 and in-tangent 0 per second:
    // at u = 1/2, h00 0 + h10 d 1.5 + h01 1 + h11 d 0 = 0.125 * 2 * 1.5 + 0.5 = 0.875.
    let numbers: [f32; 18] = [
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.5, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0,
    ];
    let bytes: Vec<u8> = numbers.iter().flat_map(|x| x.to_le_bytes()).collect();
    let text = one_channel("translation", "CUBICSPLINE", &[0.0, 2.0], &bytes, "VEC3", 5126, 6);
    let g = gltf::parse("cubic.gltf", text.as_bytes(), None).unwrap();
    assert!((g.animations[0].clip.channels()[0].evaluate(1.0) - 0.875).abs() < 1e-12);
}

#[test]
fn bad_files_are_refused_with_what_and_where() {
    let floats = |x: &[f32]| -> Vec<u8> { x.iter().flat_map(|v| v.to_le_bytes()).collect() };
    let cases = [
        // A CUBICSPLINE output of one value a key (three are needed).
        (
            one_channel("translation", "CUBICSPLINE", &[0.0, 1.0], &floats(&[0.0; 6]), "VEC3", 5126, 2),
            "output accessor 1 has 2 elements for 2 times (6 expected for CubicSpline: in-tangent, value, out-tangent per key)",
        ),
        // Times that go back.
        (
            one_channel("scale", "LINEAR", &[0.0, 1.0, 0.5], &floats(&[1.0; 9]), "VEC3", 5126, 3),
            "times must increase, key 2 is 0.5 after 1",
        ),
        // A CUBICSPLINE rotation whose first key's out-tangent is NaN (every sample of
        // the span after it would be NaN): in-tangent, value, out-tangent per key.
        (
            one_channel(
                "rotation",
                "CUBICSPLINE",
                &[0.0, 1.0],
                &floats(&[0., 0., 0., 0., 0., 0., 0., 1., f32::NAN, 0., 0., 0., 0., 0., 0., 0., 0., 0., 0., 1., 0., 0., 0., 0.]),
                "VEC4",
                5126,
                6,
            ),
            "animation 'a', channel 0: key 0: its out tangent must be finite, found x NaN y 0 z 0 w 0",
        ),
        // An accessor larger than its view.
        (
            one_channel("scale", "LINEAR", &[0.0, 1.0], &floats(&[1.0; 6]), "VEC3", 5126, 9),
            "do not fit its view",
        ),
    ];
    // A mesh whose POSITION accessor is not in the file (the `gltf` crate's own
    // validation indexed it unchecked and panicked).
    let positions = one_channel("scale", "LINEAR", &[0.0, 1.0], &floats(&[1.0; 6]), "VEC3", 5126, 2)
        .replace(r#""attributes":{"POSITION":2}"#, r#""attributes":{"POSITION":9}"#);
    let cases = cases.into_iter().chain([(
        positions,
        "mesh 0, primitive 0: its POSITION accessor 9 is not in the file (3 accessors)",
    )]);
    for (text, want) in cases {
        let e = gltf::parse("bad.gltf", text.as_bytes(), None).unwrap_err().to_string();
        assert!(e.contains(want) && e.starts_with("bad.gltf: "), "{e}");
    }
    // An external buffer without a folder, a GLB without its binary chunk, not glTF at all.
    let external = r#"{"asset":{"version":"2.0"},"buffers":[{"byteLength":4,"uri":"data.bin"}]}"#;
    let e = gltf::parse("x.gltf", external.as_bytes(), None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("buffer 0 is the external file 'data.bin'"), "{e}");
    let dir = tempfile::tempdir().unwrap();
    let e = gltf::parse("x.gltf", external.as_bytes(), Some(dir.path()))
        .unwrap_err()
        .to_string();
    assert!(e.contains("cannot read its file"), "{e}");
    // A buffer naming a stream that never ends is read only so far.
    if std::path::Path::new("/dev/zero").exists() {
        let endless = external.replace("data.bin", "/dev/zero");
        let e = gltf::parse("x.gltf", endless.as_bytes(), Some(dir.path()))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("buffer 0: cannot read its file (/dev/zero: not a regular file, and more than"),
            "{e}"
        );
    }
    std::fs::write(dir.path().join("data.bin"), [0u8; 2]).unwrap();
    let e = gltf::parse("x.gltf", external.as_bytes(), Some(dir.path()))
        .unwrap_err()
        .to_string();
    assert!(e.contains("buffer 0 declares 4 bytes but holds 2"), "{e}");
    let e = gltf::parse("x.glb", b"glTF\x02\x00\x00\x00\x0c\x00\x00\x00", None)
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("x.glb: not a valid glTF"), "{e}");
    for junk in [
        &b"glTF"[..],
        b"{\"asset\":",
        b"{\"asset\":{\"version\":\"2.0\"},\"nodes\":[{\"children\":[0]}]}",
    ] {
        // Never a panic, whatever the bytes.
        let _ = gltf::parse("junk.gltf", junk, None);
    }
}

#[test]
fn the_shared_samples_import_with_their_documented_shape() {
    let Some(fox) = animcurve_io::shared_data::file("gltf/Fox.glb") else {
        println!("SKIP: no Fox.glb in the shared data");
        return;
    };
    let g = gltf::load(&fox).unwrap();
    let names: Vec<&str> = g.animations.iter().map(|a| a.name.as_str()).collect();
    assert_eq!(names, ["Survey", "Walk", "Run"]);
    // Rotation tracks on the joints of its 24-joint skin.
    for a in &g.animations {
        assert!(a.clip.rotation_count() > 10, "{}: {}", a.name, a.clip.rotation_count());
    }
    let clip = animcurve_io::registry::load_clip(&std::path::PathBuf::from(format!("{}#Run", fox.display()))).unwrap();
    assert_eq!(clip, g.animations[2].clip);
    let e = animcurve_io::registry::load_clip(&std::path::PathBuf::from(format!("{}#Jump", fox.display())))
        .unwrap_err()
        .to_string();
    assert!(
        e.ends_with("no animation 'Jump' (it has 'Survey', 'Walk', 'Run')"),
        "{e}"
    );
}

#[test]
fn skins_keep_their_joints_and_inverse_bind_matrices() {
    for (name, joints) in [("Fox.glb", 24usize), ("SimpleSkin.gltf", 2)] {
        let Some(path) = animcurve_io::shared_data::file(&format!("gltf/{name}")) else {
            println!("SKIP: no {name} in the shared data");
            continue;
        };
        let g = gltf::load(&path).unwrap();
        assert_eq!(g.skins.len(), 1, "{name}");
        let skin = &g.skins[0];
        assert_eq!(
            (skin.joints.len(), skin.inverse_bind_matrices.len()),
            (joints, joints),
            "{name}"
        );
        if name == "SimpleSkin.gltf" {
            // Both joints' matrices are a translation by (-0.5, -1, 0) (read off the file).
            for m in &skin.inverse_bind_matrices {
                assert_eq!(*m, glam::DMat4::from_translation(glam::DVec3::new(-0.5, -1.0, 0.0)));
            }
            continue;
        }
        // The Fox was bound at rest: each joint's rest world matrix undoes its inverse
        // bind matrix, their product the identity to the file's f32 rounding.
        let rig = g.rig_for(&animcurve::Clip::new((0.0, 0.0)));
        let world = rig.world_matrices(&[]);
        for (&node, ibm) in skin.joints.iter().zip(&skin.inverse_bind_matrices) {
            let j = rig.joints.iter().position(|r| r.name == g.nodes[node].name).unwrap();
            let product = glam::DMat4::from(world[j]) * *ibm;
            let gap = (product - glam::DMat4::IDENTITY)
                .to_cols_array()
                .iter()
                .fold(0.0f64, |m, x| m.max(x.abs()));
            assert!(gap < 1e-4, "{name}: joint {}: {gap}", g.nodes[node].name);
        }
    }
}

/// A glTF whose one animation moves node 0 and a material by `KHR_animation_pointer`:
/// times [0, 1]; `/nodes/0/translation` LINEAR (0,0,0) -> (2,4,6); `/materials/0/alphaCutoff`
/// LINEAR 0.25 -> 0.75; `/materials/0/pbrMetallicRoughness/baseColorFactor` STEP; a bool
/// (unsigned byte, not normalized) under `interpolation` for the visibility pointer.
fn pointer_file(visibility: &str) -> String {
    let mut bytes: Vec<u8> = Vec::new();
    let mut views = Vec::new();
    let mut push = |data: Vec<u8>| {
        while !bytes.len().is_multiple_of(4) {
            bytes.push(0);
        }
        views.push((bytes.len(), data.len()));
        bytes.extend(data);
    };
    let f32s = |v: &[f32]| v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>();
    push(f32s(&[0.0, 1.0]));
    push(f32s(&[0.0, 0.0, 0.0, 2.0, 4.0, 6.0]));
    push(f32s(&[0.25, 0.75]));
    push(f32s(&[1.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.5]));
    push(vec![1, 0]);
    let uri = base64::engine::general_purpose::STANDARD.encode(&bytes);
    let views_json: Vec<String> = views
        .iter()
        .map(|(o, l)| format!(r#"{{"buffer":0,"byteOffset":{o},"byteLength":{l}}}"#))
        .collect();
    let pointer = |sampler: usize, p: &str| {
        format!(
            r#"{{"sampler":{sampler},"target":{{"path":"pointer","extensions":{{"KHR_animation_pointer":{{"pointer":"{p}"}}}}}}}}"#
        )
    };
    format!(
        r#"{{"asset":{{"version":"2.0"}},"extensionsUsed":["KHR_animation_pointer"],
        "nodes":[{{"name":"box"}}],"materials":[{{"alphaMode":"MASK"}}],
        "buffers":[{{"byteLength":{len},"uri":"data:application/octet-stream;base64,{uri}"}}],
        "bufferViews":[{views}],
        "accessors":[{{"bufferView":0,"componentType":5126,"count":2,"type":"SCALAR","min":[0],"max":[1]}},
                     {{"bufferView":1,"componentType":5126,"count":2,"type":"VEC3"}},
                     {{"bufferView":2,"componentType":5126,"count":2,"type":"SCALAR"}},
                     {{"bufferView":3,"componentType":5126,"count":2,"type":"VEC4"}},
                     {{"bufferView":4,"componentType":5121,"count":2,"type":"SCALAR"}}],
        "animations":[{{"name":"a","samplers":[
            {{"input":0,"output":1,"interpolation":"LINEAR"}},
            {{"input":0,"output":2,"interpolation":"LINEAR"}},
            {{"input":0,"output":3,"interpolation":"STEP"}},
            {{"input":0,"output":4,"interpolation":"{visibility}"}}],
          "channels":[{},{},{},{}]}}]}}"#,
        pointer(0, "/nodes/0/translation"),
        pointer(1, "/materials/0/alphaCutoff"),
        pointer(2, "/materials/0/pbrMetallicRoughness/baseColorFactor"),
        pointer(3, "/nodes/0/extensions/KHR_node_visibility/visible"),
        len = bytes.len(),
        views = views_json.join(","),
    )
}

#[test]
fn animation_pointers_become_node_channels_and_named_channels() {
    // (With markers in the animation's extras: the pointer path reads the JSON itself.)
    let text = pointer_file("STEP").replacen(
        r#""animations":[{"name":"a","#,
        r#""animations":[{"name":"a","extras":{"markers":[{"name":"hit","time":0.5}]},"#,
        1,
    );
    let g = gltf::parse("pointers.gltf", text.as_bytes(), None).unwrap();
    let clip = &g.animations[0].clip;
    assert_eq!(
        clip.markers()
            .iter()
            .map(|m| (m.name.as_str(), m.time))
            .collect::<Vec<_>>(),
        [("hit", 0.5)]
    );
    let value = |name: &str, t: f64| {
        let Some(animcurve::Track::Scalar(i)) = clip.track(name) else {
            panic!("no channel {name}: {:?}", clip.names())
        };
        clip.channels()[i].evaluate(t)
    };
    // The node's translation by pointer is the node's own channels: halfway, (1, 2, 3).
    assert_eq!(
        ["x", "y", "z"].map(|a| value(&format!("box.translation.{a}"), 0.5)),
        [1.0, 2.0, 3.0]
    );
    assert_eq!(value("/materials/0/alphaCutoff", 0.5), 0.5);
    // STEP: the first colour until t = 1, then the second.
    assert_eq!(value("/materials/0/pbrMetallicRoughness/baseColorFactor.0", 0.99), 1.0);
    assert_eq!(value("/materials/0/pbrMetallicRoughness/baseColorFactor.3", 1.0), 0.5);
    assert_eq!(value("/nodes/0/extensions/KHR_node_visibility/visible", 0.5), 1.0);
    assert_eq!(value("/nodes/0/extensions/KHR_node_visibility/visible", 1.0), 0.0);
    // The rig plays the node's channels.
    let rig = g.rig_for(clip);
    let mut pose = animcurve::Pose::for_clip(clip);
    clip.evaluate(0.5, &mut pose);
    assert_eq!(rig.joint_positions(&pose.values)[0], [1.0, 2.0, 3.0]);
    // A bool that is not STEP is refused, naming the channel and pointer.
    let e = gltf::parse("pointers.gltf", pointer_file("LINEAR").as_bytes(), None)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains(
            "channel 3 (/nodes/0/extensions/KHR_node_visibility/visible): integer (int or bool) outputs must be STEP"
        ),
        "{e}"
    );
}

/// A `.gltf` whose buffer is a separate file reads the same from its folder, from the
/// bytes given by URI (the npm package's way), and not at all from its bytes alone.
#[test]
fn a_separate_buffer_reads_from_its_folder_or_as_given_bytes() {
    use animcurve_io::gltf::{parse_with, ExternalBuffers};
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../testdata");
    let json = std::fs::read(root.join("external_buffer.gltf")).unwrap();
    let bin = std::fs::read(root.join("external_buffer.bin")).unwrap();
    let embedded = gltf::load(&root.join("two_animations.gltf")).unwrap();
    let from_folder = gltf::load(&root.join("external_buffer.gltf")).unwrap();
    let given = [("external_buffer.bin".to_string(), bin)];
    let from_bytes = parse_with("external_buffer.gltf", &json, ExternalBuffers::Given(&given)).unwrap();
    for file in [&from_folder, &from_bytes] {
        assert_eq!(file.animations.len(), embedded.animations.len());
        for (a, b) in file.animations.iter().zip(&embedded.animations) {
            for t in [0.0, 0.25, 0.5, 1.0, 2.0] {
                let (mut pa, mut pb) = (animcurve::Pose::for_clip(&a.clip), animcurve::Pose::for_clip(&b.clip));
                a.clip.evaluate(t, &mut pa);
                b.clip.evaluate(t, &mut pb);
                assert_eq!(pa, pb, "{} at {t}", a.name);
            }
        }
    }
    let missing = parse_with("external_buffer.gltf", &json, ExternalBuffers::Given(&[])).unwrap_err();
    assert!(
        missing
            .to_string()
            .contains("'external_buffer.bin', which was not given (given: none)"),
        "{missing}"
    );
    let none = parse_with("external_buffer.gltf", &json, ExternalBuffers::None).unwrap_err();
    assert!(none.to_string().contains("no folder was given"), "{none}");
    // Given as two lists (URIs, bytes), as JavaScript gives them: their lengths must agree.
    let paired = gltf::given_buffers(vec!["a.bin".into(), "b.bin".into()], vec![vec![1]]).unwrap_err();
    assert_eq!(
        paired.to_string(),
        "files: expected one file for each of the 2 uris, found 1"
    );
    assert_eq!(
        gltf::external_buffer_path(&root, "the%20buffer.bin"),
        root.join("the buffer.bin")
    );
}

/// A glTF's animation names from its document alone (no buffers needed), as `#name` picks
/// them; anything else is refused.
#[test]
fn animation_names_come_from_the_document_alone() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../testdata");
    // The separate buffer is not given: the names need none.
    let json = std::fs::read(root.join("external_buffer.gltf")).unwrap();
    assert_eq!(
        gltf::animation_names("external_buffer.gltf", &json).unwrap(),
        ["move", "turn"]
    );
    // An animation without a name is called by its index.
    let mut doc: serde_json::Value = serde_json::from_slice(&json).unwrap();
    doc["animations"][1].as_object_mut().unwrap().remove("name");
    let unnamed = serde_json::to_vec(&doc).unwrap();
    assert_eq!(
        gltf::animation_names("x.gltf", &unnamed).unwrap(),
        ["move", "animation1"]
    );
    let anim = std::fs::read(root.join("demo.anim")).unwrap();
    let e = gltf::animation_names("demo.anim", &anim).unwrap_err().to_string();
    assert_eq!(
        e,
        "demo.anim: not a glTF (.gltf or .glb): only a glTF has named animations"
    );
}

/// `testdata/sparse.gltf` (hand-written: a translation whose base view is replaced at key 1
/// by (5, 6, 7), a scale of zeros without a view replaced at keys 1 and 2 by 2s and 3s)
/// with `edit` applied to its JSON.
fn sparse_file(edit: impl FnOnce(&mut serde_json::Value)) -> String {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../testdata/sparse.gltf");
    let mut json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    edit(&mut json);
    json.to_string()
}

#[test]
fn sparse_accessors_substitute_their_values_with_or_without_a_view() {
    let g = gltf::parse("sparse.gltf", sparse_file(|_| {}).as_bytes(), None).unwrap();
    let clip = &g.animations[0].clip;
    let at = |name: &str, t: f64| clip.channels()[clip.scalar_named(name).unwrap()].evaluate(t);
    // Keys: translation (0,0,0), (5,6,7), (2,2,2); scale (0,0,0), (2,2,2), (3,3,3); linear.
    for (t, translation, scale) in [
        (0.0, [0.0, 0.0, 0.0], 0.0),
        (0.5, [2.5, 3.0, 3.5], 1.0),
        (1.0, [5.0, 6.0, 7.0], 2.0),
        (1.5, [3.5, 4.0, 4.5], 2.5),
        (2.0, [2.0; 3], 3.0),
    ] {
        for (k, axis) in ["x", "y", "z"].iter().enumerate() {
            assert_eq!(at(&format!("box.translation.{axis}"), t), translation[k], "t={t}");
            assert_eq!(at(&format!("box.scale.{axis}"), t), scale, "t={t}");
        }
    }
    // A pointer animation's sparse output (no view; its one value at index 1) reads as the
    // dense accessor it replaces: (0, 0, 0) then (2, 4, 6).
    let dense = pointer_file("STEP");
    let sparse = dense.replace(
        r#"{"bufferView":1,"componentType":5126,"count":2,"type":"VEC3"}"#,
        r#"{"componentType":5126,"count":2,"type":"VEC3","sparse":{"count":1,"indices":{"bufferView":4,"componentType":5121},"values":{"bufferView":1,"byteOffset":12}}}"#,
    );
    assert_ne!(sparse, dense);
    let (a, b) = (
        gltf::parse("dense.gltf", dense.as_bytes(), None).unwrap(),
        gltf::parse("sparse.gltf", sparse.as_bytes(), None).unwrap(),
    );
    let (a, b) = (&a.animations[0].clip, &b.animations[0].clip);
    for t in [0.0, 0.25, 1.0] {
        let values = |c: &animcurve::Clip| c.channels().iter().map(|ch| ch.evaluate(t)).collect::<Vec<f64>>();
        assert_eq!(values(a), values(b), "t={t}");
    }
}

/// A change to a glTF's JSON.
type Edit = Box<dyn FnOnce(&mut serde_json::Value)>;

#[test]
fn bad_sparse_accessors_are_refused_naming_the_accessor() {
    let cases: [(Edit, &str); 5] = [
        // Indices [1, 2] as two u16; read as bytes they are 1, 0: not rising.
        (
            Box::new(|j| j["accessors"][2]["sparse"]["indices"]["componentType"] = 5121.into()),
            "accessor 2 (animation 'sparse', channel 1: output values)'s sparse index 1 is 0: indices must rise strictly and stay below the count, 3",
        ),
        (
            Box::new(|j| j["accessors"][2]["sparse"]["count"] = 4.into()),
            "accessor 2 (animation 'sparse', channel 1: output values)'s sparse count is 4; it must be 1 to the accessor's count, 3",
        ),
        // Index 2 of an accessor of two.
        (
            Box::new(|j| j["accessors"][2]["count"] = 2.into()),
            "sparse index 1 is 2: indices must rise strictly and stay below the count, 2",
        ),
        // Values past their view.
        (
            Box::new(|j| j["accessors"][2]["sparse"]["values"]["byteOffset"] = 16.into()),
            "accessor 2 (animation 'sparse', channel 1: output values)'s sparse values: 2 elements of 12 bytes do not fit its view of 24 bytes",
        ),
        (
            Box::new(|j| {
                j["accessors"][2].as_object_mut().unwrap().remove("sparse");
            }),
            // (The `gltf` crate's validation refuses it first.)
            "not a valid glTF: invalid glTF: accessors[2].bufferView: Missing data",
        ),
    ];
    for (edit, want) in cases {
        let e = gltf::parse("bad.gltf", sparse_file(edit).as_bytes(), None)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("bad.gltf: ") && e.contains(want), "{e}");
    }
}
