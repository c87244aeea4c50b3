//! `animcurve euler-filter` and `--euler-filter` on BVH import: a hand-written wrap.

mod common;
use common::{error_of, stdout_of, testdata};

const WRAPPED: &str = "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\nEnd Site\n{\nOFFSET 0 1 0\n}\n}\nMOTION\nFrames: 3\nFrame Time: 0.5\n170 0 0\n179 0 0\n-172 0 0\n";

#[test]
fn the_filter_command_and_flag_unroll_a_wrap() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("w.bvh");
    std::fs::write(&input, WRAPPED).unwrap();
    let (i, out) = (
        input.display().to_string(),
        dir.path().join("f.bvh").display().to_string(),
    );
    let said = stdout_of(&["euler-filter", &i, "-o", &out]);
    assert!(said.starts_with("1 of 9 angles changed (3 frames)"), "{said}");
    let z = stdout_of(&["eval", &out, "--times", "1", "--channel", "a.Zrotation"]);
    assert_eq!(z, "1 188\n");
    // The same on import: a fit of the filtered file passes 188 at t = 1, not -172.
    let fitted = dir.path().join("f.anim").display().to_string();
    stdout_of(&["fit", &i, "--tolerance", "0.001", "--euler-filter", "-o", &fitted]);
    let z: f64 = stdout_of(&["eval", &fitted, "--times", "1", "--channel", "0"])
        .split_whitespace()
        .nth(1)
        .unwrap()
        .parse()
        .unwrap();
    assert!((z - 188.0).abs() <= 0.001, "{z}");
    let e = error_of(&[
        "fit",
        &testdata("demo.anim"),
        "--tolerance",
        "0.1",
        "--euler-filter",
        "-o",
        &fitted,
    ]);
    assert!(e.contains("--euler-filter:") && e.contains("not BVH"), "{e}");
    let e = error_of(&[
        "euler-filter",
        &i,
        "-o",
        &dir.path().join("x.anim").display().to_string(),
    ]);
    assert!(e.contains("euler-filter writes .bvh files"), "{e}");
}

#[test]
fn pose_takes_a_bvh_as_its_rig_and_a_times_file() {
    let dir = tempfile::tempdir().unwrap();
    // A root that moves along x, a child 1 below it; at t = 0.5 the root turns 90 degrees
    // about z, so the child at (0, -1, 0) in the root's frame is at (x + 1, 0, 0).
    let text = "HIERARCHY\nROOT hip\n{\nOFFSET 0 0 0\nCHANNELS 4 Xposition Yposition Zposition Zrotation\nJOINT knee\n{\nOFFSET 0 -1 0\nCHANNELS 1 Zrotation\nEnd Site\n{\nOFFSET 0 -1 0\n}\n}\n}\nMOTION\nFrames: 2\nFrame Time: 0.5\n0 0 0 0 0\n2 0 0 90 0\n";
    let bvh = dir.path().join("r.bvh");
    std::fs::write(&bvh, text).unwrap();
    let b = bvh.display().to_string();
    let at = stdout_of(&["pose", &b, &b, "--time", "0.5"]);
    let knee: Vec<f64> = at
        .lines()
        .nth(1)
        .unwrap()
        .split_whitespace()
        .skip(1)
        .map(|v| v.parse().unwrap())
        .collect();
    assert_eq!(at.lines().next().unwrap(), "hip 2 0 0");
    assert!((knee[0] - 3.0).abs() < 1e-12 && knee[1].abs() < 1e-12, "{at}");
    let times = dir.path().join("t.txt");
    std::fs::write(&times, "0\n# a comment\n0.5\n").unwrap();
    let lines = stdout_of(&["pose", &b, &b, "--times-file", &times.display().to_string()]);
    let first: Vec<&str> = lines.lines().map(|l| l.split(' ').next().unwrap()).collect();
    assert_eq!(first, ["0", "0", "0.5", "0.5"], "{lines}");
    assert_eq!(lines.lines().nth(2).unwrap(), "0.5 hip 2 0 0");
    // A clip with fewer channels than the rig takes is refused, naming both counts.
    let e = error_of(&["pose", &b, &testdata("line_and_step.anim"), "--time", "0"]);
    assert!(
        e.contains("the BVH rig takes 5 channels (its hierarchy's, in file order); found 2"),
        "{e}"
    );
    let e = error_of(&["pose", &testdata("demo.anim"), &b, "--time", "0"]);
    assert!(e.contains("a rig is a course skeleton"), "{e}");
}

