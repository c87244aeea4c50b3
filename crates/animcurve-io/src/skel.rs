//! The CSE169 course's `.skel` skeleton format.
//!
//! ```text
//! balljoint root {
//!   offset 0 0 0          # any order; every field optional
//!   boxmin -0.1 -0.1 -0.1
//!   boxmax 0.1 0.1 0.1
//!   rotxlimit -1 1        # radians, min max
//!   rotylimit -1 1
//!   rotzlimit -1 1
//!   pose 0 0 0
//!   balljoint child { ... }
//! }
//! ```
//! Missing fields take the course's defaults (see [`Joint::new`]). Names need not be
//! unique (the course's `dragon.skel` repeats some): joints are known by file order. LF, CRLF, bare CR
//! and `dragon.skel`'s CR CR LF line ends all read.
//!
//! ```
//! let s = animcurve_io::skel::parse("a.skel", "balljoint hip { offset 0 1 0 balljoint knee { offset 0 -0.5 0 } }").unwrap();
//! assert_eq!(s.joints()[1].name, "knee");
//! assert_eq!(s.joints()[1].parent, Some(0));
//! let e = animcurve_io::skel::parse("a.skel", "balljoint hip { ofset 0 1 0 }").unwrap_err();
//! assert_eq!(e.to_string(), "a.skel:1:17: expected a joint field (offset, boxmin, boxmax, rotxlimit, rotylimit, rotzlimit, pose), 'balljoint' or '}', found 'ofset'");
//! ```

use std::path::Path;

use animcurve::skeleton::{Joint, Skeleton};

use crate::text::{ParseError, Tokens};
use crate::{read_text, FormatError};

/// Read a `.skel` file.
pub fn load(path: impl AsRef<Path>) -> Result<Skeleton, FormatError> {
    let path = path.as_ref();
    let text = read_text(path)?;
    Ok(parse(&path.display().to_string(), &text)?)
}

/// Parse `.skel` text; `file` names it in errors.
pub fn parse(file: &str, text: &str) -> Result<Skeleton, ParseError> {
    let mut tokens = Tokens::new(file, text);
    let mut joints = Vec::new();
    tokens.expect_word("balljoint")?;
    parse_joints(&mut tokens, &mut joints)?;
    tokens.expect_end()?;
    Skeleton::new(joints).map_err(|e| {
        let mut err = tokens.error_at(None, "a valid skeleton");
        err.found = e.to_string();
        err
    })
}

fn three(tokens: &mut Tokens<'_>, what: &str) -> Result<[f64; 3], ParseError> {
    Ok([
        tokens.expect_number(&format!("the x of {what}"))?,
        tokens.expect_number(&format!("the y of {what}"))?,
        tokens.expect_number(&format!("the z of {what}"))?,
    ])
}

/// Read `name {` and open a joint under `parent`.
fn open_joint(tokens: &mut Tokens<'_>, parent: Option<usize>, joints: &mut Vec<Joint>) -> Result<usize, ParseError> {
    let name = tokens.expect_any("a joint name")?;
    if name.text == "{" || name.text == "}" {
        return Err(tokens.error_at(Some(name), "a joint name"));
    }
    tokens.expect_word("{")?;
    joints.push(Joint::new(name.text, parent));
    Ok(joints.len() - 1)
}

/// The joint tree after the first `balljoint`, read with a stack of open joints rather
/// than recursion, so any depth reads (a 20,000-deep chain once overflowed the stack).
fn parse_joints(tokens: &mut Tokens<'_>, joints: &mut Vec<Joint>) -> Result<(), ParseError> {
    let mut open = vec![open_joint(tokens, None, joints)?];
    while let Some(&index) = open.last() {
        let t = tokens.next_token();
        match t.map(|t| t.text) {
            Some("offset") => joints[index].offset = three(tokens, "offset")?,
            Some("boxmin") => joints[index].boxmin = three(tokens, "boxmin")?,
            Some("boxmax") => joints[index].boxmax = three(tokens, "boxmax")?,
            Some("pose") => joints[index].pose = three(tokens, "pose")?,
            Some(w @ ("rotxlimit" | "rotylimit" | "rotzlimit")) => {
                let axis = (w.as_bytes()[3] - b'x') as usize;
                let lo = tokens.expect_number(&format!("the minimum of {w}"))?;
                let hi = tokens.expect_number(&format!("the maximum of {w}"))?;
                joints[index].limits[axis] = (lo, hi);
            }
            Some("balljoint") => open.push(open_joint(tokens, Some(index), joints)?),
            Some("}") => {
                open.pop();
            }
            _ => {
                return Err(tokens.error_at(
                    t,
                    "a joint field (offset, boxmin, boxmax, rotxlimit, rotylimit, rotzlimit, pose), 'balljoint' or '}'",
                ))
            }
        }
    }
    Ok(())
}
