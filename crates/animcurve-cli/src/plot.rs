//! PNG plots of channels: the curve, its keys, tangent handles, and the extrapolated
//! parts drawn dashed, one panel per channel (a graph editor on paper).

use std::path::Path;
use std::sync::Once;

use animcurve::Channel;
use plotters::prelude::*;

/// Samples per span when drawing; spans are cubic, so this is smooth at any zoom a PNG has.
const SAMPLES_PER_SPAN: usize = 48;

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The font ships inside the binary so plots work on machines without fonts.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular());
    });
}

/// The largest magnitude a plot axis may reach. Past it, plotters' tick arithmetic
/// overflows and never ends; a value beyond it is refused with this number in the message.
pub const MAX_DRAWN: f64 = 1e150;

/// The padded axis `lo .. hi` for finite data in `lo .. hi` (`pad` of its width on each
/// side), widened when it is a single value, or refused when it cannot be drawn (nothing
/// finite, or past [`MAX_DRAWN`]).
fn axis(lo: f64, hi: f64, pad: f64, what: &str) -> Result<(f64, f64), String> {
    if lo.is_nan() || hi.is_nan() || lo > hi {
        return Err(format!("no finite {what} to draw"));
    }
    if lo < -MAX_DRAWN || hi > MAX_DRAWN {
        return Err(format!(
            "{what} reach {}, past the +-{} a plot can draw",
            animcurve::format_f64(if lo < -MAX_DRAWN { lo } else { hi }),
            animcurve::format_f64(MAX_DRAWN)
        ));
    }
    // A flat curve still gets an axis: a width relative to its size, so that 1e20 + 0.5
    // is not 1e20 again.
    let least = 1e-9f64.max(lo.abs().max(hi.abs()) * 1e-9);
    let (lo, hi) = if hi - lo < least {
        let half = 0.5f64.max(lo.abs().max(hi.abs()) * 1e-6);
        (lo - half, hi + half)
    } else {
        (lo, hi)
    };
    let p = pad * (hi - lo);
    Ok((lo - p, hi + p))
}

/// The smallest and largest finite number of `values` (`(inf, -inf)` when none is).
fn finite_bounds(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| (a.min(y), b.max(y)))
}

/// A curve cut where it is not finite, so only drawable pieces reach plotters.
fn finite_pieces(points: Vec<(f64, f64)>) -> Vec<Vec<(f64, f64)>> {
    let mut pieces = vec![Vec::new()];
    for p in points {
        if p.0.is_finite() && p.1.is_finite() {
            if let Some(last) = pieces.last_mut() {
                last.push(p);
            }
        } else if pieces.last().is_some_and(|l| !l.is_empty()) {
            pieces.push(Vec::new());
        }
    }
    pieces.retain(|p| !p.is_empty());
    pieces
}

/// Render with `draw` into a temporary PNG beside `path`, then rename it over `path`, so a
/// failure (a full disk) leaves an existing picture whole.
fn save_png(path: &Path, draw: impl FnOnce(&Path) -> Result<(), String>) -> Result<(), String> {
    let mut refused = None;
    let saved = animcurve_io::write_atomic_with(path, |tmp| {
        draw(tmp).map_err(|e| {
            refused = Some(e);
            std::io::Error::other("not drawn")
        })
    });
    match (refused, saved) {
        (Some(why), _) => Err(format!("{why}; nothing was written")),
        (None, Err(e)) => Err(e.to_string()),
        (None, Ok(())) => Ok(()),
    }
}

/// Points of the curve over `[t0, t1]`, with vertical segments at jumps and step ends.
fn curve_points(ch: &Channel, t0: f64, t1: f64, samples: usize) -> Vec<(f64, f64)> {
    let mut times: Vec<f64> = (0..=samples)
        .map(|i| t0 + (t1 - t0) * i as f64 / samples as f64)
        .collect();
    times.extend(ch.keys().iter().map(|k| k.time).filter(|&t| t > t0 && t < t1));
    times.sort_by(f64::total_cmp);
    times.dedup();
    let mut points = Vec::with_capacity(times.len() * 2);
    for t in times {
        let left = ch.evaluate_left(t);
        let right = ch.evaluate(t);
        if left != right && t > t0 {
            points.push((t, left));
        }
        points.push((t, right));
    }
    points
}

/// Draw one panel per channel into a PNG at `path`.
pub fn plot_channels(path: &Path, title: &str, channels: &[(&str, &Channel)]) -> Result<(), String> {
    save_png(path, |path| draw_channels(path, title, channels))
}

