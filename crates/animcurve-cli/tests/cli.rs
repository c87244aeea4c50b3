//! The `animcurve` binary: outputs worked by hand on `testdata/line_and_step.anim`
//! (channel 0: the line 1 + 2 (t - 1) between t = 1 and 3, cycle_offset before, bounce
//! after; channel 1: 0 held by a step until a jump 2 -> 4 at t = 1), and its errors.

mod common;
use common::{error_of, stdout_of, testdata};

/// `animcurve eval FILE --times T`: every channel's value at the one time.
fn values_at(file: &str, t: &str) -> Vec<f64> {
    stdout_of(&["eval", file, "--times", t])
        .split_whitespace()
        .skip(1)
        .map(|v| v.parse().unwrap())
        .collect()
}

#[test]
fn eval_prints_one_line_per_time_with_every_channel() {
    let file = testdata("line_and_step.anim");
    let got = stdout_of(&["eval", &file, "--times", "0,0.5,1,2,4"]);
    assert_eq!(got, "0 -1 0\n0.5 0 0\n1 1 4\n2 3 4\n4 3 4\n");
}

#[test]
fn eval_left_derivative_channel_selection_and_negative_times() {
    let file = testdata("line_and_step.anim");
    assert_eq!(stdout_of(&["eval", &file, "--times", "1", "--left"]), "1 1 0\n");
    assert_eq!(
        stdout_of(&["eval", &file, "--times", "4,-3", "--derivative"]),
        "4 -2 0\n-3 2 0\n"
    );
    assert_eq!(
        stdout_of(&["eval", &file, "--times", "-3", "--channel", "1", "--channel", "0"]),
        "-3 0 -7\n"
    );
    assert_eq!(
        stdout_of(&["eval", &file, "--times", "nan,inf", "--channel", "1"]),
        "NaN NaN\nInfinity 4\n"
    );
}

#[test]
fn eval_reads_times_from_a_file_and_writes_json() {
    let dir = tempfile::tempdir().unwrap();
    let times = dir.path().join("times.txt");
    std::fs::write(&times, "# sampled\n0.5\n\n2\n").unwrap();
    let file = testdata("line_and_step.anim");
    let t = times.display().to_string();
    assert_eq!(stdout_of(&["eval", &file, "--times-file", &t]), "0.5 0 0\n2 3 4\n");
    let json = stdout_of(&["eval", &file, "--times", "2,inf", "--json"]);
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["query"], "value");
    let values: Vec<f64> = v["rows"][0]["values"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(values, [3.0, 4.0]);
    assert_eq!(v["rows"][1]["time"], serde_json::Value::Null);
}

#[test]
fn info_lists_channels_keys_rules_and_extrapolation() {
    let got = stdout_of(&["info", &testdata("line_and_step.anim")]);
    assert!(got.contains("channels: 2"), "{got}");
    let row0 = got.lines().find(|l| l.starts_with("0 ")).unwrap();
    let words: Vec<&str> = row0.split_whitespace().collect();
    assert_eq!(
        words,
        [
            "0",
            "0",
            "keyframe",
            "2",
            "cycle_offset",
            "bounce",
            "1",
            "..",
            "3",
            "linear"
        ]
    );
    let row1 = got.lines().find(|l| l.starts_with("1 ")).unwrap();
    assert!(row1.ends_with("flat,step"), "{row1}");
}

