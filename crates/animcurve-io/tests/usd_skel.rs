//! UsdSkel characters read as a rig and a clip: this project's own layers back to the
//! poses they were written from, a hand-made layer in Z up and centimetres against
//! positions worked by hand, and bad skeletons refused with the place and the reason.
//! (OpenUSD's own poses of a layer its API authored, and Blender's export, are checked in
//! tests/crosscheck/test_usd.py and tests/blender.)

use animcurve_io::registry::{self, LoadedRig};
use animcurve_io::usda;

fn testdata(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../testdata")
        .join(name)
}

/// Every joint's position at `t`, the clip evaluated with its own rig.
fn positions(rig: &animcurve::rig::Rig, clip: &animcurve::Clip, t: f64) -> Vec<[f64; 3]> {
    let mut pose = animcurve::Pose::for_clip(clip);
    let mut cursors = vec![animcurve::Cursor::default(); clip.len()];
    clip.evaluate_with(t, &mut cursors, &mut pose).unwrap();
    rig.joint_positions_with(&pose.values, &pose.rotations)
}

fn read_rig(text: &str) -> Result<(animcurve::rig::Rig, animcurve::Clip), String> {
    match registry::parse_rig("c.usda", text.as_bytes()).map_err(|e| e.to_string())? {
        LoadedRig::Usda { joints, clip } => Ok((animcurve_io::nodes::rig_for(&joints, &clip), clip)),
        other => Err(format!("read as {other:?}")),
    }
}

#[test]
fn a_skeleton_written_here_reads_back_as_the_rig_it_was_written_from() {
    let rig = registry::load_rig(&testdata("walker.skel")).unwrap();
    let clip = registry::load_clip(&testdata("walker.anim")).unwrap();
    let source = rig.rig_for(&clip);
    let text = usda::skel_text(&source, &clip, 24.0, 24.0).unwrap();
    let layer = usda::parse("walker.usda", &text).unwrap();
    let joints = layer.skeleton.as_ref().expect("a skeleton");
    let names: Vec<&str> = joints.iter().map(|j| j.name.as_str()).collect();
    let want: Vec<&str> = source.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, want);
    let read = layer.rig_for(&layer.clip).unwrap();
    // At the frames written (a 24th of a second apart; between them USD, and the reader,
    // interpolates the samples, where the source is a cubic) and past the end (held).
    let mut worst = 0.0f64;
    for k in 0..=30 {
        let t = k as f64 / 24.0;
        let (a, b) = (
            positions(&read, &layer.clip, t),
            source.joint_positions(&values(&clip, t.min(1.0))),
        );
        for (p, q) in a.iter().zip(&b) {
            for c in 0..3 {
                worst = worst.max((p[c] - q[c]).abs());
            }
        }
    }
    // float3 translations and quatf rotations: float32's reach.
    assert!(worst <= 2e-6, "worst {worst}");
}

fn values(clip: &animcurve::Clip, t: f64) -> Vec<f64> {
    clip.channels().iter().map(|c| c.evaluate(t)).collect()
}

/// Two joints, Z up, centimetres: a root 100 cm up, a tip 50 cm along its x; the root
/// turns 90 degrees about z over one second (10 time codes).
const TURN: &str = r#"#usda 1.0
(
    metersPerUnit = 0.01
    timeCodesPerSecond = 10
    upAxis = "Z"
)

def SkelRoot "R"
{
    def Skeleton "S" (
        prepend apiSchemas = ["SkelBindingAPI"]
    )
    {
        uniform token[] joints = ["root", "root/tip"]
        uniform matrix4d[] restTransforms = [( (1, 0, 0, 0), (0, 1, 0, 0), (0, 0, 1, 0), (0, 0, 100, 1) ), ( (1, 0, 0, 0), (0, 1, 0, 0), (0, 0, 1, 0), (50, 0, 0, 1) )]
        rel skel:animationSource = </R/S/A>

        def SkelAnimation "A"
        {
            uniform token[] joints = ["root"]
            quatf[] rotations.timeSamples = {
                0: [(1, 0, 0, 0)],
                10: [(0.70710678, 0, 0, 0.70710678)],
            }
        }
    }
}
"#;

