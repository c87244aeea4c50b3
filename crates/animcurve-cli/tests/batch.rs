//! `animcurve batch` on the project's fixtures: folders, list files and a mirrored tree,
//! every job (fit, compress, convert) giving the single command's bytes, and its refusals.

mod common;
use common::{error_of, run, testdata};

use std::path::Path;

fn library(dir: &Path) {
    std::fs::create_dir_all(dir.join("walks/deep")).unwrap();
    std::fs::copy(testdata("walker.anim"), dir.join("walks/walker.anim")).unwrap();
    std::fs::copy(testdata("tiny.bvh"), dir.join("walks/deep/tiny.bvh")).unwrap();
    std::fs::copy(testdata("two_animations.gltf"), dir.join("walks/moves.gltf")).unwrap();
    std::fs::write(dir.join("walks/notes.md"), "not a clip").unwrap();
}

#[test]
fn every_job_writes_what_the_single_command_writes_in_a_mirrored_tree() {
    let tmp = tempfile::tempdir().unwrap();
    let lib = tmp.path().join("lib");
    library(&lib);
    let s = |p: &Path| p.to_str().unwrap().to_string();
    for (job, ext, extra) in [
        ("fit", "anim", vec!["--tolerance", "0.01"]),
        ("compress", "acz", vec!["--tolerance", "0.01"]),
        ("convert", "usda", vec!["--to", "usda"]),
    ] {
        let out = tmp.path().join(format!("out-{job}"));
        let mut args = vec!["batch", job];
        let (lib_s, out_s) = (s(&lib), s(&out));
        args.extend([lib_s.as_str(), "-o", out_s.as_str()]);
        args.extend(extra.iter().copied());
        let done = run(&args);
        assert!(
            done.status.success(),
            "{job}: {}",
            String::from_utf8_lossy(&done.stderr)
        );
        // (Every job reads glTF files in folders too.)
        for (rel, from) in [
            ("walks/walker", "anim"),
            ("walks/deep/tiny", "bvh"),
            ("walks/moves", "gltf"),
        ] {
            let input = lib.join(rel).with_extension(from);
            let single = tmp.path().join(format!("single.{ext}"));
            let mut one = vec![job.to_string(), s(&input), "-o".into(), s(&single)];
            if job == "convert" {
                one = vec![job.to_string(), s(&input), s(&single)];
            } else {
                one.extend(extra.iter().map(|x| x.to_string()));
            }
            let one: Vec<&str> = one.iter().map(String::as_str).collect();
            assert!(run(&one).status.success(), "{one:?}");
            let batched = out.join(rel).with_extension(ext);
            assert_eq!(
                std::fs::read(&batched).unwrap(),
                std::fs::read(&single).unwrap(),
                "{job} {rel}"
            );
        }
        let csv = std::fs::read_to_string(out.join("batch-report.csv")).unwrap();
        assert_eq!(csv.lines().count(), 4, "{csv}");
    }
}

#[test]
fn list_files_bad_words_and_clashes_are_refused_or_reported() {
    let tmp = tempfile::tempdir().unwrap();
    let lib = tmp.path().join("lib");
    library(&lib);
    std::fs::write(
        lib.join("clips.txt"),
        "# two clips\nwalks/walker.anim\n\nwalks/deep/tiny.bvh\nwalks/missing.bvh\n",
    )
    .unwrap();
    let out = tmp.path().join("out");
    let (list, out_s) = (lib.join("clips.txt"), out.to_str().unwrap().to_string());
    let done = run(&[
        "batch",
        "fit",
        list.to_str().unwrap(),
        "-o",
        &out_s,
        "--tolerance",
        "0.01",
    ]);
    // The missing clip is reported and counted: exit status 1.
    assert_eq!(done.status.code(), Some(1));
    let stdout = String::from_utf8(done.stdout).unwrap();
    assert!(
        stdout.contains("failed: ") && stdout.contains("missing.bvh"),
        "{stdout}"
    );
    assert!(out.join("walks/walker.anim").is_file() && out.join("walks/deep/tiny.anim").is_file());
    let lib_s = lib.to_str().unwrap();
    assert!(
        error_of(&["batch", "convert", lib_s, "-o", &out_s, "--to", "xyz"]).contains("--to: expected one of anim, glb")
    );
    assert!(
        error_of(&["batch", "fit", "no/such/dir", "-o", &out_s, "--tolerance", "1"]).contains("no such file or folder")
    );
    // Two inputs that would write one output.
    let other = tmp.path().join("other/walks");
    std::fs::create_dir_all(&other).unwrap();
    std::fs::copy(testdata("walker.anim"), other.join("walker.anim")).unwrap();
    let clash = error_of(&[
        "batch",
        "fit",
        lib_s,
        tmp.path().join("other").to_str().unwrap(),
        "-o",
        &out_s,
        "--tolerance",
        "1",
    ]);
    assert!(clash.contains("would both write"), "{clash}");
    // An output folder inside the input folder: a second run does not take its outputs
    // for inputs.
    let inner = lib.join("fitted");
    for _ in 0..2 {
        let done = run(&[
            "batch",
            "fit",
            lib_s,
            "-o",
            inner.to_str().unwrap(),
            "--tolerance",
            "0.01",
        ]);
        assert!(done.status.success(), "{}", String::from_utf8_lossy(&done.stderr));
    }
    let csv = std::fs::read_to_string(inner.join("batch-report.csv")).unwrap();
    assert_eq!(csv.lines().count(), 4, "only the three clips: {csv}");
}
