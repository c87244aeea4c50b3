//! `.usda` splines: the text written for a hand-made channel, every channel kind and
//! extrapolation read back to the same numbers, and bad layers refused with the place
//! and what was expected. (OpenUSD itself checks both directions in
//! tests/crosscheck/test_usd.py.)

use animcurve::rotation::{angle_between, RotationChannel};
use animcurve::{Channel, Clip, Extrapolation, Key, TangentRule};
use animcurve_io::usda;
use glam::DQuat;
use proptest::prelude::*;

fn clip_of(channels: Vec<(&str, Channel)>) -> Clip {
    let mut clip = Clip::new((0.0, 2.0));
    for (name, c) in channels {
        clip.push(name, c).unwrap();
    }
    clip
}

#[test]
fn a_channel_is_written_as_hermite_knots_in_time_codes() {
    // Keys at 0 and 0.5 s with slopes 2 and -1 per second; at 24 time codes per second
    // the knots are at 0 and 12 with slopes 2/24 and -1/24; a step out of the second.
    let c = Channel::from_keys([
        Key::fixed(0.0, 1.0, 2.0, 2.0),
        Key::fixed(0.5, 3.0, -1.0, -1.0).rules(TangentRule::Fixed, TangentRule::Step),
        Key::fixed(1.0, 0.0, 0.0, 0.0),
    ])
    .unwrap()
    .with_extrapolation(Extrapolation::Linear, Extrapolation::CycleOffset);
    let (text, notes) = usda::to_text(&clip_of(vec![("hips.x", c)]), 24.0).unwrap();
    assert!(notes.is_empty());
    let want = "    double hips_x.spline = {
        hermite,
        pre: sloped(0.08333333333333333),
        post: loop repeat,
        0: 1; pre (0.08333333333333333); post curve (0.08333333333333333),
        12: 3; pre (-0.041666666666666664); post held,
        24: 0; pre (0); post curve (0),
    }
";
    assert!(text.contains(want), "{text}");
    assert!(text.contains("string name = \"hips.x\""), "{text}");
    assert!(text.contains("timeCodesPerSecond = 24"), "{text}");
}

fn modes() -> impl Strategy<Value = Extrapolation> {
    prop::sample::select(Extrapolation::ALL.to_vec())
}

fn rules() -> impl Strategy<Value = TangentRule> {
    prop::sample::select(vec![
        TangentRule::Smooth,
        TangentRule::Linear,
        TangentRule::Flat,
        TangentRule::Clamped,
        TangentRule::Mean,
        TangentRule::Step,
        TangentRule::Fixed,
    ])
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, .. ProptestConfig::default() })]

    /// Any channel (every rule, jumps, every extrapolation) reads back to its own numbers.
    #[test]
    fn any_channel_reads_back_to_its_numbers(
        keys in prop::collection::vec((0u32..64, -5.0f64..5.0, rules(), rules(), -3.0f64..3.0), 1..8),
        before in modes(),
        after in modes(),
        rate in prop::sample::select(vec![24.0, 30.0, 1.0, 120.0]),
    ) {
        let mut keys: Vec<Key> = keys
            .into_iter()
            .map(|(t, v, rin, rout, s)| {
                let rin = if rin == TangentRule::Step { TangentRule::Flat } else { rin };
                Key::fixed(t as f64 / 16.0, v, s, -s).rules(rin, rout)
            })
            .collect();
        keys.sort_by(|a, b| a.time.total_cmp(&b.time));
        // At most two keys at one time (a jump).
        let mut kept: Vec<Key> = Vec::new();
        for k in keys {
            if kept.iter().filter(|o| o.time == k.time).count() < 2 {
                kept.push(k);
            }
        }
        let Ok(c) = Channel::from_keys(kept) else { return Ok(()) };
        let c = c.with_extrapolation(before, after);
        let clip = clip_of(vec![("c", c.clone())]);
        let (text, _) = usda::to_text(&clip, rate).unwrap();
        let back = usda::parse("x.usda", &text).unwrap().clip;
        prop_assert_eq!(back.names(), clip.names());
        let r = back.channels()[0].as_keyframe().unwrap();
        for i in -80..160 {
            let t = i as f64 / 32.0 + 0.01;
            let (want, got) = (c.evaluate(t), r.evaluate(t));
            prop_assert!((want - got).abs() <= 1e-9 * want.abs().max(1.0), "t={} {} vs {}\n{}", t, want, got, text);
        }
    }
}

