//! Anti-regression: when a weighted span's handles fold it back in time (outside the
//! limit ellipse, as OpenUSD's regression notes derive it), and the modes that shorten
//! them (OpenUSD's none, contain, keep ratio and keep start).

/// How far the anti-regression fix lands inside the limit, and how far inside the limit a
/// pair must be to count as fixed (OpenUSD's write and read paddings), in span lengths.
const WRITE_PADDING: f64 = 1e-5;
const READ_PADDING: f64 = 1e-6;

/// Whether handle lengths `l0`, `l1` (fractions of the span) fold the curve back in time:
/// outside the square where both are contained, and outside the ellipse
/// `l0^2 + l1^2 + l0 l1 - 2 l0 - 2 l1 + 1 = 0` on which `x'(u)` has a double root (a
/// single vertical, the limit), as OpenUSD's regression notes derive it.
pub fn is_regressive(l0: f64, l1: f64) -> bool {
    if l0 <= 1.0 && l1 <= 1.0 {
        return false;
    }
    let (a, b) = (l0 + READ_PADDING, l1 + READ_PADDING);
    a * a + b * b - 2.0 * (a + b) + a * b + 1.0 > 0.0
}

/// Regressive handle lengths shortened along their ratio to the limit ellipse (OpenUSD's
/// "keep ratio", the mode its evaluation applies, so a regressive file plays the same
/// here and there); other lengths unchanged.
pub(super) fn keep_ratio(l0: f64, l1: f64) -> (f64, f64) {
    if !is_regressive(l0, l1) {
        return (l0, l1);
    }
    if l0 < READ_PADDING {
        return (l0, 1.0 - WRITE_PADDING);
    }
    if l1 < READ_PADDING {
        return (1.0 - WRITE_PADDING, l1);
    }
    // The line of constant ratio through the origin meets the ellipse here (the longer
    // of its two crossings).
    let ratio = l0 / l1;
    let end = (ratio.sqrt() + ratio + 1.0) / (ratio * ratio + ratio + 1.0);
    // A length is never negative (a nearly zero one minus the padding would be).
    ((ratio * end - WRITE_PADDING).max(0.0), (end - WRITE_PADDING).max(0.0))
}

/// How a channel keeps its weighted handles from folding a span back in time when keys
/// are authored or edited (OpenUSD's authoring modes; whatever the mode, evaluation
/// shortens what is still regressive by [`AntiRegression::KeepRatio`], as OpenUSD's does).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum AntiRegression {
    /// Store the handles as given.
    None,
    /// Hold each handle within its span (even where the pair would not fold).
    Contain,
    /// Shorten a regressive pair along their ratio to the limit (OpenUSD's default).
    #[default]
    KeepRatio,
    /// Keep the start handle (at most 4/3 of the span) and shorten the end one to the
    /// limit (Maya's behaviour).
    KeepStart,
}

impl AntiRegression {
    /// Every mode.
    pub const ALL: [AntiRegression; 4] = [
        AntiRegression::None,
        AntiRegression::Contain,
        AntiRegression::KeepRatio,
        AntiRegression::KeepStart,
    ];

    /// Its word in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            AntiRegression::None => "none",
            AntiRegression::Contain => "contain",
            AntiRegression::KeepRatio => "keep_ratio",
            AntiRegression::KeepStart => "keep_start",
        }
    }

    /// The mode a word names.
    pub fn from_name(word: &str) -> Option<AntiRegression> {
        AntiRegression::ALL.into_iter().find(|m| m.name() == word)
    }

    /// Handle lengths `(start, end)` as fractions of a span, fixed by this mode.
    pub fn adjust(self, start: f64, end: f64) -> (f64, f64) {
        match self {
            AntiRegression::None => (start, end),
            AntiRegression::Contain => (start.min(1.0), end.min(1.0)),
            AntiRegression::KeepRatio => keep_ratio(start, end),
            AntiRegression::KeepStart if is_regressive(start, end) => {
                if start >= VERTICAL_MAX {
                    (VERTICAL_MAX - WRITE_PADDING, VERTICAL_MIN - WRITE_PADDING)
                } else {
                    (start, (other_length_for_vertical(start, end) - WRITE_PADDING).max(0.0))
                }
            }
            AntiRegression::KeepStart => (start, end),
        }
    }
}

/// The error for a word that names no anti-regression mode.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("expected an anti-regression mode (none, contain, keep_ratio or keep_start), found '{0}'")]
pub struct UnknownAntiRegression(pub String);

impl std::str::FromStr for AntiRegression {
    type Err = UnknownAntiRegression;
    fn from_str(word: &str) -> Result<Self, Self::Err> {
        AntiRegression::from_name(word).ok_or_else(|| UnknownAntiRegression(word.to_string()))
    }
}

/// The longest handle on the limit ellipse, and the other one's length there.
const VERTICAL_MAX: f64 = 4.0 / 3.0;
const VERTICAL_MIN: f64 = 1.0 / 3.0;

/// Given one handle's length, the other's on the limit ellipse (of its two, the one
/// nearer `hint`).
fn other_length_for_vertical(length: f64, hint: f64) -> f64 {
    if length > VERTICAL_MAX {
        return VERTICAL_MIN;
    }
    let b = length - 2.0;
    let c = (length - 1.0) * (length - 1.0);
    let base = -b / 2.0;
    let offset = (b * b - 4.0 * c).max(0.0).sqrt() / 2.0;
    if hint > base {
        base + offset
    } else {
        base - offset
    }
}