fn draw_channels(path: &Path, title: &str, channels: &[(&str, &Channel)]) -> Result<(), String> {
    register_font();
    let panel_height = 230u32;
    let height = 60 + panel_height * channels.len().max(1) as u32;
    let root = BitMapBackend::new(path, (1200, height)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let (header, body) = root.split_vertically(60);
    header.titled(title, ("sans-serif", 24)).map_err(|e| e.to_string())?;
    let panels = body.split_evenly((channels.len().max(1), 1));
    for ((name, ch), area) in channels.iter().zip(panels.iter()) {
        draw_panel(area, name, ch).map_err(|e| e.to_string())?;
    }
    root.present().map_err(|e| e.to_string())?;
    Ok(())
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

fn draw_panel(area: &Area<'_>, name: &str, ch: &Channel) -> Result<(), Box<dyn std::error::Error>> {
    let (k0, k1) = ch.key_range().unwrap_or((0.0, 1.0));
    axis(k0, k1, 0.0, "key times")?;
    let period = if k1 > k0 { k1 - k0 } else { 1.0 };
    // Show two periods of extrapolation on each side.
    let (v0, v1) = (k0 - 1.0 * period, k1 + 2.0 * period);
    let n_spans = ch.len().max(1) * 3;
    let before = curve_points(ch, v0, k0, SAMPLES_PER_SPAN * n_spans);
    let inside = curve_points(ch, k0, k1, SAMPLES_PER_SPAN * n_spans);
    let after = curve_points(ch, k1, v1, SAMPLES_PER_SPAN * n_spans * 2);
    let (lo, hi) = finite_bounds(before.iter().chain(&inside).chain(&after).map(|p| p.1));
    let (lo, hi) = axis(lo, hi, 0.08, "values")?;
    let caption = format!(
        "{name}: {}, before {}, after {}",
        animcurve::format::counted(ch.len(), "key"),
        ch.before().name(),
        ch.after().name()
    );
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 16))
        .margin(8)
        .x_label_area_size(28)
        .y_label_area_size(60)
        .build_cartesian_2d(v0..v1, lo..hi)?;
    chart
        .configure_mesh()
        .light_line_style(RGBColor(235, 235, 235))
        .x_desc("time (s)")
        .label_style(("sans-serif", 12))
        .draw()?;
    let curve = RGBColor(31, 119, 180);
    let extrap = RGBColor(120, 160, 200);
    for piece in finite_pieces(inside) {
        chart.draw_series(LineSeries::new(piece, curve.stroke_width(2)))?;
    }
    for piece in finite_pieces(before).into_iter().chain(finite_pieces(after)) {
        chart.draw_series(DashedLineSeries::new(piece, 6, 4, extrap.stroke_width(2)))?;
    }
    // Tangent handles: a third of the neighbouring span, as graph editors draw them.
    let handle = RGBColor(214, 39, 40);
    let keys = ch.keys();
    for (i, k) in keys.iter().enumerate() {
        let span_before = i.checked_sub(1).map(|p| k.time - keys[p].time).filter(|d| *d > 0.0);
        let span_after = keys.get(i + 1).map(|n| n.time - k.time).filter(|d| *d > 0.0);
        let mut ends = Vec::new();
        if let Some(d) = span_before.or(span_after) {
            ends.push((k.time - d / 3.0, k.value - k.tangent_in * d / 3.0));
        }
        if k.rule_out != animcurve::TangentRule::Step {
            if let Some(d) = span_after.or(span_before) {
                ends.push((k.time + d / 3.0, k.value + k.tangent_out * d / 3.0));
            }
        }
        for end in ends {
            chart.draw_series(LineSeries::new([(k.time, k.value), end], handle.stroke_width(1)))?;
            chart.draw_series([Circle::new(end, 3, handle.stroke_width(1))])?;
        }
    }
    chart.draw_series(keys.iter().map(|k| Circle::new((k.time, k.value), 5, BLACK.filled())))?;
    Ok(())
}

/// A contact sheet: `frames` stick figures of `skeleton` posed at `times`, side view
/// (z forward to the right, y up), each cell centred on the root.
pub fn contact_sheet(
    path: &Path,
    title: &str,
    skeleton: &animcurve::skeleton::Skeleton,
    poses: &[(f64, Vec<[f64; 3]>)],
) -> Result<(), String> {
    save_png(path, |path| draw_contact_sheet(path, title, skeleton, poses))
}