/// The rotation angle (degrees) between two `w x y z` quaternions.
fn angle_degrees(a: [f64; 4], b: [f64; 4]) -> f64 {
    let dot: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
    (2.0 * dot.abs().min(1.0).acos()).to_degrees()
}

/// `Rz(z) Rx(x) Ry(y)` (degrees) as `w x y z`, from the axis quaternions by hand.
fn zxy(z: f64, x: f64, y: f64) -> [f64; 4] {
    let mul = |a: [f64; 4], b: [f64; 4]| {
        [
            a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
            a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
            a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
            a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
        ]
    };
    let half = |d: f64| (d.to_radians() / 2.0).sin_cos();
    let (sz, cz) = half(z);
    let (sx, cx) = half(x);
    let (sy, cy) = half(y);
    mul(mul([cz, 0.0, 0.0, sz], [cx, sx, 0.0, 0.0]), [cy, 0.0, sy, 0.0])
}

#[test]
fn fit_with_rotation_tracks_holds_the_angle_and_poses_the_bvh() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("q.anim").display().to_string();
    let said = stdout_of(&[
        "fit",
        &testdata("tiny.bvh"),
        "--tolerance",
        "0.001",
        "--rotation-tolerance",
        "0.5",
        "--rotations",
        "quaternion",
        "-o",
        &out,
    ]);
    assert!(said.contains("2 rotation tracks, 12 rotations ->"), "{said}");
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.starts_with("animation {\n  version 2\n"), "{text}");
    let info = stdout_of(&["info", &out]);
    assert!(
        info.contains("rotation tracks: 2") && info.contains("knee.rotation"),
        "{info}"
    );
    // Every frame of the file (Zrotation Xrotation Yrotation, degrees) is within 0.5
    // degrees of the fitted track, the angle computed here by hand.
    let bvh = std::fs::read_to_string(testdata("tiny.bvh")).unwrap();
    let frames: Vec<Vec<f64>> = bvh
        .lines()
        .skip_while(|l| !l.starts_with("Frame Time"))
        .skip(1)
        .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .collect();
    for (f, row) in frames.iter().enumerate() {
        let t = (f as f64 * 0.0333333).to_string();
        let line = stdout_of(&[
            "eval",
            &out,
            "--times",
            &t,
            "--channel",
            "hips.rotation",
            "--channel",
            "knee.rotation",
        ]);
        let n: Vec<f64> = line.split_whitespace().skip(1).map(|x| x.parse().unwrap()).collect();
        for (joint, first) in [(0usize, 3usize), (1, 6)] {
            let got = [n[4 * joint], n[4 * joint + 1], n[4 * joint + 2], n[4 * joint + 3]];
            let want = zxy(row[first], row[first + 1], row[first + 2]);
            let e = angle_degrees(got, want);
            assert!(e <= 0.5 + 1e-9, "frame {f} joint {joint}: {e} degrees");
        }
    }
    // The same BVH poses from the fitted tracks: the knee's end within the fit's reach of
    // the file's own pose.
    let tracked = stdout_of(&["pose", &testdata("tiny.bvh"), &out, "--time", "0.0666666"]);
    let direct = stdout_of(&[
        "pose",
        &testdata("tiny.bvh"),
        &testdata("tiny.bvh"),
        "--time",
        "0.0666666",
    ]);
    let numbers = |s: &str| -> Vec<f64> { s.split_whitespace().filter_map(|x| x.parse().ok()).collect() };
    let (a, b) = (numbers(&tracked), numbers(&direct));
    assert_eq!(a.len(), b.len());
    // 0.5 degrees at two joints over 8.5 units of leg: at most about 0.075 units.
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() < 0.08, "{tracked}\n{direct}");
    }
    // A clip of tracks against a rig that has other joints is refused with the counts.
    let e = error_of(&["pose", &testdata("walker.skel"), &out, "--time", "0"]);
    assert!(e.contains("with rotation tracks the rig takes"), "{e}");
    let e = error_of(&[
        "fit",
        &testdata("demo.anim"),
        "--tolerance",
        "0.1",
        "--rotations",
        "quaternion",
        "-o",
        &out,
    ]);
    assert!(e.contains("--rotations quaternion:") && e.contains("not BVH"), "{e}");
}

/// Track `name` of `file` at `times` (comma-separated), as `w x y z` from `eval`.
fn rotations_at(file: &str, times: &str, name: &str) -> Vec<[f64; 4]> {
    stdout_of(&["eval", file, "--times", times, "--channel", name])
        .lines()
        .map(|l| {
            let n: Vec<f64> = l.split_whitespace().skip(1).map(|x| x.parse().unwrap()).collect();
            [n[0], n[1], n[2], n[3]]
        })
        .collect()
}

