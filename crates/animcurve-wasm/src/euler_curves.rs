//! Rotation tracks drawn as Euler angle curves: read-only channels the page lists and
//! draws after the clip's own.

use animcurve::rotation::EulerOrder;
use animcurve::{AnyChannel, Channel, Clip, Extrapolation, Key, TangentRule};

/// Each rotation track of `clip` as three read-only curves of its Euler angles in `order`
/// (degrees, Euler-filtered so a curve does not wrap at 180), named `track.Z` and so on
/// after the axes in order: keys at the track's keys and eight points inside each span,
/// joined by lines (at most 2^16 points a track).
pub(crate) fn euler_curves(clip: &Clip, order: EulerOrder) -> Vec<(String, AnyChannel)> {
    use animcurve::rotation::{euler_filter_in, quat_to_euler};
    let mut out = Vec::new();
    for (name, track) in clip.rotation_names().iter().zip(clip.rotations()) {
        let keys = track.times();
        let per_span = if keys.len() > 1 {
            (65_536 / keys.len()).clamp(1, 8)
        } else {
            1
        };
        let mut times: Vec<f64> = Vec::new();
        for (k, &t) in keys.iter().enumerate() {
            times.push(t);
            if let Some(&next) = keys.get(k + 1) {
                times.extend((1..per_span).map(|j| t + (next - t) * j as f64 / per_span as f64));
            }
        }
        let mut angles: Vec<[f64; 3]> = times
            .iter()
            .map(|&t| quat_to_euler(track.evaluate(t), order).map(f64::to_degrees))
            .collect();
        euler_filter_in(&mut angles, 180.0);
        let axes = order.to_string();
        for (k, axis) in axes.chars().enumerate() {
            let keys = times
                .iter()
                .zip(&angles)
                .map(|(&t, a)| Key::new(t, a[k]).rules(TangentRule::Linear, TangentRule::Linear));
            // Times come from a track: finite and in order (a jump keeps its two keys).
            if let Ok(ch) = Channel::from_keys(keys) {
                let (before, after) = track.extrapolation();
                let hold = |e: Extrapolation| {
                    if e == Extrapolation::Linear {
                        Extrapolation::Constant
                    } else {
                        e
                    }
                };
                out.push((
                    format!("{name}.{axis}"),
                    AnyChannel::Keyframe(ch.with_extrapolation(hold(before), hold(after))),
                ));
            }
        }
    }
    out
}
