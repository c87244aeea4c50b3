//! The `.anim` format: the course's real files, round trips, and every error path.

use animcurve::{Channel, Extrapolation, Key, TangentRule};
use animcurve_io::anim::{self, AnimFile};
use animcurve_io::shared_data;
use proptest::prelude::*;

#[test]
fn every_course_anim_file_loads() {
    let files = shared_data::files("cse169", "anim");
    if files.is_empty() {
        println!("SKIP: no .anim files in the shared data");
        return;
    }
    for f in &files {
        let a = anim::load(f).unwrap_or_else(|e| panic!("{e}"));
        assert!(!a.channels.is_empty(), "{}", f.display());
    }
    assert!(files.len() >= 3, "sample.anim and both wasp walks");
}

#[test]
fn wasp_walk_plays_as_the_course_intends() {
    let Some(dir) = shared_data::dir() else { return };
    for rel in ["cse169/wasp_walk/wasp_walk.anim", "cse169/variants/2018/wasp_walk.anim"] {
        let a = anim::load(dir.join(rel)).unwrap();
        assert_eq!(a.range, Some((0.0, 4.0)));
        assert_eq!(a.channels.len(), 72);
        // Channel 2, the root's forward motion: keys (0, 0.45), (2, -0.45), smooth, cycle_offset.
        // Two smooth keys make a straight line; each copy adds P1 - P0 = -0.9.
        let root_z = &a.channels[2];
        assert_eq!(root_z.before(), Extrapolation::CycleOffset);
        assert!((root_z.evaluate(1.0) - 0.0).abs() < 1e-15);
        assert!((root_z.evaluate(3.0) - -0.9).abs() < 1e-12);
        assert!((root_z.evaluate(-1.0) - 0.9).abs() < 1e-12);
        let cycling = a.channels.iter().filter(|c| c.after() == Extrapolation::Cycle).count();
        assert_eq!(cycling, 40);
    }
}

#[test]
fn sample_anim_exercises_every_word() {
    let Some(dir) = shared_data::dir() else { return };
    let a = anim::load(dir.join("cse169/sample.anim")).unwrap();
    let c0 = &a.channels[0];
    assert_eq!(
        (c0.before(), c0.after()),
        (Extrapolation::Constant, Extrapolation::Linear)
    );
    let k = c0.keys();
    assert_eq!(
        (k[3].rule_in, k[3].tangent_in, k[3].tangent_out),
        (TangentRule::Fixed, 13.7, -0.22)
    );
    // Linear after the last key along its fixed outgoing slope: 0.4 - 0.22 (t - 1.1).
    assert!((c0.evaluate(3.0) - (0.4 - 0.22 * 1.9)).abs() < 1e-15);
    assert_eq!(c0.evaluate(-5.0), 0.1);
    // Channel 1 cycles before (period 0.6) and climbs by P1 - P0 = 0.2 per copy after.
    let c1 = &a.channels[1];
    assert!((c1.evaluate(0.8) - (0.5 + 0.2)).abs() < 1e-12);
    assert!((c1.evaluate(-0.4) - 0.5).abs() < 1e-12);
    // Channel 2 bounces before: t = -1 mirrors to local 1, where the key is 0.
    let c2 = &a.channels[2];
    assert_eq!(c2.evaluate(-1.0), 0.0);
    assert_eq!(c2.evaluate(-0.5), 1.0);
    assert_eq!(c2.evaluate(9.0), 0.0);
}

#[test]
fn accepts_what_real_files_contain() {
    let variants = [
        "animation {\n range 0 1\n numchannels 1\n channel {\n extrapolate constant constant\n keys 1 {\n 0 1 smooth smooth\n }\n }\n}\n",
        "animation {\r\n\trange\t0\t1\r\n numchannels 1\r\n channel 0 {\r\n extrapolate constant constant\r\n keys 1 {\r\n\t0\t1\tsmooth\t\tsmooth\r\n }\r\n }\r\n}\r\n",
        "animation {\r range 0 1\r numchannels 1\r channel 0{\r extrapolate constant constant\r keys 1 {\r 0 1 smooth smooth\r }\r }\r}",
        "animation{range 0 1 numchannels 1 channel 0{extrapolate constant constant keys 1{0 1 smooth smooth}}}",
    ];
    for text in variants {
        let a = anim::parse("v.anim", text).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(a.channels[0].evaluate(0.0), 1.0);
    }
    let negative = anim::parse(
        "n.anim",
        "animation { numchannels 1 channel { keys 2 { -1.5 2 flat flat -0.5 3 clamped step } } }",
    )
    .unwrap();
    assert_eq!(negative.channels[0].key_range(), Some((-1.5, -0.5)));
    assert_eq!(negative.range, None);
}