#[test]
fn fit_keeps_or_fits_the_rotation_tracks_a_clip_has_of_its_own() {
    // A clip with a track of its own (as a glTF has): a turn about z by sin(pi t) radians,
    // keyed every 0.05 s. Fitting it to .anim dropped the track without a word.
    let dir = tempfile::tempdir().unwrap();
    let path = |name: &str| dir.path().join(name).display().to_string();
    let turn = |t: f64| {
        let (s, c) = ((std::f64::consts::PI * t).sin() / 2.0).sin_cos();
        [c, 0.0, 0.0, s]
    };
    let times: Vec<f64> = (0..=40).map(|i| i as f64 * 0.05).collect();
    let keys: String = times
        .iter()
        .map(|&t| {
            let q = turn(t);
            format!("      {t} {} {} {} {}\n", q[0], q[1], q[2], q[3])
        })
        .collect();
    let source = format!(
        "animation {{\n  version 2\n  range 0 2\n  numchannels 0\n  rotation spin.rotation {{\n    interpolation linear\n    extrapolate constant constant\n    keys 41 {{\n{keys}    }}\n  }}\n}}\n"
    );
    std::fs::write(path("spin.anim"), source).unwrap();
    let at = times.iter().map(|t| t.to_string()).collect::<Vec<_>>().join(",");
    let quaternions = |file: &str| rotations_at(file, &at, "spin.rotation");
    let fit_tracks = |input: &str, output: &str| {
        stdout_of(&[
            "fit",
            &path(input),
            "-o",
            &path(output),
            "--tolerance",
            "0.01",
            "--rotations",
            "quaternion",
            "--rotation-tolerance",
            "0.5",
        ])
    };
    // Euler (the .anim default): the track is written as it is, and a note says so.
    let said = stdout_of(&[
        "fit",
        &path("spin.anim"),
        "-o",
        &path("kept.anim"),
        "--tolerance",
        "0.01",
    ]);
    assert!(said.contains("note: 1 rotation track written unchanged"), "{said}");
    assert_eq!(quaternions(&path("kept.anim")), quaternions(&path("spin.anim")));
    // Quaternion: the track itself is fitted, every key within 0.5 degrees (by hand).
    let said = fit_tracks("spin.anim", "fitted.anim");
    // Sampled at the fit's rate (60 fps: 120 samples before t = 2) and at its keys, which
    // all fall on samples (0.05 s is three frames) but the last: 121 rotations.
    assert!(said.contains("1 rotation track, 121 rotations ->"), "{said}");
    let kept: usize = stdout_of(&["info", &path("fitted.anim")])
        .lines()
        .find(|l| l.contains("spin.rotation"))
        .and_then(|l| l.split_whitespace().nth(3)?.parse().ok())
        .unwrap();
    assert!(kept < 41, "{kept} keys");
    for (q, &t) in quaternions(&path("fitted.anim")).into_iter().zip(&times) {
        let e = angle_degrees(q, turn(t));
        assert!(e <= 0.5 + 1e-9, "t={t}: {e} degrees");
    }
    // A cubic spline bends between its keys: the fit holds the angle there too (from the
    // two keys alone it was a constant, 53 degrees off at t = 0.5).
    std::fs::write(
        path("bump.anim"),
        "animation {\n  version 2\n  range 0 1\n  numchannels 0\n  rotation bump.rotation {\n    interpolation cubicspline\n    keys 2 {\n      0 1 0 0 0  0 0 0 0  0 0 0 2\n      1 1 0 0 0  0 0 0 -2  0 0 0 0\n    }\n  }\n}\n",
    )
    .unwrap();
    let grid: Vec<String> = (0..=40).map(|i| (i as f64 * 0.025).to_string()).collect();
    let along = |file: &str| rotations_at(file, &grid.join(","), "bump.rotation");
    fit_tracks("bump.anim", "bump_fit.anim");
    let source = along(&path("bump.anim"));
    assert!(
        angle_degrees(source[20], [1.0, 0.0, 0.0, 0.0]) > 45.0,
        "the bump: {:?}",
        source[20]
    );
    for ((a, b), t) in along(&path("bump_fit.anim")).into_iter().zip(&source).zip(&grid) {
        let e = angle_degrees(a, *b);
        assert!(e <= 0.5 + 1e-6, "t={t}: {e} degrees from the source's spline");
    }
    // Compression holds scalar channels: the track is refused, not dropped (compress wrote
    // an .acz without it), and nothing is written.
    let e = error_of(&[
        "compress",
        &path("spin.anim"),
        "-o",
        &path("s.acz"),
        "--tolerance",
        "0.1",
    ]);
    assert!(
        e.contains("compression holds scalar channels and this clip has 1 rotation track"),
        "{e}"
    );
    let e = error_of(&["convert", &path("spin.anim"), &path("s.acz")]);
    assert!(e.contains("s.acz: compression holds scalar channels"), "{e}");
    assert!(!dir.path().join("s.acz").exists());
}

