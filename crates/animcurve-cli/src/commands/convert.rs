//! `animcurve convert IN OUT`: any clip the project reads (`.anim`, BVH, `.acz`, glTF and
//! `FILE#animation`) as an `.anim` file: keyframe channels and rotation tracks as they are,
//! sampled channels as keys at their samples (exact for linear and step samples), so a
//! capture or a glTF animation can be edited in the viewer or read by the course's code.

use std::fmt::Write as _;
use std::path::PathBuf;

use animcurve::raw::Interpolation;
use animcurve::{AnyChannel, Channel, Clip, Key, TangentRule};
use animcurve_io::registry::{output_format, Format};

use super::*;

/// Arguments of `animcurve convert`.
#[derive(clap::Args, Debug)]
pub struct ConvertArgs {
    /// The input (any format the project reads; `walk.glb#Run` picks a glTF animation).
    input: PathBuf,
    /// The output: .anim (version 2 when the clip has rotation tracks). For .acz use
    /// `compress`, for .csv or .bvh `bake`.
    output: PathBuf,
}

/// A sampled channel as keys at its samples: joined by lines (or held, for step samples).
/// Returns the channel and, when the keys only approximate it, why.
fn as_keys(ch: &AnyChannel) -> std::result::Result<(Channel, Option<&'static str>), String> {
    let keyed = |times: Vec<f64>, values: Vec<f64>, step: bool| {
        let (rule_in, rule_out) = if step {
            (TangentRule::Flat, TangentRule::Step)
        } else {
            (TangentRule::Linear, TangentRule::Linear)
        };
        let keys = times
            .into_iter()
            .zip(values)
            .map(|(t, v)| Key::new(t, v).rules(rule_in, rule_out));
        Channel::from_keys(keys).map_err(|e| e.to_string())
    };
    let (before, after) = ch.extrapolation();
    match ch {
        AnyChannel::Keyframe(c) => Ok((c.clone(), None)),
        AnyChannel::Raw(r) => {
            let times = (0..r.len()).map(|k| r.sample_time(k)).collect();
            let c = keyed(times, r.values().to_vec(), r.interpolation() == Interpolation::Step)?;
            let note = (r.interpolation() == Interpolation::Smooth)
                .then_some("smooth samples joined by lines: equal at the samples, near between them");
            Ok((c.with_extrapolation(before, after), note))
        }
        AnyChannel::Compressed(c) => {
            let (start, step) = c.timing();
            let times = (0..c.len()).map(|k| start + k as f64 * step).collect();
            let values = (0..c.len()).map(|k| c.sample_value(k)).collect();
            let keys = keyed(times, values, false)?;
            Ok((
                keys.with_extrapolation(before, after),
                Some("compressed samples as keys, joined by lines"),
            ))
        }
        AnyChannel::Expression(e) => Err(format!(
            "is a formula ({}), which an .anim cannot hold; bake or fit it first",
            e.source()
        )),
    }
}

/// `animcurve convert`.
pub fn convert(args: &ConvertArgs) -> Result<()> {
    output_format(&args.output, "convert", &[Format::Anim])?;
    let clip = load(&args.input)?;
    let mut out = Clip::with_range(clip.range()).map_err(|e| message(e.to_string()))?;
    let mut notes: Vec<String> = Vec::new();
    let mut sampled = 0;
    for (name, ch) in clip.names().iter().zip(clip.channels()) {
        let (keys, note) =
            as_keys(ch).map_err(|e| message(format!("{}: channel '{name}' {e}", args.input.display())))?;
        if !matches!(ch, AnyChannel::Keyframe(_)) {
            sampled += 1;
        }
        if let Some(note) = note {
            notes.push(format!("{name}: {note}"));
        }
        out.push(name.clone(), keys).map_err(|e| message(e.to_string()))?;
    }
    for (name, track) in clip.rotation_names().iter().zip(clip.rotations()) {
        out.push_rotation(name.clone(), track.clone())
            .map_err(|e| message(e.to_string()))?;
    }
    let file = animcurve_io::anim::from_clip(&out, None).map_err(|e| message(e.to_string()))?;
    animcurve_io::anim::save(&args.output, &file)?;
    let mut said = String::new();
    let _ = writeln!(
        said,
        "{} channels ({sampled} from samples), {} rotation tracks -> {}",
        out.len(),
        out.rotation_count(),
        args.output.display()
    );
    for n in notes.iter().take(5) {
        let _ = writeln!(said, "note: {n}");
    }
    if notes.len() > 5 {
        let _ = writeln!(said, "note: and {} more channels the same way", notes.len() - 5);
    }
    print!("{said}");
    Ok(())
}
