//! glTF on the command line: `info` lists the animations, `FILE#NAME` picks one, `pose`
//! poses the nodes (hand-calculated on a two-node file the project wrote).

mod common;
use common::{error_of, stdout_of, testdata};

#[test]
fn info_lists_animations_and_a_name_picks_one() {
    let file = testdata("two_animations.gltf");
    let info = stdout_of(&["info", &file]);
    assert!(
        info.contains("animations: 2 (shown: the first; FILE#NAME or FILE#INDEX picks another)"),
        "{info}"
    );
    assert!(info.contains("0       move") && info.contains("1       turn"), "{info}");
    // move: the root goes from (0, 0, 0) to (1, 2, 3) over half a second, in a straight
    // line; the tip sits 1 above it.
    let pose = stdout_of(&["pose", &file, &format!("{file}#move"), "--time", "0.25"]);
    assert_eq!(pose, "root 0.5 1 1.5\ntip 0.5 2 1.5\n");
    // turn: a quarter turn about z with zero tangents (CUBICSPLINE): halfway, the
    // components' Hermite is half of each, normalized: 45 degrees.
    let q = stdout_of(&["eval", &format!("{file}#1"), "--times", "0.25", "--euler", "XYZ"]);
    let angles: Vec<f64> = q.split_whitespace().skip(1).map(|x| x.parse().unwrap()).collect();
    assert!((angles[2] - 45.0).abs() < 1e-4 && angles[0].abs() < 1e-9, "{q}");
    let e = error_of(&["info", &format!("{file}#walk")]);
    assert!(e.contains("no animation 'walk' (it has 'move', 'turn')"), "{e}");
    // A name after a file that has no named animations says so (it once fell through to
    // "no such file" for the whole path).
    let e = error_of(&["info", &format!("{}#1", testdata("walker.anim"))]);
    assert!(
        e.contains("walker.anim: '#1' picks one of a glTF's animations; this file is not a glTF"),
        "{e}"
    );
}

#[test]
fn convert_writes_any_clip_as_an_anim_with_its_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let times = "0,0.1,0.25,0.3333,0.5,0.7,-1,2";
    // A glTF's keyframes and rotation tracks carry over exactly: the same printed numbers.
    let gltf = format!("{}#turn", testdata("two_animations.gltf"));
    let out = dir.path().join("turn.anim").display().to_string();
    let said = stdout_of(&["convert", &gltf, &out]);
    assert!(
        said.starts_with("0 channels (0 from samples), 1 rotation track -> "),
        "{said}"
    );
    assert_eq!(
        stdout_of(&["eval", &out, "--times", times]),
        stdout_of(&["eval", &gltf, "--times", times])
    );
    // A capture's linear samples become keys joined by lines: equal to rounding.
    let out = dir.path().join("tiny.anim").display().to_string();
    stdout_of(&["convert", &testdata("tiny.bvh"), &out]);
    let numbers = |s: String| -> Vec<f64> { s.split_whitespace().map(|x| x.parse().unwrap()).collect() };
    let (a, b) = (
        numbers(stdout_of(&["eval", &out, "--times", times])),
        numbers(stdout_of(&["eval", &testdata("tiny.bvh"), "--times", times])),
    );
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() <= 1e-12 * (1.0 + y.abs()), "{x} vs {y}");
    }
    let e = error_of(&[
        "convert",
        &testdata("tiny.bvh"),
        &dir.path().join("x.png").display().to_string(),
    ]);
    assert!(
        e.contains("convert writes .anim, .gltf/.glb, .usda, .csv, .bvh or .acz files"),
        "{e}"
    );
}

