//! The rotation tracks' part of compiling: what a segment's row stores for a track (cubic
//! or linear rows, [`RotationRows`]), the knots refined until the table holds every track
//! within [`ROTATION_BOUND`], the choice between the two kinds, and the checks the runtime's
//! normalization relies on.

use glam::DQuat;

use crate::extrapolation::Query;
use crate::rotation::{angle_between, RotationChannel};
use crate::runtime::compiled::{hermite_weights, RotationRows, RowLayout, Weights};
use crate::runtime::rotation_lanes;

/// The bound on the angle between a tabulated rotation and the track's own (radians).
pub(crate) const ROTATION_BOUND: f64 = 1e-5;

/// The fractions of a segment the checks evaluate at (for linear rows the error peaks near
/// 0.21 and 0.79, where it is within 3% of its value at 0.25 and 0.75).
pub(crate) const CHECK_AT: [f64; 5] = [0.125, 0.25, 0.5, 0.75, 0.875];

/// How many times a segment may be halved for the rotation tracks.
const MAX_DEPTH: u32 = 12;

/// The stored numbers of a rotation track on `(a, b)`, per component `w x y z`: the
/// rotation at `a`, the change to the left limit at `b` (taken in `a`'s hemisphere), and
/// for cubic rows both ends' derivatives `dq/dt = q (0, w) / 2` scaled by the length.
fn rotation_numbers(track: &RotationChannel, a: f64, b: f64, rows: RotationRows) -> [[f64; 4]; 4] {
    let d = b - a;
    // Each with its own query: at the key range's ends value and velocity come from
    // different sides of the contract (the key; the extrapolation's turning).
    let q0 = track.sample(a, Query::Value).0;
    let mut q1 = track.sample(b, Query::ValueLeft).0;
    let flip = q0.dot(q1) < 0.0;
    if flip {
        q1 = -q1;
    }
    let wxyz = |q: DQuat| [q.w, q.x, q.y, q.z];
    if rows == RotationRows::Linear {
        return [wxyz(q0), wxyz(q1 - q0), [0.0; 4], [0.0; 4]];
    }
    let (w0, w1) = (
        track.sample(a, Query::Derivative).1,
        track.sample(b, Query::DerivativeLeft).1,
    );
    let dq0 = q0 * DQuat::from_xyzw(w0.x, w0.y, w0.z, 0.0) * 0.5;
    // q1 already carries the flip; the derivative of the flipped q1 is the flipped one.
    let dq1 = q1 * DQuat::from_xyzw(w1.x, w1.y, w1.z, 0.0) * 0.5;
    [wxyz(q0), wxyz(q1 - q0), wxyz(dq0 * d), wxyz(dq1 * d)]
}

/// Write track `r`'s numbers `h` (per stored number, `w x y z`) into `row`; for a linear
/// row, ends rounded to be as near unit as `f32` allows, and the chord squared.
fn store_rotation(row: &mut [f32], layout: RowLayout, r: usize, h: &[[f64; 4]; 4]) {
    let rows = layout.rows;
    let mut stored: [[f32; 4]; 4] = h.map(|part| part.map(|v| v as f32));
    if rows == RotationRows::Linear {
        // The runtime takes the lerp's length from the chord alone, as if both ends were
        // unit: round them so they are as near it as the f32 neighbours allow.
        let zero = [0f32; 4];
        stored[0] = nearest_unit(zero, stored[0]);
        stored[1] = nearest_unit(stored[0], stored[1]);
        row[layout.chord_slot(r)] = chord(widen(stored[1]));
    }
    for (j, part) in stored.iter().enumerate().take(rows.numbers()) {
        for (k, v) in part.iter().enumerate() {
            row[layout.slot(r, j, k)] = *v;
        }
    }
}

/// What a linear row stores for a track whose change to its segment's end is `d`: `|d|^2`
/// rounded to `f32`.
fn chord(d: [f64; 4]) -> f32 {
    length_squared(d) as f32
}

/// `f32` numbers as `f64`.
fn widen(q: [f32; 4]) -> [f64; 4] {
    q.map(f64::from)
}

/// `w w + x x + y y + z z` in `f64`.
fn length_squared(q: [f64; 4]) -> f64 {
    q.iter().map(|c| c * c).sum()
}