#[test]
fn bad_input_says_where_and_what() {
    let table = [
        ("", "e.anim:1:1: expected 'animation', found the end of the file"),
        ("anim {", "e.anim:1:1: expected 'animation', found 'anim'"),
        ("animation {\n  numchannels 2\n  channel { keys 0 { } }\n}", "e.anim:4:1: expected channel 1 of 2 (numchannels 2), found '}'"),
        ("animation {\n numchannels 1\n channel { keys 0 { } }\n channel { keys 0 { } } }", "e.anim:4:2: expected '}' after 1 channel (numchannels 1), found 'channel'"),
        ("animation { channel { keys 2 {\n 0 1 flat flat\n } } }", "e.anim:3:2: expected key 2 of 2 (keys 2), the block closed early, found '}'"),
        ("animation { channel { keys 1 {\n 0 1 flat flat\n 1 2 flat flat } } }", "e.anim:3:2: expected '}' after 1 key (keys 1), found '1'"),
        ("animation { channel { keys 1 {\n  0 1 smoth flat } } }", "e.anim:2:7: expected a tangent rule (flat, linear, smooth, step, clamped, mean, auto_ease, continuous, plateau, blender_auto, blender_auto_clamped, or a number), found 'smoth'"),
        ("animation { channel { keys 1 {\n  0 1 step flat } } }", "e.anim:2:7: expected an incoming tangent rule (flat, linear, smooth, clamped, mean, auto_ease, continuous, plateau, blender_auto, blender_auto_clamped, or a number; 'step' is outgoing only), found 'step'"),
        ("animation { channel { extrapolate cycle wobble } }", "e.anim:1:41: expected an extrapolation mode (constant, linear, cycle, cycle_offset or bounce), found 'wobble'"),
        ("animation { channel 3 { } }", "e.anim:1:21: expected '{' or channel index 0, found '3'"),
        ("animation { channel { keys 1 { nan 1 flat flat } } }", "e.anim:1:32: expected a key time, found 'nan'"),
        ("animation { range 0 x }", "e.anim:1:21: expected the range end, found 'x'"),
        ("animation { } extra", "e.anim:1:15: expected the end of the file, found 'extra'"),
        ("animation { channel { keys 3 { 1 0 flat flat\n1 1 flat flat\n1 2 flat flat } } }",
         "e.anim:3:1: expected at most two keys at one time (three keys at t=1: at most two keys (a jump) may share a time), found '1'"),
        ("animation { channel { keys -1 { } } }", "e.anim:1:28: expected the number of keys, found '-1'"),
    ];
    for (text, want) in table {
        assert_eq!(anim::parse("e.anim", text).unwrap_err().to_string(), want, "{text:?}");
    }
}

#[test]
fn missing_files_and_failed_saves() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("nope.anim");
    assert_eq!(
        anim::load(&missing).unwrap_err().to_string(),
        format!("{}: no such file", missing.display())
    );
    // Saving over a folder fails at the rename: the folder and what it holds survive.
    let target = dir.path().join("taken.anim");
    std::fs::create_dir(&target).unwrap();
    std::fs::write(target.join("keep.txt"), "precious").unwrap();
    let clip = AnimFile::course(None, vec![Channel::from_keys([Key::new(0.0, 1.0)]).unwrap()]);
    let err = anim::save(&target, &clip).unwrap_err().to_string();
    assert!(err.contains("the existing file was left unchanged"), "{err}");
    assert_eq!(std::fs::read_to_string(target.join("keep.txt")).unwrap(), "precious");
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with(".animcurve-save-"))
        .collect();
    assert!(leftovers.is_empty(), "no temporary file is left behind");
    // Saving into a folder that is not there names the folder, and says nothing was written
    // (there was no file to keep).
    let nowhere = dir.path().join("no_such_folder").join("x.anim");
    let err = anim::save(&nowhere, &clip).unwrap_err().to_string();
    let folder = dir.path().join("no_such_folder");
    assert_eq!(
        err,
        format!(
            "{}: cannot save (there is no folder {}); nothing was written",
            nowhere.display(),
            folder.display()
        )
    );
    // A file where the folder should be is named as such.
    let under_a_file = dir.path().join("ok_plain").join("x.anim");
    std::fs::write(dir.path().join("ok_plain"), "a file").unwrap();
    let err = anim::save(&under_a_file, &clip).unwrap_err().to_string();
    assert!(
        err.ends_with(&format!(
            "cannot save ({} is not a folder); nothing was written",
            dir.path().join("ok_plain").display()
        )),
        "{err}"
    );
    // A good save replaces the old file whole, keeping its permissions.
    let file = dir.path().join("ok.anim");
    std::fs::write(&file, "old").unwrap();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&file, std::fs::Permissions::from_mode(0o640)).unwrap();
        anim::save(&file, &clip).unwrap();
        assert_eq!(std::fs::metadata(&file).unwrap().permissions().mode() & 0o777, 0o640);
        let fresh = dir.path().join("fresh.anim");
        anim::save(&fresh, &clip).unwrap();
        assert_eq!(std::fs::metadata(&fresh).unwrap().permissions().mode() & 0o777, 0o644);
    }
    anim::save(&file, &clip).unwrap();
    assert_eq!(
        anim::load(&file).unwrap(),
        AnimFile {
            range: Some((0.0, 0.0)),
            ..clip
        }
    );
}