/// `info --json`: the file's own words and numbers (read off the fixtures by hand).
#[test]
fn info_as_json_for_scripts() {
    let file = testdata("line_and_step.anim");
    let v: serde_json::Value = serde_json::from_str(&stdout_of(&["info", &file, "--json"])).unwrap();
    assert_eq!(v["file"], file.as_str());
    assert_eq!(v["range"], serde_json::json!([0.0, 4.0]));
    assert_eq!(
        v["channels"][0],
        serde_json::json!({
            "index": 0, "name": "0", "kind": "keyframe", "keys": 2, "before": "cycle_offset",
            "after": "bounce", "key_range": [1.0, 3.0], "rules": "linear",
        })
    );
    assert_eq!(v["channels"][1]["rules"], "flat,step");
    assert_eq!(v["channels"][1]["key_range"], serde_json::json!([0.0, 1.0]));
    assert_eq!(v["rotation_tracks"], serde_json::json!([]));
    assert_eq!(v["playback"], serde_json::Value::Null);
    // A glTF's animations, and one picked by name: its rotation track (node 1, "tip",
    // CUBICSPLINE).
    let gltf = testdata("two_animations.gltf");
    let v: serde_json::Value = serde_json::from_str(&stdout_of(&["info", &gltf, "--json"])).unwrap();
    let names: Vec<&str> = v["animations"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["move", "turn"]);
    assert_eq!(v["animations"][1]["rotation_tracks"], 1);
    assert_eq!(v["channels"].as_array().unwrap().len(), 3);
    let turn: serde_json::Value =
        serde_json::from_str(&stdout_of(&["info", &format!("{gltf}#turn"), "--json"])).unwrap();
    assert_eq!(turn["channels"], serde_json::json!([]));
    assert_eq!(turn["rotation_tracks"][0]["name"], "tip.rotation");
    assert_eq!(turn["rotation_tracks"][0]["interpolation"], "cubicspline");
    assert_eq!(turn["rotation_tracks"][0]["keys"], 2);
    assert_eq!(turn["rotation_tracks"][0]["key_range"], serde_json::json!([0.0, 0.5]));
}

/// A reader that stops early (`| head`) ends the command quietly: no "internal error".
#[cfg(unix)]
#[test]
fn a_closed_pipe_ends_the_command_quietly() {
    use std::io::Read as _;
    use std::os::unix::process::ExitStatusExt as _;
    let dir = tempfile::tempdir().unwrap();
    let times = dir.path().join("times.txt");
    // Some megabytes of output: far more than a pipe holds.
    std::fs::write(
        &times,
        (0..50_000)
            .map(|i| format!("{}\n", i as f64 / 1000.0))
            .collect::<String>(),
    )
    .unwrap();
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_animcurve"))
        .args([
            "eval",
            &testdata("walker.anim"),
            "--times-file",
            &times.display().to_string(),
        ])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut head = [0u8; 100];
    child.stdout.take().unwrap().read_exact(&mut head).unwrap();
    // (The read end is dropped here.)
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.is_empty(), "{err}");
    // SIGPIPE's number (Linux, macOS and the BSDs).
    assert_eq!(out.status.signal(), Some(13), "{:?}", out.status);
}

#[test]
fn errors_are_one_clear_line_and_a_failure_code() {
    let file = testdata("line_and_step.anim");
    let bad = testdata("bad_rule.anim");
    let walker_skel = testdata("walker.skel");
    let table: Vec<(Vec<&str>, String)> = vec![
        (vec!["eval", &bad, "--times", "0"], format!("animcurve: {bad}:7:11: expected a tangent rule (flat, linear, smooth, step, clamped, mean, auto_ease, continuous, plateau, blender_auto, blender_auto_clamped, or a number), found 'smoth'\n")),
        (vec!["eval", "missing.anim", "--times", "0"], "animcurve: missing.anim: no such file\n".to_string()),
        (vec!["eval", &file, "--times", "0,zero"], "animcurve: --times item 2: expected a time in seconds, found 'zero'\n".to_string()),
        (vec!["eval", &file, "--times", "0", "--channel", "2"], format!("animcurve: --channel 2: {file} has 2 channels (0 to 1)\n")),
        (vec!["eval", &file], "animcurve: no times given: use --times 0,0.5,1 or --times-file FILE\n".to_string()),
        (vec!["info", "clip.xyz"], "animcurve: clip.xyz: no such file\n".to_string()),
        (vec!["info", &walker_skel], format!("animcurve: {walker_skel}: this is a skeleton (.skel), not an animation; give it where a skeleton is asked for\n")),
    ];
    for (args, want) in table {
        assert_eq!(error_of(&args), want, "{args:?}");
    }
    // Argument errors come from clap: still a message and a failure code, never a panic.
    assert!(error_of(&["eval", &file, "--times", "0", "--channel", "x"]).contains("--channel x: "));
    assert!(error_of(&["eval", &file, "--times", "0", "--json", "--bogus"]).contains("unexpected argument '--bogus'"));
    assert!(error_of(&["frobnicate"]).contains("unrecognized subcommand"));
}