#[test]
fn eval_prints_rotation_tracks_as_quaternions_or_euler_angles() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("turn.anim");
    // A quarter turn about z over one second; cycled after.
    std::fs::write(
        &file,
        "animation { version 2 range 0 1 numrotations 1 rotation r { extrapolate constant cycle keys 2 { 0 1 0 0 0 1 0.7071067811865476 0 0 0.7071067811865476 } } }",
    )
    .unwrap();
    let f = file.display().to_string();
    let row = |args: &[&str]| -> Vec<f64> {
        let mut all = vec!["eval", f.as_str()];
        all.extend_from_slice(args);
        stdout_of(&all).split_whitespace().map(|x| x.parse().unwrap()).collect()
    };
    let (s, c) = (22.5f64.to_radians().sin(), 22.5f64.to_radians().cos());
    let q = row(&["--times", "1.5"]);
    assert_eq!(q.len(), 5);
    for (got, want) in q[1..].iter().zip([c, 0.0, 0.0, s]) {
        assert!((got - want).abs() < 1e-15, "{q:?}");
    }
    // Intrinsic ZYX: (45, 0, 0); extrinsic xyz: (0, 0, 45); the rate: pi/2 rad/s about z.
    let e = row(&["--times", "0.5", "--euler", "ZYX"]);
    assert!(
        (e[1] - 45.0).abs() < 1e-12 && e[2].abs() < 1e-12 && e[3].abs() < 1e-12,
        "{e:?}"
    );
    let e = row(&["--times", "0.5", "--euler", "xyz"]);
    assert!((e[3] - 45.0).abs() < 1e-12 && e[1].abs() < 1e-12, "{e:?}");
    let w = row(&["--times", "0.5", "--derivative"]);
    assert!(
        (w[3] - std::f64::consts::FRAC_PI_2).abs() < 1e-12 && w[1].abs() < 1e-15,
        "{w:?}"
    );
    let json = stdout_of(&["eval", &f, "--times", "0", "--json"]);
    assert_eq!(
        json,
        "{\"query\":\"value\",\"channels\":[],\"channel_names\":[],\"rotation_tracks\":[\"r\"],\"rows\":[{\"time\":0,\"values\":[],\"rotations\":[[1,0,0,0]]}]}\n"
    );
    let e = error_of(&["eval", &f, "--times", "0", "--euler", "XXY"]);
    assert!(e.contains("--euler XXY: expected an Euler order"), "{e}");
    let e = error_of(&["eval", &f, "--times", "0", "--euler", "XYZ", "--derivative"]);
    assert!(e.contains("use one"), "{e}");
}

#[test]
fn plot_draws_a_rotation_track_as_a_quaternion_or_unrolled_euler_angles() {
    let dir = tempfile::tempdir().unwrap();
    let png = |name: &str| dir.path().join(name).display().to_string();
    let turn = testdata("tiny_turn.anim");
    for (name, extra) in [("q.png", vec![]), ("e.png", vec!["--euler", "ZXY"])] {
        let mut args = vec!["plot", &turn, "--channel", "knee.rotation", "-o"];
        let out = png(name);
        args.push(&out);
        args.extend(extra);
        assert_eq!(stdout_of(&args), format!("wrote {out}\n"));
        assert_eq!(&std::fs::read(&out).unwrap()[..4], b"\x89PNG");
    }
    let e = error_of(&[
        "plot",
        &turn,
        "--channel",
        "hips.Xposition",
        "--euler",
        "XYZ",
        "-o",
        &png("x.png"),
    ]);
    assert!(
        e.contains("--euler draws a rotation track as angles; 'hips.Xposition' is not one"),
        "{e}"
    );
    let e = error_of(&[
        "plot",
        &turn,
        "--channel",
        "knee.rotation",
        "--euler",
        "XXY",
        "-o",
        &png("x.png"),
    ]);
    assert!(e.contains("--euler XXY: expected an Euler order"), "{e}");
    let e = error_of(&[
        "plot",
        &turn,
        "--channel",
        "knee.rotation",
        "--samples",
        &turn,
        "-o",
        &png("x.png"),
    ]);
    assert!(
        e.contains("--samples draws a scalar channel's samples; 'knee.rotation' is a rotation track"),
        "{e}"
    );
}
