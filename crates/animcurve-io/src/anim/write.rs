//! Writing `.anim` text: the course's layout, with version 2's additions only where a
//! file needs them.

use animcurve::channel::AntiRegression;
use animcurve::{format::write_f64, TangentRule};

use super::{rotations, AnimFile, VERSION};

fn tangent_word(out: &mut String, rule: TangentRule, slope: f64) {
    if rule == TangentRule::Fixed {
        write_f64(out, slope);
    } else {
        out.push_str(rule.name());
    }
}

/// The `.anim` text for `anim`, with shortest round-trip numbers.
pub fn to_string(anim: &AnimFile) -> String {
    let mut out = String::from("animation {\n");
    if anim.needs_version_2() {
        out.push_str(&format!("  version {VERSION}\n"));
    }
    let range = anim.play_range();
    out.push_str("  range ");
    write_f64(&mut out, range.0);
    out.push(' ');
    write_f64(&mut out, range.1);
    out.push_str(&format!("\n  numchannels {}\n", anim.channels.len()));
    for (name, time) in &anim.markers {
        out.push_str(&format!("  marker {name} "));
        write_f64(&mut out, *time);
        out.push('\n');
    }
    for (i, ch) in anim.channels.iter().enumerate() {
        out.push_str(&format!("  channel {i} {{\n"));
        if let Some(name) = anim.names.get(i).filter(|n| !n.is_empty()) {
            out.push_str(&format!("    name {name}\n"));
        }
        out.push_str(&format!("    extrapolate {} {}\n", ch.before(), ch.after()));
        if ch.loop_tangents() {
            out.push_str("    tangents loop\n");
        }
        if ch.anti_regression() != AntiRegression::default() {
            out.push_str(&format!("    anti_regression {}\n", ch.anti_regression().name()));
        }
        out.push_str(&format!("    keys {} {{\n", ch.len()));
        for k in ch.keys() {
            out.push_str("      ");
            write_f64(&mut out, k.time);
            out.push(' ');
            write_f64(&mut out, k.value);
            out.push(' ');
            tangent_word(&mut out, k.rule_in, k.tangent_in);
            out.push(' ');
            tangent_word(&mut out, k.rule_out, k.tangent_out);
            if k.is_weighted() {
                out.push_str(" weights");
                for w in [k.weight_in, k.weight_out] {
                    out.push(' ');
                    match w {
                        Some(w) => write_f64(&mut out, w),
                        None => out.push('-'),
                    }
                }
            }
            out.push('\n');
        }
        out.push_str("    }\n  }\n");
    }
    if !anim.rotations.is_empty() {
        out.push_str(&format!("  numrotations {}\n", anim.rotations.len()));
        for r in &anim.rotations {
            rotations::write_rotation(&mut out, r);
        }
    }
    out.push_str("}\n");
    out
}
