//! Any sequence of the editor's edits, with any numbers (NaN, infinities, 1e300), indices
//! past the end and unknown words, on the demo and the weighted fixture: each edit is done
//! or refused, never a panic; after each, the saved text reads back to the same channels
//! and the curves draw; undoing every step gives the file back.

use animcurve::channel::AntiRegression;
use animcurve::{Channel, Extrapolation, TangentRule};
use animcurve_wasm::document::Document;
use proptest::prelude::*;

const DEMO: &str = include_str!("../../../testdata/demo.anim");
const WEIGHTED: &str = include_str!("../../../testdata/weighted.anim");

#[derive(Debug, Clone)]
enum Edit {
    Drag(usize, usize, f64, f64, bool),
    Rules(usize, usize, &'static str, &'static str),
    Tangent(usize, usize, bool, f64),
    Handle(usize, usize, bool, f64, Option<f64>, bool),
    Options(usize, &'static str, bool),
    Extrapolation(usize, &'static str, &'static str),
    Add(usize, f64),
    Delete(usize, usize),
    Undo,
    Redo,
    Draw(usize, f64, f64, f64),
}

fn number() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -3.0f64..3.0,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(1e300),
        1 => Just(-0.0),
        1 => 1e-12f64..1e-9,
    ]
}

fn word(words: Vec<&'static str>) -> impl Strategy<Value = &'static str> {
    prop::sample::select(words)
}

fn edit() -> impl Strategy<Value = Edit> {
    let rules = || word(TangentRule::ALL.iter().map(|r| r.name()).chain(["smoth"]).collect());
    let modes = || {
        word(
            Extrapolation::ALL
                .iter()
                .map(|m| m.name())
                .chain(["sideways"])
                .collect(),
        )
    };
    let regression = word(AntiRegression::ALL.iter().map(|m| m.name()).chain(["bogus"]).collect());
    // Four channels in the demo, one in the weighted file: some indices are past the end.
    let (i, k) = (0usize..6, 0usize..7);
    prop_oneof![
        (i.clone(), k.clone(), number(), number(), any::<bool>()).prop_map(|(i, k, t, v, c)| Edit::Drag(i, k, t, v, c)),
        (i.clone(), k.clone(), rules(), rules()).prop_map(|(i, k, a, b)| Edit::Rules(i, k, a, b)),
        (i.clone(), k.clone(), any::<bool>(), number()).prop_map(|(i, k, s, v)| Edit::Tangent(i, k, s, v)),
        (
            i.clone(),
            k.clone(),
            any::<bool>(),
            number(),
            prop::option::of(number()),
            any::<bool>()
        )
            .prop_map(|(i, k, s, v, w, c)| Edit::Handle(i, k, s, v, w, c)),
        (i.clone(), regression, any::<bool>()).prop_map(|(i, m, l)| Edit::Options(i, m, l)),
        (i.clone(), modes(), modes()).prop_map(|(i, b, a)| Edit::Extrapolation(i, b, a)),
        (i.clone(), number()).prop_map(|(i, t)| Edit::Add(i, t)),
        (i.clone(), k).prop_map(|(i, k)| Edit::Delete(i, k)),
        Just(Edit::Undo),
        Just(Edit::Redo),
        (i, number(), number(), 1.0f64..1e4).prop_map(|(i, a, b, s)| Edit::Draw(i, a, b, s)),
    ]
}

fn apply(doc: &mut Document, e: &Edit) {
    let _ = match *e {
        Edit::Drag(i, k, t, v, commit) => doc
            .begin_drag(i)
            .and_then(|_| doc.drag_key(i, k, t, v))
            .and_then(|_| doc.end_drag(commit)),
        Edit::Rules(i, k, a, b) => doc.set_rules(i, k, a, b),
        Edit::Tangent(i, k, incoming, slope) => doc.set_tangent(i, k, incoming, slope),
        Edit::Handle(i, k, incoming, slope, weight, commit) => doc
            .begin_drag(i)
            .and_then(|_| doc.drag_handle(i, k, incoming, slope, weight))
            .and_then(|_| doc.end_drag(commit)),
        Edit::Options(i, mode, loop_tangents) => doc.set_tangent_options(i, mode, loop_tangents),
        Edit::Extrapolation(i, before, after) => doc.set_extrapolation(i, before, after),
        Edit::Add(i, t) => doc.add_key(i, t).map(|_| ()),
        Edit::Delete(i, k) => doc.delete_key(i, k),
        Edit::Undo => doc.undo().map(|_| ()),
        Edit::Redo => doc.redo().map(|_| ()),
        Edit::Draw(i, a, b, scale) => doc.polyline(i, a, b, scale, scale, 0.25).map(|_| ()),
    };
    // A refused drag leaves nothing behind, whatever step refused it.
    let _ = doc.end_drag(false);
}

/// What a saved file holds of each channel.
fn channels(doc: &Document) -> Vec<Channel> {
    doc.clip()
        .channels()
        .iter()
        .map(|c| c.as_keyframe().expect("an .anim's channels are keyframes").clone())
        .collect()
}

/// The same channel, as saved and read back. Handle lengths within 1e-4 s: OpenUSD's keep
/// ratio (which the reader applies, as OpenUSD does) is not a fixed point where one handle
/// is long and the other short, since its padding moves that pair back outside the limit
/// (by about 1e-5 of the span each time it is applied; `channel/regression.rs`).
fn same(a: &Channel, b: &Channel) -> bool {
    let weight = |x: Option<f64>, y: Option<f64>| match (x, y) {
        (Some(x), Some(y)) => (x - y).abs() <= 1e-4,
        (x, y) => x == y,
    };
    let key = |x: &animcurve::Key, y: &animcurve::Key| {
        let exact = |k: &animcurve::Key| (k.time, k.value, k.tangent_in, k.tangent_out, k.rule_in, k.rule_out);
        exact(x) == exact(y) && weight(x.weight_in, y.weight_in) && weight(x.weight_out, y.weight_out)
    };
    a.len() == b.len()
        && a.keys().iter().zip(b.keys()).all(|(x, y)| key(x, y))
        && (a.before(), a.after()) == (b.before(), b.after())
        && a.anti_regression() == b.anti_regression()
        && a.loop_tangents() == b.loop_tangents()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, .. ProptestConfig::default() })]

    #[test]
    fn any_edits_are_done_or_refused_and_the_file_stays_whole(
        weighted in any::<bool>(),
        edits in prop::collection::vec(edit(), 1..24),
    ) {
        let (name, text) = if weighted { ("weighted.anim", WEIGHTED) } else { ("demo.anim", DEMO) };
        let mut doc = Document::open(name, text.as_bytes()).unwrap();
        let original = channels(&doc);
        for e in &edits {
            apply(&mut doc, e);
            let saved = doc.save_text().unwrap();
            let again = Document::open(name, saved.as_bytes()).unwrap();
            let (now, read) = (channels(&doc), channels(&again));
            prop_assert_eq!(now.len(), read.len());
            for (c, (x, y)) in now.iter().zip(&read).enumerate() {
                prop_assert!(same(x, y), "after {:?}, channel {} saved as\n{}\n{:?}\n{:?}", e, c, saved, x.keys(), y.keys());
                if let Some((a, b)) = x.key_range() {
                    let (a, b) = (a - 1.0, b + 1.0);
                    prop_assert!(doc.polyline(c, a, b, 200.0 / (b - a), 50.0, 0.25).is_ok());
                }
            }
        }
        while doc.undo().unwrap().is_some() {}
        let back = channels(&doc);
        for (x, y) in back.iter().zip(&original) {
            prop_assert!(same(x, y), "undoing {:?} did not give the file back", edits);
        }
        prop_assert!(!doc.unsaved());
    }
}

#[test]
fn a_view_wider_than_any_canvas_is_refused_not_drawn() {
    let doc = Document::open("demo.anim", DEMO.as_bytes()).unwrap();
    // 2e12 pixels: four points a pixel would be terabytes.
    let e = doc.polyline(0, -1e6, 1e6, 1e6, 10.0, 0.25).unwrap_err().0;
    assert!(e.contains("pixels wide; at most 65536"), "{e}");
    assert!(doc.polyline(0, 0.0, 2.0, 30_000.0, 10.0, 0.25).is_ok());
}