#[test]
fn convert_and_fit_write_gltf_that_poses_as_the_source() {
    let dir = tempfile::tempdir().unwrap();
    let glb = dir.path().join("tiny.glb").display().to_string();
    let said = stdout_of(&["convert", &testdata("tiny.bvh"), &glb]);
    assert!(said.contains("LINEAR") && said.contains(&glb), "{said}");
    assert!(said.contains("note: sampled Euler angles"), "{said}");
    // The joints sit where the BVH puts them, at every frame (float32 in the file).
    for t in ["0", "0.1", "0.2"] {
        let from_bvh = stdout_of(&["pose", &testdata("tiny.bvh"), &testdata("tiny.bvh"), "--time", t]);
        let from_glb = stdout_of(&["pose", &glb, &glb, "--time", t]);
        for (a, b) in from_bvh.lines().zip(from_glb.lines()) {
            let (na, va) = a.split_once(' ').unwrap();
            let (nb, vb) = b.split_once(' ').unwrap();
            assert_eq!(na, nb);
            for (x, y) in va.split(' ').zip(vb.split(' ')) {
                let (x, y): (f64, f64) = (x.parse().unwrap(), y.parse().unwrap());
                assert!((x - y).abs() <= 1e-5 * (1.0 + x.abs()), "t={t} {na}: {x} vs {y}");
            }
        }
    }
    let fitted = dir.path().join("fit.gltf").display().to_string();
    let said = stdout_of(&["fit", &testdata("tiny.bvh"), "-o", &fitted, "--tolerance", "0.01"]);
    assert!(
        said.contains("rotation tracks") && said.contains("CUBICSPLINE"),
        "{said}"
    );
    assert!(std::fs::read_to_string(&fitted).unwrap().contains("\"CUBICSPLINE\""));
}

#[test]
fn convert_with_a_rate_writes_a_gltf_of_samples_at_its_frames() {
    // The walker's keys with tangents sampled at 10 fps over 0..1 s: 11 LINEAR keys a
    // sampler, each the source's value at its frame (its cubic between them is not kept).
    let dir = tempfile::tempdir().unwrap();
    let glb = dir.path().join("w.glb").display().to_string();
    let (walker, skel) = (testdata("walker.anim"), testdata("walker.skel"));
    let convert = |from: &'static str, to: &'static str| {
        [
            "convert", &walker, &glb, "--skel", &skel, "--rate", "10", "--range", from, to,
        ]
        .map(String::from)
    };
    let said = stdout_of(&convert("0", "1").each_ref().map(String::as_str));
    assert!(said.contains("17 samplers: 17 LINEAR (187 keys)"), "{said}");
    assert!(said.contains("note: sampled at 10 fps into LINEAR samplers"), "{said}");
    // `eval`'s one value at `t` of `channel` in `file`.
    let value = |file: &str, channel: &str, t: &str| -> f64 {
        let out = stdout_of(&["eval", file, "--times", t, "--channel", channel]);
        out.split(' ').nth(1).unwrap().trim().parse().unwrap()
    };
    let at = |t: &str| value(&glb, "pelvis.translation.y", t);
    for t in ["0.3", "0.7"] {
        let (a, b) = (at(t), value(&walker, "1", t));
        assert!((a - b).abs() <= 1e-7, "t={t}: {a} vs {b}");
    }
    // Between two frames, the line between them (the source's cubic differs there).
    let (mid, ends) = (at("0.35"), [at("0.3"), at("0.4")]);
    assert!((mid - (ends[0] + ends[1]) / 2.0).abs() <= 1e-7, "{mid} vs {ends:?}");
    let e = error_of(&convert("2", "1").each_ref().map(String::as_str));
    assert!(
        e.contains("the times to sample must be finite, start <= end; found 2 to 1"),
        "{e}"
    );
}