#[test]
fn bezier_widths_are_weighted_tangents_both_ways() {
    // A 6-code segment (0.25 s at 24 per second): a post handle 3 codes long (0.125 s,
    // half the span) with slope 1 per code (24 per second), a Hermite pre handle.
    let text = "#usda 1.0\ndef Scope \"A\" {\n    double x.spline = {\n        bezier,\n        0: 0; post curve (3, 1),\n        6: 1; pre (2, 0),\n    }\n}\n";
    let clip = usda::parse("b.usda", text).unwrap().clip;
    let c = clip.channels()[0].as_keyframe().unwrap();
    assert_eq!(c.keys()[0].weight_out, Some(0.125));
    assert_eq!(c.keys()[1].weight_in, None, "a third of the segment is the Hermite");
    // Halfway in time: solve x(u) = 1/2 for the control times (0, 1/2, 2/3, 1), then y.
    let xs = |u: f64| 3.0 * (1.0 - u).powi(2) * u * 0.5 + 3.0 * (1.0 - u) * u * u * (2.0 / 3.0) + u.powi(3);
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..100 {
        let m = 0.5 * (lo + hi);
        if xs(m) < 0.5 {
            lo = m;
        } else {
            hi = m;
        }
    }
    let u = 0.5 * (lo + hi);
    let y = 3.0 * (1.0 - u).powi(2) * u * 3.0 + 3.0 * (1.0 - u) * u * u * 1.0 + u.powi(3);
    assert!((c.evaluate(0.125) - y).abs() < 1e-12, "{} vs {y}", c.evaluate(0.125));
    // Written back: a Bezier spline with the same widths.
    let (again, _) = usda::to_text(&clip, 24.0).unwrap();
    assert!(
        again.contains("bezier,") && again.contains("0: 0; pre (0, 0); post curve (3, 1),"),
        "{again}"
    );
    let back = usda::parse("again.usda", &again).unwrap().clip;
    assert_eq!(back.channels()[0].as_keyframe().unwrap().keys(), c.keys());
}

#[test]
fn rotation_tracks_read_back_as_slerp_samples() {
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let track = RotationChannel::new(
        vec![0.0, 1.0, 2.0],
        vec![
            DQuat::IDENTITY,
            DQuat::from_xyzw(0.0, 0.0, h, h),
            DQuat::from_xyzw(0.0, 0.0, 1.0, 0.0),
        ],
    )
    .unwrap();
    let mut clip = Clip::new((0.0, 2.0));
    clip.push_rotation("knee.rotation", track.clone()).unwrap();
    let (text, notes) = usda::to_text(&clip, 24.0).unwrap();
    assert!(notes.is_empty(), "{notes:?}");
    assert!(
        text.contains("quatd knee_rotation.timeSamples = {\n        0: (1, 0, 0, 0),"),
        "{text}"
    );
    let back = usda::parse("x.usda", &text).unwrap().clip;
    for i in 0..=40 {
        let t = i as f64 / 20.0;
        assert!(
            angle_between(back.rotations()[0].evaluate(t), track.evaluate(t)) < 1e-12,
            "t={t}"
        );
    }
}