fn rule_in() -> impl Strategy<Value = TangentRule> {
    prop::sample::select(vec![
        TangentRule::Flat,
        TangentRule::Linear,
        TangentRule::Smooth,
        TangentRule::Fixed,
        TangentRule::Clamped,
        TangentRule::Mean,
    ])
}

fn channel() -> impl Strategy<Value = Channel> {
    let key = (
        any::<f64>(),
        any::<f64>(),
        -1e6f64..1e6,
        any::<f64>(),
        rule_in(),
        rule_in(),
        any::<bool>(),
    );
    (
        prop::collection::vec(key, 0..8),
        prop::sample::select(Extrapolation::ALL.to_vec()),
        prop::sample::select(Extrapolation::ALL.to_vec()),
    )
        .prop_map(|(raw, b, a)| {
            let keys = raw.into_iter().map(|(t, v, tin, tout, rin, rout, step)| Key {
                time: if t.is_finite() { t } else { 0.5 },
                value: if v.is_finite() { v } else { -0.0 },
                tangent_in: tin,
                tangent_out: if tout.is_finite() { tout } else { 1e-300 },
                rule_in: rin,
                rule_out: if step { TangentRule::Step } else { rout },
                // Some keys weighted (handle lengths round-trip too).
                weight_in: None,
                weight_out: (v.is_finite() && v.abs() < 1.0).then_some(v.abs()),
            });
            let mut kept: Vec<Key> = Vec::new();
            for k in keys {
                if kept.iter().filter(|o| o.time == k.time).count() < 2 {
                    kept.push(k);
                }
            }
            Channel::from_keys(kept).unwrap().with_extrapolation(b, a)
        })
}

proptest! {
    #[test]
    fn save_then_load_gives_bit_identical_keys(channels in prop::collection::vec(channel(), 0..4), range in prop::option::of((-1e3f64..1e3, -1e3f64..1e3))) {
        // The reader refuses a reversed range (and `save` does not write one).
        let range = range.map(|(x, y): (f64, f64)| (x.min(y), x.max(y)));
        let a = AnimFile::course(range, channels);
        let back = anim::parse("rt.anim", &anim::to_string(&a)).unwrap();
        prop_assert_eq!(back.channels.len(), a.channels.len());
        for (x, y) in a.channels.iter().zip(&back.channels) {
            prop_assert_eq!((x.before(), x.after()), (y.before(), y.after()));
            for (kx, ky) in x.keys().iter().zip(y.keys()) {
                prop_assert_eq!(kx.time.to_bits(), ky.time.to_bits());
                prop_assert_eq!(kx.value.to_bits(), ky.value.to_bits());
                prop_assert_eq!(kx.tangent_in.to_bits(), ky.tangent_in.to_bits());
                prop_assert_eq!(kx.tangent_out.to_bits(), ky.tangent_out.to_bits());
                prop_assert_eq!((kx.rule_in, kx.rule_out), (ky.rule_in, ky.rule_out));
            }
        }
    }
}

#[test]
fn markers_read_write_and_refuse_times_outside_the_range() {
    let text = "animation {\n  version 2\n  range 0 2\n  marker step 0.5\n  marker land 2\n  channel {\n    keys 2 {\n      0 0 smooth smooth\n      2 1 smooth smooth\n    }\n  }\n}\n";
    let anim = animcurve_io::anim::parse("m.anim", text).unwrap();
    assert_eq!(anim.markers, vec![("step".to_string(), 0.5), ("land".to_string(), 2.0)]);
    let clip = animcurve_io::anim_to_clip(&anim);
    assert_eq!(
        clip.markers()
            .iter()
            .map(|m| (m.name.as_str(), m.time))
            .collect::<Vec<_>>(),
        vec![("step", 0.5), ("land", 2.0)]
    );
    // Saved and read back: the same markers (and version 2 for them).
    let again = animcurve_io::anim::parse("m.anim", &animcurve_io::anim::to_string(&anim)).unwrap();
    assert_eq!(again.markers, anim.markers);
    let late = text.replace("marker land 2", "marker land 2.5");
    let err = animcurve_io::anim::parse("m.anim", &late).unwrap_err().to_string();
    assert!(
        err.contains("m.anim:5:15") && err.contains("within the play range [0, 2]"),
        "{err}"
    );
    let old = text.replace("  version 2\n", "");
    assert!(animcurve_io::anim::parse("m.anim", &old)
        .unwrap_err()
        .to_string()
        .contains("found 'marker'"));
}