fn draw_contact_sheet(
    path: &Path,
    title: &str,
    skeleton: &animcurve::skeleton::Skeleton,
    poses: &[(f64, Vec<[f64; 3]>)],
) -> Result<(), String> {
    register_font();
    let columns = 6usize;
    let rows = poses.len().div_ceil(columns).max(1);
    let (cell_w, cell_h) = (200i32, 260i32);
    let root = BitMapBackend::new(path, (cell_w as u32 * columns as u32, 50 + cell_h as u32 * rows as u32))
        .into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let (header, body) = root.split_vertically(50);
    header.titled(title, ("sans-serif", 22)).map_err(|e| e.to_string())?;
    // One scale for every cell: the tallest pose fills the cell, the widest fits it.
    let fold_max = |f: &dyn Fn(&[f64; 3], &[f64; 3]) -> f64| {
        poses
            .iter()
            .flat_map(|(_, p)| p.iter().map(|q| f(q, &p[0])))
            .fold(0.1f64, f64::max)
    };
    let tall = fold_max(&|q, _| q[1]);
    let wide = fold_max(&|q, r| (q[2] - r[2]).abs());
    let scale = (0.85 * (cell_h - 60) as f64 / tall).min(0.45 * cell_w as f64 / wide);
    // Left limbs orange, right limbs blue, the rest grey, so a side view tells them apart.
    let bone_style = |name: &str| {
        let colour = if name.ends_with("_l") || name.contains("left") {
            RGBColor(230, 120, 20)
        } else if name.ends_with("_r") || name.contains("right") {
            RGBColor(31, 119, 180)
        } else {
            RGBColor(90, 90, 90)
        };
        ShapeStyle::from(&colour).stroke_width(3)
    };
    for (k, (t, p)) in poses.iter().enumerate() {
        let (cx, cy) = ((k % columns) as i32 * cell_w, (k / columns) as i32 * cell_h);
        let ground = cy + cell_h - 30;
        let to_px = |q: &[f64; 3]| {
            (
                cx + cell_w / 2 + ((q[2] - p[0][2]) * scale) as i32,
                ground - (q[1] * scale) as i32,
            )
        };
        let cell = &body;
        cell.draw(&PathElement::new(
            vec![(cx + 10, ground), (cx + cell_w - 10, ground)],
            ShapeStyle::from(&RGBColor(180, 180, 180)).stroke_width(1),
        ))
        .map_err(|e| e.to_string())?;
        for (j, joint) in skeleton.joints().iter().enumerate() {
            if let Some(parent) = joint.parent {
                cell.draw(&PathElement::new(
                    vec![to_px(&p[parent]), to_px(&p[j])],
                    bone_style(&joint.name),
                ))
                .map_err(|e| e.to_string())?;
            }
            cell.draw(&Circle::new(to_px(&p[j]), 3, BLACK.filled()))
                .map_err(|e| e.to_string())?;
        }
        cell.draw(&Text::new(
            format!("frame {k}  t = {t:.3} s"),
            (cx + 8, cy + 6),
            ("sans-serif", 14),
        ))
        .map_err(|e| e.to_string())?;
    }
    root.present().map_err(|e| e.to_string())?;
    Ok(())
}

/// One channel of any kind over its key range (plus a little on each side), with its keys
/// and tangent handles when it has keys, over optional samples drawn as dots.
pub fn plot_any(
    path: &Path,
    title: &str,
    ch: &animcurve::AnyChannel,
    samples: Option<&[(f64, f64)]>,
) -> Result<(), String> {
    save_png(path, |path| draw_any(path, title, ch, samples))
}

fn draw_any(
    path: &Path,
    title: &str,
    ch: &animcurve::AnyChannel,
    samples: Option<&[(f64, f64)]>,
) -> Result<(), String> {
    register_font();
    let (k0, k1) = ch
        .key_range()
        .or_else(|| samples.and_then(|s| Some((s.first()?.0, s.last()?.0))))
        .unwrap_or((0.0, 1.0));
    let (v0, v1) = axis(k0, k1, 0.05, "times")?;
    let n = 2000;
    let curve: Vec<(f64, f64)> = (0..=n)
        .map(|i| v0 + (v1 - v0) * i as f64 / n as f64)
        .map(|t| (t, ch.evaluate(t)))
        .collect();
    let samples: Option<Vec<(f64, f64)>> = samples.map(|s| {
        s.iter()
            .copied()
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .collect()
    });
    let ys = curve.iter().map(|p| p.1).chain(samples.iter().flatten().map(|p| p.1));
    let (lo, hi) = finite_bounds(ys);
    let (lo, hi) = axis(lo, hi, 0.06, "values")?;
    one_chart(path, title, (v0, v1), (lo, hi), |chart| {
        if let Some(s) = &samples {
            chart
                .draw_series(s.iter().map(|&p| Circle::new(p, 2, RGBColor(150, 150, 150).filled())))
                .map_err(|e| e.to_string())?
                .label("samples")
                .legend(|(x, y)| Circle::new((x + 10, y), 3, RGBColor(150, 150, 150).filled()));
        }
        draw_curve(chart, curve, RGBColor(31, 119, 180), ch.kind().to_string())?;
        if let Some(k) = ch.as_keyframe() {
            chart
                .draw_series(
                    k.keys()
                        .iter()
                        .filter(|k| k.time >= v0 && k.time <= v1)
                        .map(|k| Circle::new((k.time, k.value), 4, BLACK.filled())),
                )
                .map_err(|e| e.to_string())?;
        }
        Ok(())
    })
}

