//! The `.skel` format: the course's real skeletons, defaults, and errors.

use animcurve_io::{shared_data, skel};

#[test]
fn every_course_skeleton_loads() {
    let files = shared_data::files("cse169", "skel");
    if files.is_empty() {
        println!("SKIP: no .skel files in the shared data");
        return;
    }
    let mut joints = Vec::new();
    for f in &files {
        let s = skel::load(f).unwrap_or_else(|e| panic!("{e}"));
        joints.push((f.file_name().unwrap().to_string_lossy().to_string(), s.joints().len()));
    }
    // dragon.skel has 81 joints (its SOURCES.md says so) and CR CR LF line ends.
    assert!(joints.contains(&("dragon.skel".to_string(), 81)), "{joints:?}");
}

#[test]
fn wasp_walk_skeleton_matches_its_animation() {
    let Some(dir) = shared_data::dir() else { return };
    let s = skel::load(dir.join("cse169/wasp_walk/wasp.skel")).unwrap();
    assert_eq!(
        s.dof_count(),
        72,
        "3 root translations + 3 rotations for each of 23 joints"
    );
    let names: Vec<&str> = s.joints().iter().map(|j| j.name.as_str()).collect();
    assert_eq!(&names[..3], ["root", "head", "abdomen"]);
    let hip = &s.joints()[names.iter().position(|n| *n == "hip_03_r").unwrap()];
    assert_eq!(hip.offset, [0.25, -0.35, 0.3]);
    assert_eq!(hip.pose, [-0.739916, 0.51485, 2.065436]);
}

#[test]
fn fields_in_any_order_with_defaults() {
    let s = skel::parse(
        "d.skel",
        "balljoint a {\r\n pose 1 2 3\r\n rotylimit -0.5 0.5 offset 1 0 0\r balljoint b { } }",
    )
    .unwrap();
    let (a, b) = (&s.joints()[0], &s.joints()[1]);
    assert_eq!(
        (a.pose, a.offset, a.limits[1]),
        ([1.0, 2.0, 3.0], [1.0, 0.0, 0.0], (-0.5, 0.5))
    );
    assert_eq!(
        (b.offset, b.boxmin, b.boxmax, b.limits[0]),
        ([0.0; 3], [-0.1; 3], [0.1; 3], (-100000.0, 100000.0))
    );
}

#[test]
fn bad_skeletons_say_where_and_what() {
    let table = [
        ("", "s.skel:1:1: expected 'balljoint', found the end of the file"),
        ("balljoint a { offset 1 2 }", "s.skel:1:26: expected the z of offset, found '}'"),
        ("balljoint a { rotxlimit 0 }", "s.skel:1:27: expected the maximum of rotxlimit, found '}'"),
        ("balljoint a {\n  balljoint } }", "s.skel:2:13: expected a joint name, found '}'"),
        ("balljoint a { }\nballjoint b { }", "s.skel:2:1: expected the end of the file, found 'balljoint'"),
        ("balljoint a { pose 0 0 x }", "s.skel:1:24: expected the z of pose, found 'x'"),
        ("balljoint { }", "s.skel:1:11: expected a joint name, found '{'"),
        ("balljoint a { offset 0 0 0", "s.skel:1:27: expected a joint field (offset, boxmin, boxmax, rotxlimit, rotylimit, rotzlimit, pose), 'balljoint' or '}', found the end of the file"),
    ];
    for (text, want) in table {
        assert_eq!(skel::parse("s.skel", text).unwrap_err().to_string(), want, "{text:?}");
    }
}
