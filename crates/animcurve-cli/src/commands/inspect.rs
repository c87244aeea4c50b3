//! Reading a clip: `info` and `eval`.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use animcurve::{format_f64, AnyChannel, Channel, Clip, Playback, Query, TangentRule};
use animcurve_io::table::{self};

use super::*;

pub(crate) fn distinct_rules(ch: &Channel) -> String {
    let mut seen: Vec<TangentRule> = Vec::new();
    for k in ch.keys() {
        for r in [k.rule_in, k.rule_out] {
            if !seen.contains(&r) {
                seen.push(r);
            }
        }
    }
    let names: Vec<&str> = seen.iter().map(|r| r.name()).collect();
    if names.is_empty() {
        "-".to_string()
    } else {
        names.join(",")
    }
}

pub(crate) fn range_text(range: Option<(f64, f64)>) -> String {
    range.map_or_else(
        || "-".to_string(),
        |(a, b)| format!("{} .. {}", format_f64(a), format_f64(b)),
    )
}

/// How a channel reads, for `info`: its key count and rules, samples, or formula.
pub(crate) fn channel_summary(ch: &AnyChannel) -> (usize, String) {
    match ch {
        AnyChannel::Keyframe(c) => (c.len(), distinct_rules(c)),
        AnyChannel::Raw(r) => (
            r.len(),
            format!("{}, a sample every {} s", r.interpolation(), format_f64(r.period())),
        ),
        AnyChannel::Expression(e) => (0, format!("= {}", e.source())),
        AnyChannel::Compressed(c) => (c.len(), format!("{}, {} bytes", c.method(), c.bytes())),
    }
}

/// The `info` table for a clip's channels.
pub fn info_table(clip: &Clip) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "range: {}", range_text(Some(clip.range())));
    let _ = writeln!(out, "channels: {}", clip.len());
    let width = clip.names().iter().map(|n| n.len()).max().unwrap_or(4).max(4);
    let _ = writeln!(
        out,
        "{:<7} {:<width$} {:<10} {:>5}  {:<13} {:<13} {:<18} rules",
        "channel", "name", "kind", "keys", "before", "after", "key range"
    );
    for (i, (name, ch)) in clip.names().iter().zip(clip.channels()).enumerate() {
        let (count, how) = channel_summary(ch);
        let (before, after) = ch.extrapolation();
        let _ = writeln!(
            out,
            "{:<7} {:<width$} {:<10} {:>5}  {:<13} {:<13} {:<18} {}",
            i,
            name,
            ch.kind(),
            count,
            before.name(),
            after.name(),
            range_text(ch.key_range()),
            how
        );
    }
    if clip.rotation_count() > 0 {
        out.push_str(&rotation_table(clip));
    }
    if !clip.markers().is_empty() {
        let marks: Vec<String> = clip
            .markers()
            .iter()
            .map(|m| format!("{} at {}", m.name, format_f64(m.time)))
            .collect();
        let _ = writeln!(out, "markers: {}", marks.join(", "));
    }
    out
}

/// The `info` table of a clip's rotation tracks (printed only when it has some).
fn rotation_table(clip: &Clip) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "rotation tracks: {} (eval prints each as w x y z)",
        clip.rotation_count()
    );
    let width = clip.rotation_names().iter().map(|n| n.len()).max().unwrap_or(4).max(4);
    let _ = writeln!(
        out,
        "{:<7} {:<width$} {:<12} {:>5}  {:<13} {:<13} key range",
        "track", "name", "interpolate", "keys", "before", "after"
    );
    for (i, (name, r)) in clip.rotation_names().iter().zip(clip.rotations()).enumerate() {
        let (before, after) = r.extrapolation();
        let _ = writeln!(
            out,
            "{:<7} {:<width$} {:<12} {:>5}  {:<13} {:<13} {}",
            i,
            name,
            r.interpolation().name(),
            r.len(),
            before.name(),
            after.name(),
            range_text(r.key_range())
        );
    }
    out
}