/// `d` moved by single `f32` steps, component by component, while a step brings `base + d`
/// nearer unit: a greedy search of two passes, 16 lengths (trying all 81 neighbours
/// doubled the time a 50-track clip takes to compile). `base + d` is exact in `f64`.
fn nearest_unit(base: [f32; 4], d: [f32; 4]) -> [f32; 4] {
    let miss =
        |c: [f32; 4]| (length_squared(std::array::from_fn(|k| f64::from(base[k]) + f64::from(c[k]))) - 1.0).abs();
    let mut best = (miss(d), d);
    for _ in 0..2 {
        for k in 0..4 {
            for step in [f32::next_up, f32::next_down] {
                let mut candidate = best.1;
                candidate[k] = step(candidate[k]);
                let m = miss(candidate);
                if m < best.0 {
                    best = (m, candidate);
                }
            }
        }
    }
    best.1
}

/// Fill track `r`'s numbers on `(a, b)` into `row`.
pub(crate) fn tabulate(row: &mut [f32], layout: RowLayout, r: usize, track: &RotationChannel, span: (f64, f64)) {
    store_rotation(row, layout, r, &rotation_numbers(track, span.0, span.1, layout.rows));
}

/// Fill a padding lane (past the last track, up to [`RowLayout::padded_rotations`]): a
/// unit quaternion standing still, so its (discarded) lane computes like the others.
pub(crate) fn pad(row: &mut [f32], layout: RowLayout, r: usize) {
    store_rotation(row, layout, r, &[[1.0, 0.0, 0.0, 0.0], [0.0; 4], [0.0; 4], [0.0; 4]]);
}

/// Rotation track `r`'s rotation from its stored `f32` numbers in `row` at weights `w`:
/// the components as the runtime computes them, normalized in `f64`.
pub(crate) fn tabulated_rotation(row: &[f32], layout: RowLayout, r: usize, w: Weights) -> DQuat {
    let at = |j: usize, k: usize| row[layout.slot(r, j, k)];
    let c = |k: usize| match layout.rows {
        RotationRows::Cubic => rotation_lanes::component(at(0, k), at(1, k), at(2, k), at(3, k), w),
        RotationRows::Linear => rotation_lanes::linear_component(at(0, k), at(1, k), w[3]),
    } as f64;
    DQuat::from_xyzw(c(1), c(2), c(3), c(0)).normalize()
}

/// Whether track `r`'s tabulated components in `row` have a length squared close enough
/// to 1 at every `u` in `[0, 1]` for the runtime's normalization.
///
/// A cubic row: within [`rotation_lanes::TABLE_UNIT`] (one Newton step). The components
/// are a Bezier curve of degree 3 (`P0 = p0`, `P1 = p0 + m0 / 3`, `P2 = p1 - m1 / 3`,
/// `P3 = p1`), so the length squared is a polynomial of degree 6 whose Bernstein
/// coefficients `b_k = sum over i + j = k of C(3, i) C(3, j) / C(6, k) Pi.Pj` bound it from
/// both sides (computed in `f64` from the stored `f32`; the runtime's rounding adds about
/// `1e-7`).
///
/// A linear row: `|p0 + u d|^2 = (1 - u) |p0|^2 + u |p1|^2 - u (1 - u) |d|^2` exactly, and
/// the runtime takes it as `1 - u (1 - u) k` from the stored chord `k`: so the ends must be
/// within [`rotation_lanes::END_UNIT`] of unit, `k` must be `|d|^2` (to its rounding) and
/// `k / 4` within [`rotation_lanes::CHORD_UNIT`].
pub(crate) fn near_unit(row: &[f32], layout: RowLayout, r: usize) -> bool {
    let at = |j: usize| -> [f64; 4] { std::array::from_fn(|k| row[layout.slot(r, j, k)] as f64) };
    let (p0, dp) = (at(0), at(1));
    let p1: [f64; 4] = std::array::from_fn(|k| p0[k] + dp[k]);
    if layout.rows == RotationRows::Linear {
        let stored = row[layout.chord_slot(r)];
        let ends = [p0, p1]
            .iter()
            .all(|q| (length_squared(*q) - 1.0).abs() <= rotation_lanes::END_UNIT);
        return ends && stored == chord(dp) && f64::from(stored) / 4.0 <= f64::from(rotation_lanes::CHORD_UNIT);
    }
    let (m0, m1) = (at(2), at(3));
    let control = [
        p0,
        std::array::from_fn(|k| p0[k] + m0[k] / 3.0),
        std::array::from_fn(|k| p1[k] - m1[k] / 3.0),
        p1,
    ];
    let choose = [1.0, 3.0, 3.0, 1.0];
    let choose_twice = [1.0, 6.0, 15.0, 20.0, 15.0, 6.0, 1.0];
    let dot = |i: usize, j: usize| (0..4).map(|k| control[i][k] * control[j][k]).sum::<f64>();
    (0..=6usize).all(|k| {
        let b: f64 = (k.saturating_sub(3)..=k.min(3))
            .map(|i| choose[i] * choose[k - i] * dot(i, k - i))
            .sum::<f64>()
            / choose_twice[k];
        (b - 1.0).abs() <= rotation_lanes::TABLE_UNIT
    })
}

