//! The binary against hostile input: every case once aborted, hung, allocated without
//! bound, lost data or answered without saying where. Each must now end quickly with one
//! clear line (or the right output), never a panic.

mod common;
use common::{stdout_of, testdata};
use std::path::Path;

/// A failure with a one-line message (argument errors from clap are the only longer ones).
fn error_of(args: &[&str]) -> String {
    let err = common::error_of(args);
    assert_eq!(err.lines().count(), 1, "{err}");
    err
}

fn write(dir: &Path, name: &str, text: &[u8]) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

/// A chain of `depth` joints under a root, one frame of zeros.
fn deep_bvh(depth: usize) -> String {
    let mut s = String::from("HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n");
    for i in 0..depth {
        s.push_str(&format!("JOINT j{i}\n{{\nOFFSET 0 1 0\nCHANNELS 1 Zrotation\n"));
    }
    s.push_str(&"}\n".repeat(depth + 1));
    s.push_str("MOTION\nFrames: 1\nFrame Time: 0.1\n");
    s.push_str(&vec!["0"; 3 + depth].join(" "));
    s.push('\n');
    s
}

#[test]
fn a_twenty_thousand_joint_chain_reads_and_poses() {
    let dir = tempfile::tempdir().unwrap();
    let depth = 20_000;
    let bvh = write(dir.path(), "deep.bvh", deep_bvh(depth).as_bytes());
    let info = stdout_of(&["info", &bvh]);
    assert!(info.contains(&format!("channels: {}", depth + 3)), "{}", &info[..200]);
    // The same depth as a course skeleton: balljoints nested 20,000 deep.
    let mut skel = String::from("balljoint r {\n");
    for i in 0..depth {
        skel.push_str(&format!("balljoint j{i} {{ offset 0 1 0\n"));
    }
    skel.push_str(&"}".repeat(depth + 1));
    let skel = write(dir.path(), "deep.skel", skel.as_bytes());
    // 20,001 joints need 60,006 channels; the BVH has 20,003: a clear refusal, not an abort.
    let e = error_of(&["pose", &skel, &bvh, "--time", "0"]);
    assert!(
        e.contains("a pose needs 3 + 3 x 20001 = 60006 channels; found 20003"),
        "{e}"
    );
    // Written back as BVH (the hierarchy walk is no recursion either) and read again.
    let out = dir.path().join("back.bvh").display().to_string();
    stdout_of(&["bake", &bvh, "--rate", "10", "-o", &out, "--like", &bvh]);
    assert!(stdout_of(&["info", &out]).contains(&format!("channels: {}", depth + 3)));
}

#[test]
fn sizes_from_a_file_or_an_argument_are_checked_before_allocating() {
    let dir = tempfile::tempdir().unwrap();
    // A 73-byte .acz whose one constant channel claims 4 billion samples.
    let mut acz = b"ACZ1".to_vec();
    acz.extend(1u32.to_le_bytes());
    acz.extend(0f64.to_le_bytes());
    acz.extend(1f64.to_le_bytes());
    acz.extend(1u16.to_le_bytes());
    acz.push(b'x');
    acz.extend(0f64.to_le_bytes());
    acz.extend(0.1f64.to_le_bytes());
    acz.extend(4_000_000_000u32.to_le_bytes());
    acz.extend([0, 0, 0]);
    acz.extend(0u16.to_le_bytes());
    acz.push(0);
    acz.extend(1f64.to_le_bytes());
    acz.extend(0f64.to_le_bytes());
    acz.extend(0u32.to_le_bytes());
    let big = write(dir.path(), "big.acz", &acz);
    let e = error_of(&["info", &big]);
    assert!(
        e.contains("4000000000 samples claimed; the limit is 16777216 a channel"),
        "{e}"
    );

    let demo = testdata("demo.anim");
    let out = dir.path().join("f.anim").display().to_string();
    for rate in ["1e10", "1e300"] {
        let e = error_of(&["fit", &demo, "--tolerance", "0.01", "--rate", rate, "-o", &out]);
        assert!(e.contains("the limit is 16777216 a channel"), "{rate}: {e}");
    }
    assert!(!Path::new(&out).exists(), "nothing is written when a fit is refused");
    for rate in ["-1", "0", "nan", "inf", "1e-320"] {
        let e = error_of(&["fit", &demo, "--tolerance", "0.01", "--rate", rate, "-o", &out]);
        assert!(
            e.contains("--rate: expected frames per second, a finite number > 0"),
            "{rate}: {e}"
        );
    }
    // A clip whose range is 1e12 s.
    let long = write(
        dir.path(),
        "long.anim",
        b"animation { range 0 1e12 numchannels 1 channel { extrapolate constant constant keys 1 { 0 0 flat flat } } }",
    );
    let csv = dir.path().join("long.csv").display().to_string();
    let e = error_of(&["bake", &long, "--rate", "1", "-o", &csv]);
    assert!(e.contains("the limit is 67108864 values"), "{e}");
}