/// `animcurve info FILE [--json]`.
pub fn info(file: &Path, json: bool) -> Result<()> {
    // Read once; a glTF holds several animations: list them, and how to pick one
    // (`FILE#NAME` names no file, so it goes through the registry's picker).
    // A USD layer's UsdSkel skeleton: its joints, which pose and view take as a rig.
    let (clip, animations, skeleton) = if file.exists() {
        let loaded = animcurve_io::registry::load(file)?;
        let clip = loaded.to_clip(&file.display().to_string())?;
        match loaded {
            animcurve_io::registry::Loaded::Gltf(g) => (clip, g.animations, None),
            animcurve_io::registry::Loaded::Usda(u) => {
                let joints = u.skeleton.map(|j| j.into_iter().map(|n| n.name).collect::<Vec<_>>());
                (clip, Vec::new(), joints)
            }
            _ => (clip, Vec::new(), None),
        }
    } else {
        (load(file)?, Vec::new(), None)
    };
    let compressed = clip
        .channels()
        .iter()
        .filter(|c| matches!(c, AnyChannel::Compressed(_)))
        .count();
    // What a player holds in memory: the channels kept compressed (animcurve::packed).
    let packed = (compressed > 0).then(|| animcurve::packed::PackedClip::new(&clip));
    if json {
        let mut summary = info_json(&clip, &animations);
        summary["file"] = file.display().to_string().into();
        summary["skeleton"] = skeleton.as_ref().map_or(
            serde_json::Value::Null,
            |joints| serde_json::json!({ "joints": joints }),
        );
        summary["playback"] = packed.as_ref().map_or(serde_json::Value::Null, |p| {
            serde_json::json!({
                "packed_bytes": p.bytes(),
                "compressed_channels": compressed,
                "instance_bytes": p.instance().bytes(),
            })
        });
        println!("{summary}");
        return Ok(());
    }
    print!("file: {}\n{}", file.display(), info_table(&clip));
    if let Some(joints) = &skeleton {
        println!(
            "skeleton: {} (UsdSkel), a rig: `animcurve pose {} {}`",
            animcurve::format::counted(joints.len(), "joint"),
            file.display(),
            file.display()
        );
    }
    if !animations.is_empty() {
        println!(
            "animations: {} (shown: the first; FILE#NAME or FILE#INDEX picks another)",
            animations.len()
        );
        for (i, a) in animations.iter().enumerate() {
            println!(
                "{i:<7} {:<24} {}, {}",
                a.name,
                range_text(Some(a.clip.range())),
                animcurve::rig::channels_and_tracks(a.clip.len(), a.clip.rotation_count())
            );
        }
    }
    if let Some(packed) = packed {
        println!(
            "for playback: {} bytes in memory kept compressed ({} compressed channels), {} bytes a playing instance",
            packed.bytes(),
            compressed,
            packed.instance().bytes()
        );
    }
    Ok(())
}

/// What [`info_table`] and the animation list say, as JSON: the same words and numbers
/// (a key range as `[start, end]`, `null` without keys).
fn info_json(clip: &Clip, animations: &[animcurve_io::gltf::GltfAnimation]) -> serde_json::Value {
    let pair = |r: Option<(f64, f64)>| r.map(|(a, b)| [a, b]);
    let channels: Vec<serde_json::Value> = clip
        .names()
        .iter()
        .zip(clip.channels())
        .enumerate()
        .map(|(i, (name, ch))| {
            let (keys, rules) = channel_summary(ch);
            let (before, after) = ch.extrapolation();
            serde_json::json!({
                "index": i, "name": name, "kind": ch.kind().to_string(), "keys": keys,
                "before": before.name(), "after": after.name(), "key_range": pair(ch.key_range()),
                "rules": rules,
            })
        })
        .collect();
    let tracks: Vec<serde_json::Value> = clip
        .rotation_names()
        .iter()
        .zip(clip.rotations())
        .enumerate()
        .map(|(i, (name, r))| {
            let (before, after) = r.extrapolation();
            serde_json::json!({
                "index": i, "name": name, "interpolation": r.interpolation().name(), "keys": r.len(),
                "before": before.name(), "after": after.name(), "key_range": pair(r.key_range()),
            })
        })
        .collect();
    let animations: Vec<serde_json::Value> = animations
        .iter()
        .enumerate()
        .map(|(i, a)| {
            serde_json::json!({
                "index": i, "name": a.name, "range": pair(Some(a.clip.range())),
                "channels": a.clip.len(), "rotation_tracks": a.clip.rotation_count(),
            })
        })
        .collect();
    serde_json::json!({
        "range": pair(Some(clip.range())),
        "channels": channels,
        "rotation_tracks": tracks,
        "markers": clip.markers().iter().map(|m| serde_json::json!({"name": m.name, "time": m.time})).collect::<Vec<_>>(),
        "animations": animations,
    })
}

/// Resolve `--channel` words (a name, or an index) against a clip's scalar channels.
pub(crate) fn select_channels(clip: &Clip, words: &[String], file: &Path) -> Result<Vec<usize>> {
    if words.is_empty() {
        return Ok((0..clip.len()).collect());
    }
    let n = clip.len();
    words
        .iter()
        .map(|w| {
            if let Some(i) = clip.index_of(w) {
                return Ok(i);
            }
            if clip.track(w).is_some() {
                return Err(message(format!(
                    "--channel {w}: in {} this is a rotation track, not a channel",
                    file.display()
                )));
            }
            match w.parse::<usize>() {
                Ok(i) if i < n => Ok(i),
                Ok(i) => Err(message(format!(
                    "--channel {i}: {} has {} (0 to {})",
                    file.display(),
                    animcurve::format::counted(n, "channel"),
                    n.saturating_sub(1)
                ))),
                Err(_) => Err(message(format!(
                    "--channel {w}: {} has no channel of that name (names look like '{}'; an index works too)",
                    file.display(),
                    clip.names().first().map_or("", String::as_str)
                ))),
            }
        })
        .collect()
}

