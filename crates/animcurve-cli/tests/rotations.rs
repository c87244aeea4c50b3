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