#[test]
fn files_are_known_by_content_and_writers_by_extension() {
    let dir = tempfile::tempdir().unwrap();
    let walker = testdata("walker.anim");
    let tmp = |n: &str| dir.path().join(n).display().to_string();
    let e = error_of(&["compress", &walker, "--tolerance", "0.01", "-o", &tmp("x.anim")]);
    assert!(
        e.ends_with("x.anim: compress writes .acz files; name the output with that extension (it has '.anim')\n"),
        "{e}"
    );
    let e = error_of(&["fit", &walker, "--tolerance", "0.01", "-o", &tmp("x.acz")]);
    assert!(
        e.ends_with("x.acz: fit writes .anim or .gltf/.glb files; name the output with one of those extensions (it has '.acz')\n"),
        "{e}"
    );
    let e = error_of(&["compress", &walker, "--tolerance", "0.01", "-o", &tmp("out.bin")]);
    assert!(e.contains("(it has '.bin')"), "{e}");
    let e = error_of(&["bake", &walker, "--rate", "10", "-o", &tmp("x.anim")]);
    assert!(e.contains("bake writes .csv or .bvh files"), "{e}");
    let e = error_of(&["plot", &walker, "--channel", "0", "-o", &tmp("x.jpg")]);
    assert!(e.contains("plot writes .png pictures"), "{e}");
    // A compressed clip under any name reads as what it is.
    stdout_of(&["compress", &walker, "--tolerance", "0.01", "-o", &tmp("c.acz")]);
    std::fs::copy(tmp("c.acz"), tmp("c.bin")).unwrap();
    std::fs::copy(&walker, tmp("walker.txt")).unwrap();
    assert_eq!(
        stdout_of(&["eval", &tmp("c.bin"), "--times", "0.25"]),
        stdout_of(&["eval", &tmp("c.acz"), "--times", "0.25"])
    );
    assert_eq!(
        stdout_of(&["eval", &tmp("walker.txt"), "--times", "0.25"]),
        stdout_of(&["eval", &walker, "--times", "0.25"])
    );
    let junk = write(dir.path(), "junk.anim", b"GIF89a....");
    let e = error_of(&["info", &junk]);
    assert!(e.contains("junk.anim: not a file animcurve reads (expected an .anim text starting with 'animation', a BVH text starting with 'HIERARCHY', an .acz starting with 'ACZ4', 'ACZ3', 'ACZ2' or 'ACZ1', a glTF (.glb starting with 'glTF', or .gltf JSON with an \"asset\"), a USD layer starting with '#usda', a .csv table whose header starts with 'time,'); it starts with 'GIF89a....'"), "{e}");
    let e = error_of(&["info", &write(dir.path(), "empty.anim", b"")]);
    assert!(e.ends_with("); it is empty\n"), "{e}");
    // A folder is named as one; a stream that never ends is read only so far.
    let e = error_of(&["info", &dir.path().display().to_string()]);
    assert!(
        e.ends_with(": a folder, not a file (`animcurve batch` reads folders)\n"),
        "{e}"
    );
    if std::path::Path::new("/dev/zero").exists() {
        let e = error_of(&["info", "/dev/zero"]);
        assert_eq!(
            e,
            "animcurve: /dev/zero: not a regular file, and more than 268435456 bytes long: not read further\n"
        );
    }
}