/// Arguments of `animcurve eval`.
#[derive(clap::Args, Debug)]
pub struct EvalArgs {
    /// The file to read (.anim).
    file: PathBuf,
    /// Comma-separated times in seconds, e.g. 0,0.5,1.25 (NaN and inf are allowed).
    #[arg(long, allow_hyphen_values = true, value_delimiter = ',')]
    times: Vec<String>,
    /// A file with one time per line (blank lines and lines starting with # are skipped).
    #[arg(long)]
    times_file: Option<PathBuf>,
    /// A channel to print, by name or index (repeatable; all channels when absent).
    #[arg(long = "channel", allow_hyphen_values = true)]
    channels: Vec<String>,
    /// Print the derivative (value per second) instead of the value.
    #[arg(long)]
    derivative: bool,
    /// Use the limit from the left (at a jump, the earlier key).
    #[arg(long)]
    left: bool,
    /// Print JSON: {"query", "channels", "channel_names", "rows": [{"time", "values"}]};
    /// non-finite numbers are null. With rotation tracks also "rotation_tracks" and per row
    /// "rotations".
    #[arg(long)]
    json: bool,
    /// Print rotation tracks as Euler angles in degrees of this order (XYZ ... ZYX
    /// intrinsic, xyz ... zyx extrinsic) instead of the quaternion w x y z.
    #[arg(long, value_name = "ORDER")]
    euler: Option<String>,
    #[command(flatten)]
    timing: super::TimeArgs,
}

/// `--channel` words against both kinds of track: names or scalar indices; all scalar
/// channels then all rotation tracks when there are none.
fn select_tracks(clip: &Clip, words: &[String], file: &Path) -> Result<table::Selection> {
    if words.is_empty() {
        return Ok(table::Selection {
            scalars: (0..clip.len()).collect(),
            rotations: (0..clip.rotation_count()).collect(),
            euler: None,
        });
    }
    let mut selection = table::Selection::default();
    for w in words {
        match clip.track(w) {
            Some(animcurve::Track::Rotation(r)) => selection.rotations.push(r),
            _ => selection
                .scalars
                .extend(select_channels(clip, std::slice::from_ref(w), file)?),
        }
    }
    Ok(selection)
}

pub(crate) fn parse_time(text: &str, origin: &str) -> Result<f64> {
    text.trim()
        .parse::<f64>()
        .map_err(|_| message(format!("{origin}: expected a time in seconds, found '{}'", text.trim())))
}

pub(crate) fn gather_times(args: &EvalArgs) -> Result<Vec<f64>> {
    let item = |i: usize| format!("--times item {}", i + 1);
    times_from(&args.times, &item, "--times 0,0.5,1", args.times_file.as_deref())
}

/// Times from a flag's items (`origin(i)` names item `i` in errors) and from a file with
/// one time a line (blank lines and `#` comments skipped, errors naming `file:line`); none
/// at all is refused, suggesting `example`.
pub(crate) fn times_from(
    items: &[String],
    origin: &dyn Fn(usize) -> String,
    example: &str,
    file: Option<&Path>,
) -> Result<Vec<f64>> {
    let mut times = Vec::new();
    for (i, t) in items.iter().enumerate() {
        times.push(parse_time(t, &origin(i))?);
    }
    if let Some(path) = file {
        let text = animcurve_io::read_text(path)?;
        for (n, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            times.push(parse_time(line, &format!("{}:{}", path.display(), n + 1))?);
        }
    }
    if times.is_empty() {
        return Err(message(format!("no times given: use {example} or --times-file FILE")));
    }
    Ok(times)
}

/// `animcurve eval`.
pub fn eval(args: &EvalArgs) -> Result<()> {
    let clip = load(&args.file)?;
    let times = match args.timing.frame_times(clip.range().0)? {
        Some(frames) if args.times.is_empty() && args.times_file.is_none() => frames,
        Some(_) => {
            return Err(message(
                "--frames gives the times: use it or --times / --times-file, not both",
            ))
        }
        None => gather_times(args)?,
    };
    let rows = args.timing.rows(&times)?;
    let mut selected = select_tracks(&clip, &args.channels, &args.file)?;
    if let Some(order) = &args.euler {
        if args.derivative {
            return Err(message(
                "--euler prints angles and --derivative prints rates (for rotation tracks the angular velocity x y z in rad/s, local frame): use one".to_string(),
            ));
        }
        selected.euler = Some(euler_order(order)?);
    }
    let query = match (args.derivative, args.left) {
        (false, false) => Query::Value,
        (false, true) => Query::ValueLeft,
        (true, false) => Query::Derivative,
        (true, true) => Query::DerivativeLeft,
    };
    let out = if args.json {
        table::eval_rows_json(&clip, &selected, &rows, query)
    } else {
        table::eval_rows_text(&clip, &selected, &rows, query)
    };
    let mut stdout = std::io::stdout().lock();
    stdout
        .write_all(out.as_bytes())
        .and_then(|_| stdout.flush())
        .map_err(|e| message(format!("cannot write the output: {e}")))
}