#[test]
fn time_samples_are_a_map_by_time_as_usd_holds_them() {
    // Written out of order, and time code 24 twice: read in time order, the last 24 kept.
    let text = "#usda 1.0\ndef Xform \"Knee\"\n{\n    quatd r.timeSamples = {\n        24: (0, 1, 0, 0),\n        0: (1, 0, 0, 0),\n        24: (0, 0, 1, 0),\n    }\n}\n";
    let clip = usda::parse("x.usda", text).unwrap().clip;
    let track = &clip.rotations()[0];
    assert_eq!(track.times(), &[0.0, 1.0]);
    // Without start and end time codes the clip covers the samples.
    assert_eq!(clip.range(), (0.0, 1.0));
    assert_eq!(track.values()[1], DQuat::from_xyzw(0.0, 1.0, 0.0, 0.0));
}

#[test]
fn a_quaternion_is_what_its_type_holds() {
    // The digits written, rounded as OpenUSD rounds them into a quatf or a quath (then
    // made unit by the track, as before).
    for (ty, round) in [
        ("quatd", (|x| x) as fn(f64) -> f64),
        ("quatf", |x| f64::from(x as f32)),
        ("quath", |x| half::f16::from_f64(x).to_f64()),
    ] {
        let text = format!("#usda 1.0\ndef Xform \"K\"\n{{\n    {ty} r.timeSamples = {{\n        0: (0.6, 0.8, 0, 0),\n        1: (0.28, 0.96, 0, 0),\n    }}\n}}\n");
        let clip = usda::parse("x.usda", &text).unwrap().clip;
        let track = &clip.rotations()[0];
        let (w, x) = (round(0.28), round(0.96));
        let n = (w * w + x * x).sqrt();
        let q = track.values()[1];
        assert!(
            (q.w - w / n).abs() <= 1e-16 && (q.x - x / n).abs() <= 1e-16,
            "{ty}: {q:?}"
        );
    }
}

#[test]
fn a_layer_from_elsewhere_reads_prims_nested_and_names_by_path() {
    let text = r#"#usda 1.0
(
    defaultPrim = "Rig"
    timeCodesPerSecond = 10
    doc = """A layer
with a long doc"""
)

def Xform "Rig" (
    kind = "component"
)
{
    float3 xformOp:translate = (0, 1, 2)
    uniform token[] xformOpOrder = ["xformOp:translate"]
    rel material:binding = </Looks/Red>
    def Scope "Arm"
    {
        double bend.spline = {
            bezier,
            pre: linear,
            post: held,
            0: 0; pre (1, 0); post curve (10, 0.5),
            30: 1.5 & 2; pre (10, 0); post held,
        }
        double angle.timeSamples = { 0: 1, 10: 2 }
    }
}
"#;
    let f = usda::parse("layer.usda", text).unwrap();
    assert_eq!(f.time_codes_per_second, 10.0);
    assert_eq!(f.clip.names(), ["Rig/Arm.bend"]);
    let c = f.clip.channels()[0].as_keyframe().unwrap();
    // Bezier widths a third of the 30-code segment: the Hermite with slope 0.5 per code
    // (5 per second) out of the first knot; the second knot jumps from 1.5 to 2 at 3 s.
    assert_eq!(c.evaluate(3.0), 2.0);
    assert_eq!(c.evaluate_left(3.0), 1.5);
    assert!((c.derivative(0.0) - 5.0).abs() < 1e-12);
    // USD's `linear` before the first knot: the first segment's slope there.
    assert!((c.evaluate(-1.0) - -5.0).abs() < 1e-12);
}

fn refusal(text: &str) -> String {
    usda::parse("bad.usda", text).unwrap_err().to_string()
}