/// How far a track may turn over a linear row's segment, at the fastest of its speeds at
/// the ends and the middle (radians). Far more than the bound lets a chord hold
/// (about 0.1 rad): it only catches what the check points cannot see.
const LINEAR_TURN: f64 = 1.0;

/// Whether rows of kind `rows` can follow `track`'s turn over `(a, b)`: always for cubic
/// rows (they hold the ends' velocities); for linear rows a turn within [`LINEAR_TURN`]
/// at the track's speeds at the ends and the middle. A linear row holds only the chord of
/// its ends, and a track that spins a whole turn between check points (a fast
/// extrapolation, found by the property test: 24 rad/s, 2 pi every eighth of the
/// segment) matches it at every one of them; its speed does not alias.
pub(crate) fn follows_turn(track: &RotationChannel, a: f64, b: f64, rows: RotationRows) -> bool {
    if rows == RotationRows::Cubic {
        return true;
    }
    let speed = |t: f64, query: Query| track.sample(t, query).1.length();
    let fastest = speed(a, Query::Derivative)
        .max(speed(0.5 * (a + b), Query::Derivative))
        .max(speed(b, Query::DerivativeLeft));
    // NaN fails too.
    fastest * (b - a) <= LINEAR_TURN
}

/// Whether `track` tabulated on `(a, b)` holds half the bound at the check points (the
/// error between them can be larger than at them, so the refinement aims below the
/// bound the final check holds the table to), a length the runtime normalizes, and, for
/// a linear row, a turn its chord can follow ([`follows_turn`]).
fn span_holds(track: &RotationChannel, a: f64, b: f64, rows: RotationRows) -> bool {
    let layout = RowLayout {
        scalars: 0,
        rotations: 1,
        rows,
    };
    let mut row = vec![0f32; layout.len()];
    tabulate(&mut row, layout, 0, track, (a, b));
    near_unit(&row, layout, 0)
        && CHECK_AT.iter().all(|u| {
            let t = a + (b - a) * u;
            let got = tabulated_rotation(&row, layout, 0, hermite_weights(*u));
            // NaN (a rotation the table cannot hold) fails too.
            !(t > a && t < b) || angle_between(got, track.evaluate(t)) <= 0.5 * ROTATION_BOUND
        })
        && follows_turn(track, a, b, rows)
}

/// `knots` with a segment halved, again and again (up to [`MAX_DEPTH`] times), wherever a
/// rotation track's components are not close enough to the rows' curve: for cubic rows a
/// turn of more than about 0.3 rad in a segment or a sharp change of angular velocity,
/// for linear ones a turn of more than about 0.1 rad. Also whether every segment then
/// holds every track (what still misses is evaluated exactly: the final check).
fn refine(knots: &[f64], tracks: &[&RotationChannel], max_segments: usize, rows: RotationRows) -> (Vec<f64>, bool) {
    let mut out: Vec<f64> = Vec::with_capacity(knots.len());
    let mut all_hold = true;
    let mut pending: Vec<(f64, f64, u32)> = knots.windows(2).rev().map(|w| (w[0], w[1], 0)).collect();
    while let Some((a, b, depth)) = pending.pop() {
        let mid = 0.5 * (a + b);
        if tracks.iter().all(|t| span_holds(t, a, b, rows)) {
            out.push(a);
        } else if depth < MAX_DEPTH && mid > a && mid < b && out.len() + pending.len() < max_segments {
            pending.push((mid, b, depth + 1));
            pending.push((a, mid, depth + 1));
        } else {
            all_hold = false;
            out.push(a);
        }
    }
    out.extend(knots.last());
    (out, all_hold)
}