/// The chart of one panel: times along, values up.
type Chart<'a, 'b> = ChartContext<
    'a,
    BitMapBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// A 1400 x 600 picture of one chart over `times` x `values`: its caption and grid, what
/// `draw` puts in it, then the legend of what was labelled.
fn one_chart(
    path: &Path,
    title: &str,
    times: (f64, f64),
    values: (f64, f64),
    draw: impl FnOnce(&mut Chart<'_, '_>) -> Result<(), String>,
) -> Result<(), String> {
    let root = BitMapBackend::new(path, (1400, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(70)
        .build_cartesian_2d(times.0..times.1, values.0..values.1)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .light_line_style(RGBColor(235, 235, 235))
        .x_desc("time (s)")
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(|e| e.to_string())?;
    draw(&mut chart)?;
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())?;
    Ok(())
}

/// `points` as a line in `color`, cut where they are not finite, labelled once.
fn draw_curve(
    chart: &mut Chart<'_, '_>,
    points: Vec<(f64, f64)>,
    color: RGBColor,
    label: String,
) -> Result<(), String> {
    for (i, piece) in finite_pieces(points).into_iter().enumerate() {
        let series = chart
            .draw_series(LineSeries::new(piece, color.stroke_width(2)))
            .map_err(|e| e.to_string())?;
        if i == 0 {
            series
                .label(label.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
        }
    }
    Ok(())
}

/// How a rotation track is drawn: its quaternion's four components, or Euler angles.
#[derive(Debug, Clone, Copy)]
pub enum RotationView {
    /// `w x y z`, each on -1..1.
    Quaternion,
    /// Angles in degrees of this order, unrolled along the curve (each sample the
    /// equivalent triple nearest the one before, as `euler-filter` does) so a turn past
    /// 180 degrees reads as one line, not a jump.
    Euler(animcurve::rotation::EulerOrder),
}

/// Samples drawn across a rotation track's time axis (key times are added to them).
const ROTATION_SAMPLES: usize = 2000;

/// One rotation track over its key range (plus a little on each side, drawn from the
/// track's extrapolation), as `view` says, with a dot on each curve at each key.
pub fn plot_rotation(
    path: &Path,
    title: &str,
    track: &animcurve::rotation::RotationChannel,
    view: RotationView,
) -> Result<(), String> {
    save_png(path, |path| draw_rotation(path, title, track, view))
}

/// The curves of [`plot_rotation`]: (label, colour, points, key points) per component.
type Component = (String, RGBColor, Vec<(f64, f64)>, Vec<(f64, f64)>);

/// w in grey; x, y, z (a quaternion's or an Euler order's axes) in the red, green, blue
/// that 3D tools give those axes.
fn component_color(component: char) -> RGBColor {
    match component.to_ascii_lowercase() {
        'x' => RGBColor(214, 39, 40),
        'y' => RGBColor(44, 160, 44),
        'z' => RGBColor(31, 119, 180),
        _ => RGBColor(90, 90, 90),
    }
}

fn rotation_components(
    track: &animcurve::rotation::RotationChannel,
    v0: f64,
    v1: f64,
    view: RotationView,
) -> Vec<Component> {
    let mut times: Vec<f64> = (0..=ROTATION_SAMPLES)
        .map(|i| v0 + (v1 - v0) * i as f64 / ROTATION_SAMPLES as f64)
        .chain(track.times().iter().copied())
        .collect();
    times.sort_by(f64::total_cmp);
    times.dedup();
    let quats: Vec<_> = times.iter().map(|&t| track.evaluate(t)).collect();
    let (labels, values): (Vec<(String, char)>, Vec<[f64; 4]>) = match view {
        RotationView::Quaternion => (
            "wxyz".chars().map(|c| (c.to_string(), c)).collect(),
            quats.iter().map(|&q| animcurve::rotation::wxyz(q)).collect(),
        ),
        RotationView::Euler(order) => {
            let mut angles: Vec<[f64; 3]> = quats
                .iter()
                .map(|&q| animcurve::rotation::quat_to_euler(q, order).map(f64::to_degrees))
                .collect();
            animcurve::rotation::euler_filter_in(&mut angles, 180.0);
            let axes = order.to_string();
            let labels = axes.chars().map(|a| (format!("{a} (deg)"), a)).collect();
            (labels, angles.iter().map(|a| [a[0], a[1], a[2], f64::NAN]).collect())
        }
    };
    labels
        .into_iter()
        .enumerate()
        .map(|(c, (label, axis))| {
            let points: Vec<(f64, f64)> = times.iter().zip(&values).map(|(&t, v)| (t, v[c])).collect();
            let keys = points
                .iter()
                .filter(|p| track.times().binary_search_by(|k| k.total_cmp(&p.0)).is_ok())
                .copied()
                .collect();
            (label, component_color(axis), points, keys)
        })
        .collect()
}

fn draw_rotation(
    path: &Path,
    title: &str,
    track: &animcurve::rotation::RotationChannel,
    view: RotationView,
) -> Result<(), String> {
    register_font();
    let (k0, k1) = track.key_range().unwrap_or((0.0, 1.0));
    let (v0, v1) = axis(k0, k1, 0.05, "times")?;
    let components = rotation_components(track, v0, v1, view);
    let (lo, hi) = finite_bounds(components.iter().flat_map(|c| c.2.iter().map(|p| p.1)));
    let (lo, hi) = axis(lo, hi, 0.06, "values")?;
    one_chart(path, title, (v0, v1), (lo, hi), |chart| {
        for (label, color, points, keys) in components {
            draw_curve(chart, points, color, label)?;
            chart
                .draw_series(keys.into_iter().map(|p| Circle::new(p, 4, color.filled())))
                .map_err(|e| e.to_string())?;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use animcurve::rotation::{euler_to_quat, RotationChannel};

    /// A turn about Z of 170 degrees a second, keyed at 0, 170 and 340 degrees (slerp
    /// between keys turns at a constant rate).
    fn spin() -> RotationChannel {
        let about_z = |deg: f64| euler_to_quat([0.0, 0.0, deg.to_radians()], "XYZ".parse().unwrap());
        RotationChannel::new(vec![0.0, 1.0, 2.0], vec![about_z(0.0), about_z(170.0), about_z(340.0)]).unwrap()
    }

    #[test]
    fn euler_angles_are_unrolled_along_the_curve_with_a_dot_at_each_key() {
        let view = RotationView::Euler("XYZ".parse().unwrap());
        let components = rotation_components(&spin(), 0.0, 2.0, view);
        let labels: Vec<&str> = components.iter().map(|c| c.0.as_str()).collect();
        assert_eq!(labels, ["X (deg)", "Y (deg)", "Z (deg)"]);
        for (_, _, points, keys) in &components[..2] {
            assert!(points.iter().all(|p| p.1.abs() < 1e-9), "X and Y stay 0");
            assert_eq!(keys.len(), 3);
        }
        // Z reads 170 t throughout: past 180 it goes on to 340, not back to -20.
        let (_, _, points, keys) = &components[2];
        assert_eq!(
            points.len(),
            ROTATION_SAMPLES + 1,
            "key times on the grid are not drawn twice"
        );
        for &(t, z) in points {
            assert!((z - 170.0 * t).abs() < 1e-9, "t={t}: {z}");
        }
        let key_angles: Vec<f64> = keys.iter().map(|k| k.1).collect();
        assert!(
            key_angles
                .iter()
                .zip([0.0, 170.0, 340.0])
                .all(|(a, b)| (a - b).abs() < 1e-9),
            "{key_angles:?}"
        );
    }

    #[test]
    fn quaternion_components_are_w_x_y_z_in_their_axis_colours() {
        let components = rotation_components(&spin(), -0.5, 2.5, RotationView::Quaternion);
        let labels: Vec<&str> = components.iter().map(|c| c.0.as_str()).collect();
        assert_eq!(labels, ["w", "x", "y", "z"]);
        assert_eq!(components[3].1, RGBColor(31, 119, 180));
        let (_, _, w, _) = &components[0];
        let (_, _, z, _) = &components[3];
        for (&(t, w), &(_, z)) in w.iter().zip(z) {
            // Held before the first key and after the last (constant extrapolation).
            let half = (170.0 * t.clamp(0.0, 2.0)).to_radians() / 2.0;
            assert!(
                (w - half.cos()).abs() < 1e-9 && (z - half.sin()).abs() < 1e-9,
                "t={t}: {w} {z}"
            );
        }
    }
}