#[test]
fn bad_layers_are_refused_with_the_place_and_the_reason() {
    let e = refusal("#sdf 1.0\n");
    assert!(e.contains("bad.usda:1:1: expected the header '#usda 1.0'"), "{e}");
    let e = refusal("#usda 1.0\ndef Scope \"A\" {\n    double x.spline = {\n        0: 1; post wobbly,\n    }\n}\n");
    assert!(
        e.contains("bad.usda:4:20: expected 'held', 'linear', 'curve' or 'none', found 'wobbly'"),
        "{e}"
    );
    let e = refusal("#usda 1.0\ndef Scope \"A\" {\n    double x.spline = {\n        pre: loop around,\n");
    assert!(
        e.contains("expected 'repeat', 'reset' or 'oscillate', found 'around'"),
        "{e}"
    );
    let e = refusal("#usda 1.0\ndef Scope \"A\" {\n    double x.spline = {\n        2: 1,\n        1: 0,\n    }\n}\n");
    assert!(
        e.contains("bad.usda:3:12: spline 'A.x': knot times must increase; 1 follows 2"),
        "{e}"
    );
    let e = refusal("#usda 1.0\ndef Scope \"A\" {\n    double x.spline = {\n        post: none,\n        0: 1,\n        1: 2,\n    }\n}\n");
    assert!(e.contains("post extrapolation is a value block"), "{e}");

    let e = refusal("#usda 1.0\ndef Scope \"A\" {\n    double x.spline = {\n        loop: (0, 10, 0, 1, 0),\n");
    assert!(e.contains("inner loops"), "{e}");
    let e = refusal("#usda 1.0\ndef Scope \"A\" {\n    string s = \"open\n");
    assert!(e.contains("bad.usda:3:16: expected a string closed"), "{e}");
    let e = refusal("#usda 1.0\n(\n    timeCodesPerSecond = 0\n)\n");
    assert!(e.contains("timeCodesPerSecond must be a number > 0"), "{e}");
    let e = refusal("#usda 1.0\ndef Scope \"A\" {\n    double x.spline = {\n        0: 1\n");
    assert!(e.contains("the end of the file"), "{e}");
    // Nesting without end is refused, not followed down the stack.
    let deep = format!("#usda 1.0\n{}", "def \"a\" {\n".repeat(100_000));
    assert!(refusal(&deep).contains("prims nested at most 64 deep"));
    let deep = format!(
        "#usda 1.0\ndef \"a\" {{\n double x (\n customData = {}",
        "{ dictionary d = ".repeat(100_000)
    );
    assert!(refusal(&deep).contains("dictionaries nested at most 64 deep"));
    // Markers: one time a name, each a number, each within the layer's times.
    let marked = |names: &str, times: &str| {
        format!(
            "#usda 1.0\n(\n    startTimeCode = 0\n    endTimeCode = 48\n)\ndef Scope \"A\" (\n    customData = {{\n        dictionary animcurve = {{\n            string[] markerNames = [{names}]\n            double[] markerTimes = [{times}]\n        }}\n    }}\n)\n{{\n}}\n"
        )
    };
    let ok = usda::parse("m.usda", &marked("\"a\", \"b\"", "12, 48")).unwrap();
    let got: Vec<(&str, f64)> = ok.clip.markers().iter().map(|m| (m.name.as_str(), m.time)).collect();
    assert_eq!(got, [("a", 0.5), ("b", 2.0)]);
    let e = refusal(&marked("\"a\", \"b\"", "12"));
    assert!(
        e.contains("bad.usda:10:36: expected as many markerTimes as markerNames (2), found 1 times"),
        "{e}"
    );
    let e = refusal(&marked("\"a\"", "inf"));
    assert!(
        e.contains("expected a marker's time code (a finite number), found 'inf'"),
        "{e}"
    );
    let e = refusal(&marked("3", "1"));
    assert!(e.contains("expected a marker's name (a string), found '3'"), "{e}");
    // Without the layer's own times, the range is the keys' and the markers'.
    let open = "#usda 1.0\ndef Scope \"A\" (\n    customData = {\n        dictionary animcurve = {\n            string[] markerNames = [\"late\"]\n            double[] markerTimes = [36]\n        }\n    }\n)\n{\n    double x.spline = {\n        0: 0,\n        24: 1,\n    }\n}\n";
    let ok = usda::parse("open.usda", open).unwrap();
    assert_eq!((ok.clip.range(), ok.clip.markers()[0].time), ((0.0, 1.5), 1.5));
    let e = refusal(&marked("\"late\"", "49"));
    assert!(
        e.contains("marker 'late': a marker's time must lie in the clip's range [0, 2], found 2.0416666666666665"),
        "{e}"
    );
}
