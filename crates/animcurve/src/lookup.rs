//! What a look-up refuses: an index past the end, a name the clip does not have. One
//! sentence each for every front end (C, JavaScript, Python), which prefix the argument's
//! name (`index: expected a key index below 3, found 7`).

/// An index at or past the end of what it indexes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("expected {} {what} index below {len}, found {index}", article(what))]
pub struct IndexBeyond {
    /// What is indexed ("key", "channel", "rotation track"...).
    pub what: &'static str,
    /// How many there are.
    pub len: usize,
    /// The index asked for.
    pub index: usize,
}

impl IndexBeyond {
    /// Item `index` of `items`, or the refusal naming `what`.
    pub fn at<'a, T>(items: &'a [T], index: usize, what: &'static str) -> Result<&'a T, IndexBeyond> {
        items.get(index).ok_or(IndexBeyond {
            what,
            len: items.len(),
            index,
        })
    }
}

/// "an" before a vowel, else "a".
fn article(word: &str) -> &'static str {
    if word.starts_with(['a', 'e', 'i', 'o', 'u']) {
        "an"
    } else {
        "a"
    }
}

/// A name that is none of a clip's scalar channels.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("the clip has no scalar channel named '{0}'")]
pub struct NoChannelNamed(pub String);