#[test]
fn demo_prints_a_table_and_writes_a_png() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().display().to_string();
    let got = stdout_of(&["demo", "--out", &out]);
    assert!(got.contains("height") && got.contains("squash"), "{got}");
    let png = dir.path().join("demo_curves.png");
    assert!(got.contains(&png.display().to_string()), "says where the PNG is");
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    assert!(bytes.len() > 20_000, "a real plot, not an empty image");
    let sheet = std::fs::read(dir.path().join("demo_walk_contact_sheet.png")).unwrap();
    assert_eq!(&sheet[..8], b"\x89PNG\r\n\x1a\n");
}

#[test]
fn pose_prints_world_positions_per_joint() {
    let skel = testdata("walker.skel");
    let anim = testdata("walker.anim");
    let text = stdout_of(&["pose", &skel, &anim, "--time", "0"]);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 16);
    // At t = 0 the pelvis sits at the root translation (0, 0.9, 0): channels 0-2.
    assert_eq!(lines[0], "pelvis 0 0.9 0");
    let json = stdout_of(&["pose", &skel, &anim, "--time", "0.5", "--json"]);
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v[0]["name"], "pelvis");
    let z = v[0]["position"][2].as_f64().unwrap();
    assert!((z - 0.65).abs() < 1e-12, "cycle_offset root z: 1.3 per second, got {z}");
    let short = testdata("line_and_step.anim");
    let err = error_of(&["pose", &skel, &short, "--time", "0"]);
    assert_eq!(
        err,
        format!("animcurve: {short}: the skeleton has 16 joints, so a pose needs 3 + 3 x 16 = 51 channels; found 2\n")
    );
    assert!(error_of(&["pose", &skel, &anim, "--time", "soon"])
        .contains("--time: expected a time in seconds, found 'soon'"));
}

#[test]
fn info_and_eval_read_bvh_with_channels_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("m.bvh");
    let text = "HIERARCHY\nROOT hip\n{\n OFFSET 0 0 0\n CHANNELS 2 Yposition Zrotation\n End Site\n {\n  OFFSET 0 1 0\n }\n}\nMOTION\nFrames: 3\nFrame Time: .5\n0 10\n1 20\n1 -40\n";
    std::fs::write(&file, text).unwrap();
    let f = file.display().to_string();
    let info = stdout_of(&["info", &f]);
    assert!(
        info.contains("hip.Zrotation") && info.contains("raw") && info.contains("a sample every 0.5 s"),
        "{info}"
    );
    // Frames at 0, 0.5, 1; linear between; constant outside.
    assert_eq!(
        stdout_of(&[
            "eval",
            &f,
            "--times",
            "0.25,0.75,5",
            "--channel",
            "hip.Zrotation",
            "--channel",
            "0"
        ]),
        "0.25 15 0.5\n0.75 -10 1\n5 -40 1\n"
    );
    let err = error_of(&["eval", &f, "--times", "0", "--channel", "hip.Xrotation"]);
    assert_eq!(err, format!("animcurve: --channel hip.Xrotation: {f} has no channel of that name (names look like 'hip.Yposition'; an index works too)\n"));
    std::fs::write(&file, text.replace("1 20", "1")).unwrap();
    let err = error_of(&["info", &f]);
    assert!(err.contains(":15:1: expected 2 numbers in frame 1 (one per channel), found 1 numbers: the line ends before hip.Zrotation"), "{err}");
}

