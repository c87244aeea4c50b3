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