#[test]
fn z_up_centimetres_are_read_as_y_up_meters() {
    let (rig, clip) = read_rig(TURN).unwrap();
    assert_eq!(clip.rotation_count(), 1);
    // No start and end time codes: the range covers the samples.
    assert_eq!(clip.range(), (0.0, 1.0));
    // Y up, meters: a Z-up point (x, y, z) cm is (x, z, -y) / 100. The root is at (0, 1, 0);
    // the tip 0.5 m along the root's x, turned about the Z-up z (our -y) by 0, 45 and 90
    // degrees at 0, 0.5 and 1 s.
    let h = 0.5 * std::f64::consts::FRAC_1_SQRT_2;
    for (t, tip) in [
        (0.0, [0.5, 1.0, 0.0]),
        (0.5, [h, 1.0, -h]),
        (1.0, [0.0, 1.0, -0.5]),
        (3.0, [0.0, 1.0, -0.5]),
    ] {
        let p = positions(&rig, &clip, t);
        for (got, want) in [(p[0], [0.0, 1.0, 0.0]), (p[1], tip)] {
            for c in 0..3 {
                // quatf samples: float32.
                assert!(
                    (got[c] - want[c]).abs() <= 1e-7,
                    "t = {t}: {got:?}, worked by hand {want:?}"
                );
            }
        }
    }
}

#[test]
fn bad_skeletons_are_refused_with_the_place_and_the_reason() {
    let cases = [
        (
            TURN.replace(r#"["root", "root/tip"]"#, r#"["root/tip", "root"]"#),
            "c.usda:14:25: joint 'root/tip' comes before its parent 'root' (or it has none)",
        ),
        (
            TURN.replace("( (1, 0, 0, 0), (0, 1, 0, 0), (0, 0, 1, 0), (50, 0, 0, 1) )]", "]")
                .replace("(0, 0, 100, 1) ), ]", "(0, 0, 100, 1) )]"),
            "c.usda:15:28: restTransforms has 1 matrix where the skeleton has 2 joints",
        ),
        (
            TURN.replace(
                r#"uniform token[] joints = ["root"]"#,
                r#"uniform token[] joints = ["hips"]"#,
            ),
            "c.usda:20:29: animation joint 'hips' is not one of the skeleton's",
        ),
        (
            TURN.replace(
                r#"uniform token[] joints = ["root"]"#,
                r#"uniform token[] joints = ["root", "root/tip"]"#,
            ),
            "c.usda:21:21: rotations: a sample has 1 value where the animation has 2 joints",
        ),
        (
            TURN.replace("10: [(0.70710678", "10: [(0.70710678, 0"),
            "c.usda:23:42: expected ')', found ','",
        ),
        (
            TURN.replace("metersPerUnit = 0.01", "metersPerUnit = 0"),
            "c.usda: metersPerUnit must be a number > 0, found 0",
        ),
        (
            TURN.replace("(0, 0, 1, 0), (0, 0, 100, 1)", "(0, 0, 0, 0), (0, 0, 100, 1)"),
            "c.usda:15:28: joint 'root' (0): its rest transform scales to nothing",
        ),
        (
            TURN.replace("0: [(1, 0, 0, 0)]", "0: [(0, 0, 0, 0)]"),
            "c.usda:21:21: rotations: ",
        ),
        (
            TURN.replace(
                "def SkelAnimation \"A\"",
                "def SkelAnimation \"A\" {}\n        def SkelAnimation \"B\"",
            )
            .replace("</R/S/A>", "</R/S/C>"),
            "c.usda:10:18: skel:animationSource </R/S/C> names no SkelAnimation of this layer",
        ),
    ];
    for (text, want) in cases {
        let e = read_rig(&text).unwrap_err();
        assert!(e.starts_with(want), "{e}\nwanted: {want}");
    }
    // A list of targets binds the first; a lone animation is bound without one.
    for (from, to) in [
        ("</R/S/A>", "[</R/S/A>, </R/S/B>]"),
        ("rel skel:animationSource = </R/S/A>", ""),
    ] {
        let (_, clip) = read_rig(&TURN.replace(from, to)).unwrap();
        assert_eq!(clip.rotation_count(), 1, "{to}");
    }
    let e = read_rig("#usda 1.0\ndef Scope \"Clip\"\n{\n}\n").unwrap_err();
    assert_eq!(
        e,
        "c.usda: this USD layer has no UsdSkel Skeleton (with joints) to be a rig"
    );
}
