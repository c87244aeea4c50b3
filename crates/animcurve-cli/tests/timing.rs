//! Time control from the command line on `testdata/line_and_step.anim` (channel 0 the
//! line 1 + 2 (t - 1) between t = 1 and 3, bounce after): exact NTSC frame times,
//! retiming by a warp channel (values and the chain rule), shutter sub-frames, and
//! `bake --rate ntsc`; every expected number worked by hand.

mod common;
use common::{error_of, stdout_of, testdata};

fn rows(text: &str) -> Vec<Vec<f64>> {
    text.lines()
        .map(|l| l.split_whitespace().map(|v| v.parse().unwrap()).collect())
        .collect()
}

#[test]
fn frames_at_ntsc_are_the_exact_rational_times() {
    let file = testdata("line_and_step.anim");
    let out = rows(&stdout_of(&[
        "eval",
        &file,
        "--frames",
        "29..31",
        "--fps",
        "30000/1001",
        "--channel",
        "0",
    ]));
    let start = 0.0; // the file's range starts at 0
    for (row, f) in out.iter().zip(29..=31) {
        let t = start + (f as f64 * 1001.0) / 30000.0;
        assert_eq!(row[0], t, "frame {f}");
        // Channel 0 before t = 1 is the cycle_offset copy of the line: at t, 1 + 2 (t - 1) - ... ;
        // the plain --times evaluation at the same time is the reference for the value.
        let plain = rows(&stdout_of(&[
            "eval",
            &file,
            "--times",
            &t.to_string(),
            "--channel",
            "0",
        ]));
        assert_eq!(row[1], plain[0][1]);
    }
    // The words and a plain number.
    assert_eq!(
        stdout_of(&["eval", &file, "--frames", "1..1", "--fps", "ntsc", "--channel", "0"])
            .split(' ')
            .next(),
        Some("0.03336666666666667")
    );
    assert_eq!(
        stdout_of(&["eval", &file, "--frames", "3..3", "--fps", "24", "--channel", "0"])
            .split(' ')
            .next(),
        Some("0.125")
    );
}

#[test]
fn a_warp_retimes_values_and_scales_rates() {
    let dir = std::env::temp_dir().join(format!("animcurve-warp-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let warp = dir.join("warp.anim");
    // Clip time = t / 2 + 1 (a straight line: slope 1/2).
    std::fs::write(
        &warp,
        "animation {\n  channel {\n    keys 2 {\n      0 1 linear linear\n      4 3 linear linear\n    }\n  }\n}\n",
    )
    .unwrap();
    let file = testdata("line_and_step.anim");
    let w = warp.to_str().unwrap();
    let out = rows(&stdout_of(&[
        "eval",
        &file,
        "--times",
        "0,1,2",
        "--retime",
        w,
        "--channel",
        "0",
    ]));
    // At t: clip time 1 + t/2, channel 0 = 1 + 2 (t/2) = 1 + t; the printed time is t.
    assert_eq!(out, vec![vec![0.0, 1.0], vec![1.0, 2.0], vec![2.0, 3.0]]);
    // The rate: the line's slope 2 times the warp's 1/2.
    let rate = rows(&stdout_of(&[
        "eval",
        &file,
        "--times",
        "1",
        "--retime",
        &format!("{w}:0"),
        "--channel",
        "0",
        "--derivative",
    ]));
    assert_eq!(rate, vec![vec![1.0, 1.0]]);
    assert!(error_of(&["eval", &file, "--times", "1", "--retime", &format!("{w}:9")]).contains("has no channel 9"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn shutter_samples_spread_over_the_open_interval() {
    let file = testdata("line_and_step.anim");
    let out = rows(&stdout_of(&[
        "eval",
        &file,
        "--times",
        "2",
        "--fps",
        "24",
        "--shutter",
        "-0.25,0.25",
        "--subframes",
        "4",
        "--channel",
        "0",
    ]));
    // Centres of four slices of [2 - 0.25/24, 2 + 0.25/24].
    for (i, row) in out.iter().enumerate() {
        let t = 2.0 - 0.25 / 24.0 + (0.5 / 24.0) * (i as f64 + 0.5) / 4.0;
        assert!((row[0] - t).abs() < 1e-15, "{row:?} vs {t}");
        assert!((row[1] - (1.0 + 2.0 * (row[0] - 1.0))).abs() < 1e-12);
    }
    assert_eq!(out.len(), 4);
    assert!(error_of(&["eval", &file, "--times", "2", "--shutter", "-0.25,0.25"])
        .contains("--shutter is in frames: give their rate with --fps"));
    assert!(error_of(&["eval", &file, "--times", "2", "--subframes", "3"]).contains("give it with --shutter"));
    let huge = error_of(&[
        "eval",
        &file,
        "--frames",
        "-9223372036854775808..9223372036854775807",
        "--fps",
        "24",
    ]);
    assert!(huge.contains("at most 10000000 rows"), "{huge}");
}

#[test]
fn bake_at_ntsc_writes_exact_frame_times() {
    let dir = std::env::temp_dir().join(format!("animcurve-ntsc-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("ntsc.csv");
    let said = stdout_of(&[
        "bake",
        &testdata("line_and_step.anim"),
        "--rate",
        "ntsc",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(said.contains("at 30000/1001 fps"), "{said}");
    let text = std::fs::read_to_string(&out).unwrap();
    for (f, line) in text.lines().skip(1).enumerate() {
        let t: f64 = line.split(',').next().unwrap().parse().unwrap();
        assert_eq!(t, (f as f64 * 1001.0) / 30000.0, "frame {f}");
    }
    std::fs::remove_dir_all(&dir).ok();
}
