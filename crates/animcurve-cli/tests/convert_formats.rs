//! `animcurve convert` between every format read and written: each output read back (by
//! `eval`) gives the input's numbers where both formats hold them, and says so where not.

mod common;
use common::{error_of, stdout_of, testdata};

/// `eval` of `file` at `times`, as numbers per row (time first).
fn eval(file: &str, times: &str) -> Vec<Vec<f64>> {
    stdout_of(&["eval", file, "--times", times])
        .lines()
        .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .collect()
}

fn assert_close(a: &[Vec<f64>], b: &[Vec<f64>], tolerance: f64, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}");
    for (ra, rb) in a.iter().zip(b) {
        assert_eq!(ra.len(), rb.len(), "{what}");
        for (x, y) in ra.iter().zip(rb) {
            assert!((x - y).abs() <= tolerance * (1.0 + x.abs()), "{what}: {x} vs {y}");
        }
    }
}

#[test]
fn every_written_format_reads_back_to_the_source_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let out = |name: &str| dir.path().join(name).display().to_string();
    let bvh = testdata("tiny.bvh");
    let frames = "0,0.0333333,0.0666666,0.0999999,0.1333332,0.1666665";
    let source = eval(&bvh, frames);
    // Samples kept exactly: .acz (tolerance 0), .bvh (the same hierarchy), .anim (keys),
    // .csv (the samples printed, read back as raw channels).
    for name in ["t.acz", "t.bvh", "t.anim", "t.usda", "t.csv"] {
        let said = stdout_of(&["convert", &bvh, &out(name)]);
        assert!(said.contains(&out(name)), "{said}");
        assert_close(&eval(&out(name), frames), &source, 1e-12, name);
        // Only the course .anim leaves the BVH's channel names out, and says so.
        let note =
            "note: a course .anim has its channels by index: 'hips.Xposition' and the other names are not written";
        assert_eq!(said.contains(note), name == "t.anim", "{name}: {said}");
        let first = stdout_of(&["info", &out(name)])
            .lines()
            .nth(4)
            .unwrap_or_default()
            .to_string();
        assert_eq!(first.contains("hips.Xposition"), name != "t.anim", "{name}: {first}");
    }
    let fitted = stdout_of(&["fit", &bvh, "-o", &out("f.anim"), "--tolerance", "0.1"]);
    assert!(
        fitted.contains("'hips.Xposition' and the other names are not written"),
        "{fitted}"
    );
    // Markers: an .anim keeps them through convert and fit (both dropped them); any other
    // output says it leaves them out.
    let marked = testdata("weighted.anim");
    let markers = "markers: step at 1, land at 2.5";
    assert!(stdout_of(&["info", &marked]).contains(markers));
    let json = stdout_of(&["info", &marked, "--json"]);
    assert!(
        json.contains(r#""markers":[{"name":"step","time":1.0},{"name":"land","time":2.5}]"#),
        "{json}"
    );
    stdout_of(&["convert", &marked, &out("m.anim")]);
    stdout_of(&["fit", &marked, "-o", &out("mf.anim"), "--tolerance", "0.01"]);
    for kept in ["m.anim", "mf.anim"] {
        assert!(stdout_of(&["info", &out(kept)]).contains(markers), "{kept}");
    }
    let left_out = "note: 2 markers (step, land) are not written: .anim, .acz, glTF and .usda keep markers";
    // .usda keeps them in the clip prim's customData (time codes).
    let said = stdout_of(&["convert", &marked, &out("m.usda")]);
    assert!(!said.contains("are not written"), "{said}");
    assert!(stdout_of(&["info", &out("m.usda")]).contains(markers));
    let said = stdout_of(&["convert", &marked, &out("m.usda"), "--time-codes-per-second", "30"]);
    assert!(!said.contains("are not written"), "{said}");
    let usda = std::fs::read_to_string(out("m.usda")).unwrap();
    assert!(
        usda.contains("string[] markerNames = [\"step\", \"land\"]\n            double[] markerTimes = [30, 75]"),
        "{usda}"
    );
    assert!(stdout_of(&["info", &out("m.usda")]).contains(markers));
    // .acz keeps them after its channels.
    let said = stdout_of(&["compress", &marked, "-o", &out("m.acz"), "--tolerance", "0.01"]);
    assert!(!said.contains("are not written"), "{said}");
    assert!(stdout_of(&["info", &out("m.acz")]).contains(markers));
    let said = stdout_of(&["bake", &marked, "--rate", "10", "-o", &out("m.csv")]);
    assert_eq!(said.matches(left_out).count(), 1, "{said}");
    let said = stdout_of(&["convert", &marked, &out("c.csv"), "--rate", "10"]);
    assert_eq!(said.matches(left_out).count(), 1, "{said}");
    let course = stdout_of(&["convert", &testdata("walker.anim"), &out("w.anim")]);
    assert!(
        !course.contains("note:"),
        "a course file's own channels have no names to lose: {course}"
    );
    // The CSV is the samples themselves: time, then one column per channel.
    stdout_of(&["convert", &bvh, &out("t.csv")]);
    let csv = std::fs::read_to_string(out("t.csv")).unwrap();
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_close(&rows, &source, 1e-12, "t.csv");
    // A keyframe clip kept by .acz at its samples: exact there.
    let walker = testdata("walker.anim");
    let said = stdout_of(&["convert", &walker, &out("w.acz"), "--rate", "20"]);
    assert!(said.contains("note: 51 keyframe channels sampled at 20 fps"), "{said}");
    let at = "0,0.05,0.5,0.95";
    assert_close(&eval(&out("w.acz"), at), &eval(&walker, at), 1e-12, "w.acz");
}