#[cfg(unix)]
#[test]
fn saving_onto_a_symlink_writes_its_target() {
    let dir = tempfile::tempdir().unwrap();
    let real = dir.path().join("real.anim");
    std::fs::write(&real, "old").unwrap();
    let link = dir.path().join("link.anim");
    std::os::unix::fs::symlink("real.anim", &link).unwrap();
    let walker = testdata("walker.anim");
    stdout_of(&["fit", &walker, "--tolerance", "0.01", "-o", &link.display().to_string()]);
    assert!(
        std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink(),
        "the link is kept"
    );
    assert!(
        std::fs::read_to_string(&real).unwrap().starts_with("animation {"),
        "the target is written"
    );
}

#[test]
fn plots_of_what_cannot_be_drawn_end_with_a_reason_and_keep_the_old_picture() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("p.png");
    std::fs::write(&png, b"an old picture").unwrap();
    let png_s = png.display().to_string();
    let huge = |a: &str, b: &str| {
        format!(
            "animation {{ range 0 1 numchannels 1 channel {{ extrapolate linear linear keys 2 {{ {a} linear linear {b} linear linear }} }} }}"
        )
    };
    for (name, text, why) in [
        (
            "values.anim",
            huge("0 -1.7e308", "1 1.7e308"),
            "no finite values to draw",
        ),
        (
            "times.anim",
            huge("-1.7e308 0", "1.7e308 1"),
            "times reach -1.7e+308, past the +-1e+150 a plot can draw",
        ),
    ] {
        let f = write(dir.path(), name, text.as_bytes());
        let e = error_of(&["plot", &f, "--channel", "0", "-o", &png_s]);
        assert!(e.contains(why) && e.contains("nothing was written"), "{name}: {e}");
        assert_eq!(std::fs::read(&png).unwrap(), b"an old picture");
    }
    // Large but drawable numbers and a flat line far from zero draw.
    for (name, a, b) in [("big.anim", "0 -1e149", "1 1e149"), ("flat.anim", "0 1e20", "1 1e20")] {
        let f = write(dir.path(), name, huge(a, b).as_bytes());
        stdout_of(&["plot", &f, "--channel", "0", "-o", &png_s]);
        assert_eq!(&std::fs::read(&png).unwrap()[..4], b"\x89PNG", "{name}");
    }
}

#[test]
fn errors_say_where_and_quote_short() {
    let dir = tempfile::tempdir().unwrap();
    let reversed = write(
        dir.path(),
        "rev.anim",
        b"animation {\n  range 2 1\n  numchannels 0\n}\n",
    );
    let e = error_of(&["info", &reversed]);
    assert!(
        e.ends_with("rev.anim:2:11: expected a range end at or after the start 2, found '1'\n"),
        "{e}"
    );
    // Two joints named alike: the file and the joints are named.
    let twins = write(
        dir.path(),
        "twins.bvh",
        b"HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\nJOINT a\n{\nOFFSET 0 1 0\nCHANNELS 1 Xrotation\n}\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n0 0\n",
    );
    let e = error_of(&["info", &twins]);
    assert!(e.contains("twins.bvh: joints 0, 1 are all named 'a'"), "{e}");
    // A frame time whose rate is not a number.
    let tiny = write(
        dir.path(),
        "tiny.bvh",
        b"HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 1\nFrame Time: 1e-320\n0\n",
    );
    let e = error_of(&["info", &tiny]);
    assert!(
        e.contains("tiny.bvh:9:13: expected a positive frame time in seconds"),
        "{e}"
    );
    // A 5 MB token is quoted by its start and its length.
    let mut text = b"animation { range 0 x".to_vec();
    text.extend(std::iter::repeat_n(b'9', 5_000_000));
    let long = write(dir.path(), "long.anim", &text);
    let e = error_of(&["info", &long]);
    assert!(
        e.len() < 300 && e.contains("(a token of 5000001 bytes)"),
        "{} bytes: {}",
        e.len(),
        &e[..200.min(e.len())]
    );
}

#[test]
fn a_baked_csv_quotes_names_with_commas() {
    let dir = tempfile::tempdir().unwrap();
    let bvh = write(
        dir.path(),
        "comma.bvh",
        b"HIERARCHY\nROOT a,b\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 2\nFrame Time: 0.5\n1\n3\n",
    );
    let csv = dir.path().join("out.csv");
    stdout_of(&["bake", &bvh, "--rate", "4", "-o", &csv.display().to_string()]);
    assert_eq!(
        std::fs::read_to_string(&csv).unwrap(),
        "time,\"a,b.Xrotation\"\n0,1\n0.25,2\n0.5,3\n"
    );
}