/// The rows and the knots (the given ones, refined) for tabulating `tracks` beside
/// `scalars` channels: `forced` if given, else the kind that reads fewer bytes a sample.
/// Linear rows read about half a cubic row's bytes (less for fewer than eight tracks,
/// whose cubic block is padded to eight); they are chosen when their refinement holds
/// every track and the table stays within twice the cubic one's bytes (so keys at capture
/// rates, where a linear segment per key already holds, take them).
pub(crate) fn choose(
    knots: Vec<f64>,
    tracks: &[&RotationChannel],
    scalars: usize,
    rotations: usize,
    max_segments: usize,
    forced: Option<RotationRows>,
) -> (RotationRows, Vec<f64>) {
    if tracks.is_empty() {
        return (forced.unwrap_or_default(), knots);
    }
    if let Some(rows) = forced {
        return (rows, refine(&knots, tracks, max_segments, rows).0);
    }
    let row_len = |rows: RotationRows| {
        RowLayout {
            scalars,
            rotations,
            rows,
        }
        .len()
    };
    let bytes = |knots: &[f64], rows: RotationRows| knots.len().saturating_sub(1) * row_len(rows);
    let (cubic, _) = refine(&knots, tracks, max_segments, RotationRows::Cubic);
    let budget = 2 * bytes(&cubic, RotationRows::Cubic);
    let linear_segments = (budget / row_len(RotationRows::Linear).max(1)).min(max_segments);
    let (linear, holds) = refine(&knots, tracks, linear_segments, RotationRows::Linear);
    if holds && bytes(&linear, RotationRows::Linear) <= budget {
        (RotationRows::Linear, linear)
    } else {
        (RotationRows::Cubic, cubic)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Deterministic unit quaternions, `w x y z`.
    fn quaternions(count: usize) -> Vec<[f64; 4]> {
        let mut units = crate::test_units::units(7);
        let mut next = move || units() - 0.5;
        (0..count)
            .map(|_| {
                let q = [next(), next(), next(), next()];
                let n = length_squared(q).sqrt();
                q.map(|c| c / n)
            })
            .collect()
    }

    #[test]
    fn ends_round_to_the_nearest_unit_neighbour() {
        let mut plain_worst: f64 = 0.0;
        for q in quaternions(2000) {
            let rounded = q.map(|c| c as f32);
            let near = nearest_unit([0.0; 4], rounded);
            let (plain, nearer) = (
                (length_squared(widen(rounded)) - 1.0).abs(),
                (length_squared(widen(near)) - 1.0).abs(),
            );
            plain_worst = plain_worst.max(plain);
            assert!(
                nearer <= plain && nearer <= rotation_lanes::END_UNIT,
                "{q:?}: {nearer} vs {plain}"
            );
            // At most two steps a component (one a pass): the rotation is the same to 1e-7.
            for (a, b) in near.iter().zip(rounded) {
                assert!(
                    (a - b).abs() <= 2.0 * f32::EPSILON * b.abs().max(f32::MIN_POSITIVE),
                    "{a} vs {b}"
                );
            }
        }
        // Plain rounding is within the bound too (so the check never fails a real track),
        // and the search does better than it.
        assert!(plain_worst <= rotation_lanes::END_UNIT, "{plain_worst}");
    }

    #[test]
    fn a_linear_row_is_normalized_only_when_its_ends_and_chord_hold() {
        let layout = RowLayout {
            scalars: 1,
            rotations: 3,
            rows: RotationRows::Linear,
        };
        let turn = |angle: f64| {
            RotationChannel::new(vec![0.0, 1.0], vec![DQuat::IDENTITY, DQuat::from_rotation_y(angle)]).unwrap()
        };
        let mut row = vec![0f32; layout.len()];
        tabulate(&mut row, layout, 2, &turn(0.1), (0.0, 1.0));
        assert!(near_unit(&row, layout, 2));
        // A stale chord, an end off unit, a chord too long for the series: each refused.
        let mut stale = row.clone();
        stale[layout.chord_slot(2)] *= 1.01;
        assert!(!near_unit(&stale, layout, 2));
        let mut off = row.clone();
        off[layout.slot(2, 0, 0)] *= 1.0 + 1e-6;
        assert!(!near_unit(&off, layout, 2));
        let mut long = vec![0f32; layout.len()];
        tabulate(&mut long, layout, 2, &turn(0.6), (0.0, 1.0));
        assert!(
            !near_unit(&long, layout, 2),
            "chord squared {}",
            long[layout.chord_slot(2)]
        );
    }
}