#[test]
fn fit_compress_bake_and_plot_a_small_bvh() {
    let dir = tempfile::tempdir().unwrap();
    let p = |name: &str| dir.path().join(name).display().to_string();
    // 2 channels, 121 frames at 60 fps: a smooth rotation and a position with a step.
    let mut text = String::from("HIERARCHY\nROOT hip\n{\n OFFSET 0 0 0\n CHANNELS 2 Xposition Zrotation\n End Site\n {\n  OFFSET 0 1 0\n }\n}\nMOTION\nFrames: 121\nFrame Time: 0.0166667\n");
    for f in 0..121 {
        let t = f as f64 / 60.0;
        text.push_str(&format!(
            "{} {}\n",
            if f < 60 { 0.0 } else { 5.0 },
            40.0 * (2.0 * t).sin()
        ));
    }
    std::fs::write(p("in.bvh"), &text).unwrap();
    let out = stdout_of(&[
        "fit",
        &p("in.bvh"),
        "-o",
        &p("fit.anim"),
        "--tolerance",
        "0.001",
        "--rotation-tolerance",
        "0.01",
    ]);
    assert!(
        out.contains("2 channels, 242 samples") && out.contains("1 jump kept"),
        "{out}"
    );
    // The fit, evaluated at a frame, is within the tolerance of the source.
    let frame = 33;
    let t = format!("{}", frame as f64 * 0.0166667);
    let fitted = values_at(&p("fit.anim"), &t);
    let source = values_at(&p("in.bvh"), &t);
    assert!(
        (fitted[1] - source[1]).abs() <= 0.01 && (fitted[0] - source[0]).abs() <= 0.001,
        "{fitted:?} vs {source:?}"
    );
    let out = stdout_of(&[
        "compress",
        &p("in.bvh"),
        "-o",
        &p("c.acz"),
        "--tolerance",
        "0.01",
        "--verbose",
    ]);
    assert!(out.contains("hip.Zrotation") && out.contains("wrote"), "{out}");
    let packed = values_at(&p("c.acz"), &t);
    assert!((packed[1] - source[1]).abs() <= 0.01, "{packed:?}");
    // info says what a player keeps in memory, and it is less than the f32 samples.
    let info = stdout_of(&["info", &p("c.acz")]);
    let line = info
        .lines()
        .find(|l| l.starts_with("for playback: "))
        .unwrap_or_else(|| panic!("{info}"));
    let bytes: usize = line["for playback: ".len()..]
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(bytes > 0 && line.contains("2 compressed channels"), "{line}");
    // Chosen for playback: no resampled method, and still within the tolerance.
    stdout_of(&[
        "compress",
        &p("in.bvh"),
        "-o",
        &p("play.acz"),
        "--tolerance",
        "0.01",
        "--for-playback",
    ]);
    let info = stdout_of(&["info", &p("play.acz")]);
    assert!(!info.contains("resampled"), "{info}");
    let played = values_at(&p("play.acz"), &t);
    assert!((played[1] - source[1]).abs() <= 0.01, "{played:?}");
    let out = stdout_of(&["bake", &p("fit.anim"), "--rate", "30", "-o", &p("b.csv")]);
    // The range ends at 120 x 0.0166667 = 2.000004 s: 62 frames reach it at 30 fps.
    assert!(out.contains("62 frames x 2 channels"), "{out}");
    let csv = std::fs::read_to_string(p("b.csv")).unwrap();
    assert_eq!(csv.lines().next(), Some("time,0,1"));
    assert_eq!(csv.lines().count(), 63);
    let out = stdout_of(&[
        "bake",
        &p("fit.anim"),
        "--rate",
        "60",
        "-o",
        &p("b.bvh"),
        "--like",
        &p("in.bvh"),
    ]);
    assert!(out.contains("121 frames"), "{out}");
    assert!(error_of(&["bake", &p("fit.anim"), "--rate", "60", "-o", &p("b.bvh")]).contains("needs --like"));
    stdout_of(&[
        "plot",
        &p("fit.anim"),
        "--channel",
        "1",
        "--samples",
        &p("in.bvh"),
        "-o",
        &p("plot.png"),
    ]);
    assert_eq!(&std::fs::read(p("plot.png")).unwrap()[..4], b"\x89PNG");
    assert!(
        error_of(&["fit", &p("in.bvh"), "-o", &p("x.anim"), "--tolerance", "-1"])
            .contains("--tolerance: expected a finite tolerance >= 0, found -1")
    );
}