#[test]
fn the_output_may_be_named_with_dash_o_as_every_other_command_takes_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = |name: &str| dir.path().join(name).display().to_string();
    let walker = testdata("walker.anim");
    let said = stdout_of(&["convert", &walker, "-o", &out("w.usda")]);
    assert!(said.ends_with(&format!("-> {}\n", out("w.usda"))), "{said}");
    let at = "0,0.25,0.5";
    assert_close(&eval(&out("w.usda"), at), &eval(&walker, at), 1e-12, "-o w.usda");
    // Named twice or not at all: refused, naming the two ways.
    let twice = error_of(&["convert", &walker, &out("a.anim"), "-o", &out("b.anim")]);
    assert!(twice.contains("cannot be used with"), "{twice}");
    let never = error_of(&["convert", &walker]);
    assert!(never.contains("<OUTPUT>"), "{never}");
}

#[test]
fn what_a_format_cannot_hold_is_refused_with_the_way_out() {
    let dir = tempfile::tempdir().unwrap();
    let out = |name: &str| dir.path().join(name).display().to_string();
    let e = error_of(&["convert", &testdata("walker.anim"), &out("w.csv")]);
    assert!(e.contains("a .csv output samples the clip: give --rate FPS"), "{e}");
    let e = error_of(&["convert", &testdata("tiny_turn.anim"), &out("t.csv"), "--rate", "10"]);
    assert!(
        e.contains("this clip has 2 rotation tracks (an .anim, .glb or .usda keeps them)"),
        "{e}"
    );
    let e = error_of(&["convert", &testdata("tiny_turn.anim"), &out("t.acz")]);
    assert!(e.contains("2 rotation tracks (.anim, glTF and .usda keep them; an .acz takes a glTF's or a .usda's as rotation vectors, and a BVH's with `compress --rotations quaternion`)"), "{e}");
    let e = error_of(&["convert", &testdata("walker.anim"), &out("w.bvh"), "--rate", "10"]);
    assert!(
        e.contains("a .bvh output needs a hierarchy: the input's own or --skel's (.skel, BVH, glTF or UsdSkel .usda)"),
        "{e}"
    );
    let e = error_of(&["convert", &testdata("walker.anim"), &out("w.anim"), "--rate", "10"]);
    assert!(e.contains("--rate is for the sampled outputs"), "{e}");
}

/// `pose` output as (name, position) rows.
fn posed(args: &[&str]) -> Vec<(String, [f64; 3])> {
    stdout_of(args)
        .lines()
        .map(|l| {
            let mut w = l.split_whitespace();
            let name = w.next().unwrap().to_string();
            let p: Vec<f64> = w.map(|x| x.parse().unwrap()).collect();
            (name, [p[0], p[1], p[2]])
        })
        .collect()
}

