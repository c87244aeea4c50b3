//! Blender's automatic handles for F-curves (`AUTO` and `AUTO_CLAMPED`), as the rules
//! `blender_auto` and `blender_auto_clamped`.
//!
//! Written from Blender's `calchandleNurb_intern` (blenkernel `curve.cc`) and
//! `BKE_fcurve_handles_recalc_ex` (`fcurve.cc`) with F-curve smoothing "None", Blender's
//! default. Unlike the Hermite rules these set a handle *length* too: Blender's auto
//! handles reach `dx / 2.5614` of each span in time (not the Hermite's third), capped at
//! five times the other side's span, so a channel with these rules is a weighted one and
//! plays Blender's curve, not the `mean` rule's Hermite with the same slope.

/// A key's place: (time, value).
type Point = (f64, f64);

/// The handle length as a fraction of the span, Blender's constant.
const REACH: f64 = 2.5614;

/// One key's handles as Blender computes them: slopes and time extents, per side.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Handles {
    pub slope_in: f64,
    pub slope_out: f64,
    pub weight_in: f64,
    pub weight_out: f64,
}

/// Blender's auto handles for the key at `key` between `prev` and `next` (None at a
/// channel end or a jump; an end key across a looping seam gets the copy's key).
/// `flat_end`: the key ends the channel on a side whose extrapolation holds the value
/// (Blender flattens both handles of such a key, its ease in and out). `clamped`:
/// `AUTO_CLAMPED`, flat at extremes and no handle beyond its neighbour's value.
/// None for a key alone.
pub(super) fn handles(
    prev: Option<Point>,
    key: Point,
    next: Option<Point>,
    clamped: bool,
    flat_end: bool,
) -> Option<Handles> {
    let (t, v) = key;
    let mirror = |(pt, pv): Point| (2.0 * t - pt, 2.0 * v - pv);
    let (p1, p3) = match (prev, next) {
        (None, None) => return None,
        (Some(p), None) => (p, mirror(p)),
        (None, Some(n)) => (mirror(n), n),
        (Some(p), Some(n)) => (p, n),
    };
    let (dx_a, dx_b) = (t - p1.0, p3.0 - t);
    // The direction: the sum of the two unit-time secant vectors, (2, s_a + s_b).
    let slope = 0.5 * ((v - p1.1) / dx_a + (p3.1 - v) / dx_b);
    let weight_in = dx_a.min(5.0 * dx_b) / REACH;
    let weight_out = dx_b.min(5.0 * dx_a) / REACH;
    let mut h = Handles {
        slope_in: slope,
        slope_out: slope,
        weight_in,
        weight_out,
    };
    if flat_end {
        h.slope_in = 0.0;
        h.slope_out = 0.0;
        return Some(h);
    }
    if let (true, Some(p), Some(n)) = (clamped, prev, next) {
        let (rise_before, rise_after) = (p.1 - v, n.1 - v);
        if (rise_before <= 0.0 && rise_after <= 0.0) || (rise_before >= 0.0 && rise_after >= 0.0) {
            // An extreme (or a level neighbour): horizontal.
            h.slope_in = 0.0;
            h.slope_out = 0.0;
        } else {
            // No handle beyond its neighbour's value; the other side then aligns to the
            // clamped one (the incoming side first, as Blender checks it first).
            let (in_y, out_y) = (v - slope * weight_in, v + slope * weight_out);
            let rising = rise_before <= 0.0;
            let in_past = if rising { p.1 > in_y } else { p.1 < in_y };
            let out_past = if rising { n.1 < out_y } else { n.1 > out_y };
            if in_past {
                h.slope_in = (v - p.1) / weight_in;
                h.slope_out = h.slope_in;
            } else if out_past {
                h.slope_out = (n.1 - v) / weight_out;
                h.slope_in = h.slope_out;
            }
        }
    }
    Some(h)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn auto_is_the_mean_slope_with_handles_past_a_third() {
        // Secants 1 and 3 around (1, 1): slope 2, handles 1/2.5614 and 2/2.5614 long.
        let h = handles(Some((0.0, 0.0)), (1.0, 1.0), Some((3.0, 7.0)), false, false).unwrap();
        assert_eq!((h.slope_in, h.slope_out), (2.0, 2.0));
        assert_eq!((h.weight_in, h.weight_out), (1.0 / 2.5614, 2.0 / 2.5614));
    }

    #[test]
    fn a_long_span_is_capped_at_five_times_the_short_one() {
        let h = handles(Some((0.0, 0.0)), (1.0, 0.0), Some((11.0, 0.0)), false, false).unwrap();
        assert_eq!(h.weight_out, 5.0 / 2.5614);
    }

    #[test]
    fn clamped_is_flat_at_an_extreme_and_keeps_handles_within_neighbours() {
        let peak = handles(Some((0.0, 0.0)), (1.0, 1.0), Some((2.0, 0.5)), true, false).unwrap();
        assert_eq!((peak.slope_in, peak.slope_out), (0.0, 0.0));
        // Secants 0.1 and 10: mean 5.05 would put the incoming handle below the previous
        // key's value (1 - 5.05 / 2.5614 < 0.9); clamped, it ends at 0.9 and the outgoing
        // side aligns to it.
        let h = handles(Some((0.0, 0.9)), (1.0, 1.0), Some((2.0, 11.0)), true, false).unwrap();
        let expected = 0.1 / (1.0 / 2.5614);
        assert!((h.slope_in - expected).abs() < 1e-15 && h.slope_out == h.slope_in);
    }

    #[test]
    fn ends_mirror_the_one_span_or_are_flat() {
        let free = handles(None, (0.0, 0.0), Some((2.0, 1.0)), false, false).unwrap();
        assert_eq!(
            (free.slope_in, free.slope_out, free.weight_in),
            (0.5, 0.5, 2.0 / 2.5614)
        );
        let eased = handles(None, (0.0, 0.0), Some((2.0, 1.0)), false, true).unwrap();
        assert_eq!((eased.slope_in, eased.slope_out), (0.0, 0.0));
        assert_eq!(handles(None, (0.0, 0.0), None, false, false), None);
    }
}