#[test]
fn markers_go_into_the_animations_extras_and_come_back() {
    let dir = tempfile::tempdir().unwrap();
    let path = |name: &str| dir.path().join(name).display().to_string();
    // The course walker with two footsteps (version 2 holds markers).
    let walker = std::fs::read_to_string(testdata("walker.anim")).unwrap();
    let marked = walker.replacen(
        "animation {\n",
        "animation {\n  version 2\n  marker step 0.25\n  marker land 0.7\n",
        1,
    );
    std::fs::write(path("m.anim"), marked).unwrap();
    let skel = testdata("walker.skel");
    let said = stdout_of(&["convert", &path("m.anim"), &path("m.gltf"), "--skel", &skel]);
    assert!(!said.contains("are not written"), "{said}");
    let text = std::fs::read_to_string(path("m.gltf")).unwrap();
    let mut json: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(
        json["animations"][0]["extras"],
        serde_json::json!({"markers": [{"name": "step", "time": 0.25}, {"name": "land", "time": 0.7}]})
    );
    assert!(stdout_of(&["info", &path("m.gltf")]).contains("markers: step at 0.25, land at 0.7"));
    // A range that leaves one out says so.
    let said = stdout_of(&[
        "convert",
        &path("m.anim"),
        &path("r.glb"),
        "--skel",
        &skel,
        "--range",
        "0",
        "0.5",
    ]);
    assert!(
        said.contains("note: 1 marker (land) is not written: outside the exported times 0 to 0.5"),
        "{said}"
    );
    assert!(stdout_of(&["info", &path("r.glb")]).contains("markers: step at 0.25\n"));
    // Past the keys, the range grows to hold the marker; another application's shape is
    // left alone.
    for (extras, said) in [
        (r#"{"markers":[{"name":"late","time":9}]}"#, "range: 0 .. 9\n"),
        (r#"{"markers":["step at 0.25"]}"#, "range: 0 .. 1\n"),
        (r#"{"markers":{"step":0.25}}"#, "range: 0 .. 1\n"),
    ] {
        json["animations"][0]["extras"] = serde_json::from_str(extras).unwrap();
        std::fs::write(path("e.gltf"), json.to_string()).unwrap();
        let info = stdout_of(&["info", &path("e.gltf")]);
        assert!(info.contains(said), "{extras}: {info}");
        assert_eq!(
            info.contains("markers: late at 9"),
            said.contains('9'),
            "{extras}: {info}"
        );
    }
}

#[test]
fn gltf_output_refusals_say_what_was_expected() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("w.glb").display().to_string();
    let e = error_of(&["convert", &testdata("walker.anim"), &out]);
    assert!(e.contains("this input has no rig") && e.contains("--skel"), "{e}");
    let e = error_of(&[
        "convert",
        &testdata("walker.anim"),
        &out,
        "--skel",
        &testdata("walker.skel"),
        "--range",
        "2",
        "1",
    ]);
    assert!(e.contains("start <= end"), "{e}");
    let anim = dir.path().join("w.anim").display().to_string();
    let e = error_of(&["convert", &testdata("walker.anim"), &anim, "--range", "0", "1"]);
    assert!(e.contains("for a glTF output"), "{e}");
    assert!(!std::path::Path::new(&out).exists(), "nothing written on a refusal");
}

/// Per time, a file's rotation track `name` as `eval` prints it (w x y z), or its
/// rotation vector `name.rotvec.*` turned into a quaternion here (the exponential map,
/// by hand: axis times sin of half the angle).
fn rotations_at(file: &str, times: &[f64], joint: &str) -> Vec<[f64; 4]> {
    let list: Vec<String> = times.iter().map(|t| t.to_string()).collect();
    let info = stdout_of(&["info", file]);
    let track = format!("{joint}.rotation");
    let columns: Vec<String> = if info.contains(&track) {
        vec![track]
    } else {
        ["x", "y", "z"].iter().map(|a| format!("{joint}.rotvec.{a}")).collect()
    };
    let mut args = vec!["eval", file, "--times"];
    let joined = list.join(",");
    args.push(&joined);
    for c in &columns {
        args.extend(["--channel", c.as_str()]);
    }
    stdout_of(&args)
        .lines()
        .map(|line| {
            let v: Vec<f64> = line.split_whitespace().skip(1).map(|x| x.parse().unwrap()).collect();
            if v.len() == 4 {
                [v[0], v[1], v[2], v[3]]
            } else {
                let angle = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                let s = if angle > 0.0 { (angle / 2.0).sin() / angle } else { 0.5 };
                [(angle / 2.0).cos(), v[0] * s, v[1] * s, v[2] * s]
            }
        })
        .collect()
}

/// The angle (radians) between two rotations given as quaternions.
fn angle_between(a: [f64; 4], b: [f64; 4]) -> f64 {
    let dot: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
    let norms = (a.iter().map(|x| x * x).sum::<f64>() * b.iter().map(|x| x * x).sum::<f64>()).sqrt();
    2.0 * (dot.abs() / norms).min(1.0).acos()
}

#[test]
fn compress_takes_a_gltfs_rotation_tracks_as_rotation_vectors_that_play_on_its_nodes() {
    let dir = tempfile::tempdir().unwrap();
    let path = |name: &str| dir.path().join(name).display().to_string();
    let source = format!("{}#turn", testdata("two_animations.gltf"));
    // The quarter turn of `tip`, within 0.01 degrees (each component within that over
    // sqrt(3), in radians).
    let tolerance = 0.01f64.to_radians();
    let said = stdout_of(&[
        "compress",
        &source,
        "-o",
        &path("turn.acz"),
        "--tolerance",
        "1e-3",
        "--rotation-tolerance",
        "0.01",
    ]);
    assert!(said.starts_with("3 channels, "), "{said}");
    let info = stdout_of(&["info", &path("turn.acz")]);
    assert!(
        info.contains("tip.rotvec.z") && !info.contains("rotation tracks"),
        "{info}"
    );
    // At every sample (60 a second), the rotation within the tolerance of the source's.
    let frames: Vec<f64> = (0..=30).map(|k| k as f64 / 60.0).collect();
    let want = rotations_at(&source, &frames, "tip");
    let worst = |got: Vec<[f64; 4]>| {
        got.iter()
            .zip(&want)
            .map(|(a, b)| angle_between(*a, *b))
            .fold(0.0, f64::max)
    };
    let compressed = worst(rotations_at(&path("turn.acz"), &frames, "tip"));
    assert!(compressed <= tolerance + 1e-9, "{compressed} rad");
    // (Not much less: the tolerance was taken in degrees, not radians.)
    assert!(compressed > tolerance / 10.0, "{compressed} rad");
    // Halfway, 45 degrees about z (the source's zero tangents: the mean of the two keys).
    let half = rotations_at(&path("turn.acz"), &[0.25], "tip")[0];
    let eighth = std::f64::consts::FRAC_PI_8;
    assert!(
        angle_between(half, [eighth.cos(), 0.0, 0.0, eighth.sin()]) <= tolerance,
        "{half:?}"
    );
    // The glTF's nodes play it: back to a glTF on them, a rotation track again (float32).
    let said = stdout_of(&[
        "convert",
        &path("turn.acz"),
        &path("back.gltf"),
        "--skel",
        &testdata("two_animations.gltf"),
    ]);
    assert!(said.contains("2 nodes, 1 sampler: "), "{said}");
    let back = worst(rotations_at(&path("back.gltf"), &frames, "tip"));
    assert!(back <= tolerance + 1e-6, "{back} rad");
    // `convert` to an .acz keeps every sample: the same rotations to rounding, and says so.
    let said = stdout_of(&["convert", &source, &path("every.acz")]);
    assert!(said.contains("note: 1 rotation track as rotation vectors"), "{said}");
    let every = worst(rotations_at(&path("every.acz"), &frames, "tip"));
    assert!(every < 1e-12, "{every} rad");
}

#[test]
fn compressing_the_shared_fox_holds_every_joints_angle() {
    let Some(fox) = animcurve_io::shared_data::file("gltf/Fox.glb") else {
        return;
    };
    let fox = fox.display().to_string();
    let dir = tempfile::tempdir().unwrap();
    let acz = dir.path().join("fox.acz").display().to_string();
    stdout_of(&[
        "compress",
        &fox,
        "-o",
        &acz,
        "--tolerance",
        "0.01",
        "--rotation-tolerance",
        "0.05",
    ]);
    let tolerance = 0.05f64.to_radians();
    let frames: Vec<f64> = (0..=205).map(|k| k as f64 / 60.0).collect();
    let info = stdout_of(&["info", &fox]);
    let joints: Vec<&str> = info
        .lines()
        .filter_map(|l| l.split_whitespace().nth(1)?.strip_suffix(".rotation"))
        .collect();
    assert_eq!(joints.len(), 20, "{info}");
    for joint in joints {
        let (want, got) = (rotations_at(&fox, &frames, joint), rotations_at(&acz, &frames, joint));
        for ((a, b), t) in got.iter().zip(&want).zip(&frames) {
            let e = angle_between(*a, *b);
            assert!(e <= tolerance + 1e-9, "{joint} at {t}: {e} rad");
        }
    }
}