#[test]
fn any_rig_becomes_a_bvh_that_poses_the_same() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("walker.bvh").display().to_string();
    let (anim, skel) = (testdata("walker.anim"), testdata("walker.skel"));
    let said = stdout_of(&["convert", &anim, &out, "--skel", &skel, "--rate", "24"]);
    assert!(said.contains("16 joints, 25 frames at 24 fps"), "{said}");
    // At every frame the BVH's joints sit where the course skeleton puts them.
    for f in [0, 5, 12, 24] {
        let t = format!("{}", f as f64 / 24.0);
        let want = posed(&["pose", &skel, &anim, "--time", &t]);
        let got = posed(&["pose", &out, &out, "--time", &t]);
        for ((wn, wp), (gn, gp)) in want.iter().zip(&got) {
            assert_eq!(wn, gn);
            for k in 0..3 {
                assert!((wp[k] - gp[k]).abs() < 1e-9, "t={t} {wn}: {wp:?} vs {gp:?}");
            }
        }
    }
    // Rotation tracks on a BVH's hierarchy: sampled into its Euler channels.
    let turns = dir.path().join("turns.bvh").display().to_string();
    stdout_of(&[
        "convert",
        &testdata("tiny_turn.anim"),
        &turns,
        "--skel",
        &testdata("tiny.bvh"),
        "--rate",
        "4",
    ]);
    let want = posed(&[
        "pose",
        &testdata("tiny.bvh"),
        &testdata("tiny_turn.anim"),
        "--time",
        "0.5",
    ]);
    let got = posed(&["pose", &turns, &turns, "--time", "0.5"]);
    for ((_, wp), (_, gp)) in want.iter().zip(&got) {
        for k in 0..3 {
            assert!((wp[k] - gp[k]).abs() < 1e-9, "{wp:?} vs {gp:?}");
        }
    }
}

#[test]
fn a_usdskel_character_is_a_rig_for_pose_and_info_says_so() {
    // The walker written as a UsdSkel character and read back: `info` names its skeleton,
    // `pose` puts every joint where the skeleton file and the clip put them (float32
    // samples), and the layer converts to a glTF on its own joints.
    let dir = tempfile::tempdir().unwrap();
    let out = |name: &str| dir.path().join(name).display().to_string();
    let (walker, skel) = (testdata("walker.anim"), testdata("walker.skel"));
    let said = stdout_of(&[
        "convert",
        &walker,
        &out("w.usda"),
        "--skel",
        &skel,
        "--usd-skel",
        "--rate",
        "24",
    ]);
    assert!(
        said.contains("16 joints as a UsdSkel skeleton, sampled at 24 fps"),
        "{said}"
    );
    let info = stdout_of(&["info", &out("w.usda")]);
    assert!(
        info.contains("skeleton: 16 joints (UsdSkel), a rig: `animcurve pose "),
        "{info}"
    );
    let json: serde_json::Value = serde_json::from_str(&stdout_of(&["info", &out("w.usda"), "--json"])).unwrap();
    assert_eq!(json["skeleton"]["joints"][3], "head");
    for t in ["0", "0.5", "0.75"] {
        let want = posed(&["pose", &skel, &walker, "--time", t]);
        let got = posed(&["pose", &out("w.usda"), &out("w.usda"), "--time", t]);
        assert_eq!(got.len(), want.len());
        for ((gn, g), (wn, w)) in got.iter().zip(&want) {
            assert_eq!(gn, wn);
            assert!(
                (0..3).all(|c| (g[c] - w[c]).abs() <= 2e-6),
                "t={t} {gn}: {g:?} vs {w:?}"
            );
        }
    }
    let said = stdout_of(&["convert", &out("w.usda"), &out("w.glb")]);
    assert!(said.contains("16 nodes"), "{said}");
    let e = error_of(&["pose", &walker, &walker, "--time", "0"]);
    assert!(e.contains("a USD layer with a UsdSkel Skeleton"), "{e}");
}
