//! `fit` and `compress` with `--world-tolerance`: the report names the worst joint and
//! frame, the files play within it, and bad arguments are refused before any work.

mod common;
use common::{error_of, stdout_of, testdata};

#[test]
fn compress_and_fit_under_a_world_tolerance_report_the_worst_joint() {
    let dir = tempfile::tempdir().unwrap();
    for (command, out) in [("compress", "w.acz"), ("fit", "w.anim")] {
        let out = dir.path().join(out).display().to_string();
        let said = stdout_of(&[command, &testdata("tiny.bvh"), "--world-tolerance", "0.05", "-o", &out]);
        let line = said
            .lines()
            .find(|l| l.starts_with("world tolerance 0.05 (shell 3): worst "))
            .unwrap_or_else(|| panic!("{said}"));
        let error: f64 = line
            .split(", ")
            .nth(1)
            .and_then(|s| s.split_whitespace().next())
            .unwrap()
            .parse()
            .unwrap();
        assert!(error <= 0.05, "{line}");
        // The knee's end site is 4 units below it: posed from the output, within reach of
        // the source at a frame (the end site is not in the metric, its joint is).
        let at = |clip: &str| -> Vec<f64> {
            stdout_of(&["pose", &testdata("tiny.bvh"), clip, "--time", "0.0666666"])
                .split_whitespace()
                .filter_map(|x| x.parse().ok())
                .collect()
        };
        for (a, b) in at(&out).iter().zip(at(&testdata("tiny.bvh"))) {
            assert!((a - b).abs() <= 0.05, "{command}: {a} vs {b}");
        }
    }
    let out = dir.path().join("x.acz").display().to_string();
    let e = error_of(&[
        "compress",
        &testdata("demo.anim"),
        "--world-tolerance",
        "0.1",
        "-o",
        &out,
    ]);
    assert!(e.contains("--world-tolerance:") && e.contains("not BVH"), "{e}");
    let e = error_of(&["compress", &testdata("tiny.bvh"), "--world-tolerance", "-1", "-o", &out]);
    assert!(
        e.contains("--world-tolerance: expected a distance > 0, found -1"),
        "{e}"
    );
    let e = error_of(&[
        "compress",
        &testdata("tiny.bvh"),
        "--world-tolerance",
        "0.1",
        "--shell",
        "0",
        "-o",
        &out,
    ]);
    assert!(e.contains("--shell: expected a distance > 0, found 0"), "{e}");
    let e = error_of(&[
        "compress",
        &testdata("tiny.bvh"),
        "--world-tolerance",
        "0.1",
        "--tolerance",
        "1",
        "-o",
        &out,
    ]);
    assert!(e.contains("cannot be used with"), "{e}");
    let e = error_of(&["compress", &testdata("tiny.bvh"), "-o", &out]);
    assert!(e.contains("--tolerance"), "{e}");
    let e = error_of(&[
        "fit",
        &testdata("tiny.bvh"),
        "--world-tolerance",
        "0.1",
        "--rotations",
        "quaternion",
        "-o",
        &dir.path().join("q.anim").display().to_string(),
    ]);
    assert!(e.contains("use it with --rotations euler"), "{e}");
    assert!(!std::path::Path::new(&out).exists());
}

#[test]
fn compress_with_rotation_vectors_holds_the_angle_and_poses_the_bvh() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("v.acz").display().to_string();
    stdout_of(&[
        "compress",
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
    let info = stdout_of(&["info", &out]);
    assert!(
        info.contains("knee.rotvec.x") && info.contains("hips.rotvec.z"),
        "{info}"
    );
    // Posed on the BVH it came from: the knee's end site within 0.5 degrees of turn at
    // both joints (4.5 + 4 units below the hips: at most (8.5 + 4) * 0.5 degrees away).
    let numbers = |s: String| -> Vec<f64> { s.split_whitespace().filter_map(|x| x.parse().ok()).collect() };
    for t in ["0", "0.0666666", "0.1666665"] {
        let a = numbers(stdout_of(&["pose", &testdata("tiny.bvh"), &out, "--time", t]));
        let b = numbers(stdout_of(&[
            "pose",
            &testdata("tiny.bvh"),
            &testdata("tiny.bvh"),
            "--time",
            t,
        ]));
        assert_eq!(a.len(), b.len());
        let reach = 12.5 * 0.5f64.to_radians() + 0.002;
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() <= reach, "t={t}: {x} vs {y}");
        }
    }
    let said = stdout_of(&[
        "compress",
        &testdata("tiny.bvh"),
        "--world-tolerance",
        "0.05",
        "--rotations",
        "quaternion",
        "-o",
        &out,
    ]);
    assert!(said.contains("world tolerance 0.05 (shell 3): worst "), "{said}");
}
