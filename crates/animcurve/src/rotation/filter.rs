//! The Euler filter: from one frame to the next, the triple nearest the previous one among
//! all that give the same rotation (what Blender's discontinuity filter and Maya's Euler
//! filter do), so a channel of angles has no 360 degree wraps and no 180 degree flips.

use std::f64::consts::PI;

/// `x` plus the whole turns (`2 half_turn` each) that bring it nearest `near`.
fn unwrap_near(x: f64, near: f64, half_turn: f64) -> f64 {
    let turn = 2.0 * half_turn;
    x + turn * ((near - x) / turn).round()
}

/// Of the triples equal to `angles` as a rotation (each angle plus any whole turn, and the
/// other branch `(a + pi, pi - b, c + pi)` of an order of three different axes), the one
/// nearest `previous` (the smallest sum of absolute differences; ties keep the first
/// branch).
pub fn nearest_equivalent(angles: [f64; 3], previous: [f64; 3]) -> [f64; 3] {
    nearest_equivalent_in(angles, previous, PI)
}

/// [`nearest_equivalent`] in any unit, `half_turn` being 180 for degrees: whole turns and
/// the branch are then added in that unit, so angles in degrees stay exact (-172 becomes
/// 188, not 187.99999999999997 through radians).
pub fn nearest_equivalent_in(angles: [f64; 3], previous: [f64; 3], half_turn: f64) -> [f64; 3] {
    let [a, b, c] = angles;
    let pi = half_turn;
    let branch = |t: [f64; 3]| {
        let u = [
            unwrap_near(t[0], previous[0], half_turn),
            unwrap_near(t[1], previous[1], half_turn),
            unwrap_near(t[2], previous[2], half_turn),
        ];
        let distance: f64 = u.iter().zip(&previous).map(|(x, p)| (x - p).abs()).sum();
        (u, distance)
    };
    let (same, d_same) = branch([a, b, c]);
    let (other, d_other) = branch([a + pi, pi - b, c + pi]);
    if d_other < d_same {
        other
    } else {
        same
    }
}

/// Filter a sequence of Euler triples (radians) in place: the first is kept, each later one
/// becomes the equivalent triple nearest the one before it. Every frame keeps its rotation;
/// only the angles that express it change (by whole turns and branch flips).
///
/// ```
/// use animcurve::rotation::euler_filter;
/// let d = |x: f64| x.to_radians();
/// // A spin about the first axis that crosses 180 degrees, as a capture file writes it.
/// let mut frames = vec![[d(170.0), 0.0, 0.0], [d(179.0), 0.0, 0.0], [d(-172.0), 0.0, 0.0]];
/// euler_filter(&mut frames);
/// assert!((frames[2][0] - d(188.0)).abs() < 1e-12);
/// ```
pub fn euler_filter(frames: &mut [[f64; 3]]) {
    euler_filter_in(frames, PI)
}

/// [`euler_filter`] in any unit (`half_turn` 180 for degrees, see [`nearest_equivalent_in`]).
pub fn euler_filter_in(frames: &mut [[f64; 3]], half_turn: f64) {
    for f in 1..frames.len() {
        let previous = frames[f - 1];
        if previous.iter().chain(&frames[f]).all(|x| x.is_finite()) {
            frames[f] = nearest_equivalent_in(frames[f], previous, half_turn);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wraps_are_unrolled_and_flips_undone() {
        let d = |x: f64| x.to_radians();
        // 350 degrees after 10 is -10: a wrap of one turn.
        assert!((nearest_equivalent([d(350.0), 0.0, 0.0], [d(10.0), 0.0, 0.0])[0] - d(-10.0)).abs() < 1e-12);
        // (a + 180, 180 - b, c + 180) is the same rotation: after (0, 80, 0), the triple
        // (180, 100, 180) is taken back to (0, 80, 0).
        let back = nearest_equivalent([d(180.0), d(100.0), d(180.0)], [0.0, d(80.0), 0.0]);
        for (x, want) in back.iter().zip([0.0, d(80.0), 0.0]) {
            assert!((x - want).abs() < 1e-12, "{back:?}");
        }
    }
}
