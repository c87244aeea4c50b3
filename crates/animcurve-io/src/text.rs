//! A whitespace tokenizer with line and column tracking, shared by the text formats.
//!
//! It accepts LF, CRLF and bare CR line ends (the course files use all three, and
//! `dragon.skel` uses CR CR LF), tabs, and braces glued to words (`channel 14{`).

use std::fmt;

/// Where a token starts: 1-based line and column (a tab counts as one column).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Position {
    /// 1-based line.
    pub line: usize,
    /// 1-based column, in characters.
    pub column: usize,
}

impl fmt::Display for Position {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.line, self.column)
    }
}

/// One token: a word, a number or a brace, with where it starts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Token<'a> {
    /// The token's text.
    pub text: &'a str,
    /// Where it starts.
    pub at: Position,
}

/// A syntax error in a text file: where, what was expected, what was found.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{file}:{at}: expected {expected}, found {found}")]
pub struct ParseError {
    /// The file's name as the user gave it.
    pub file: String,
    /// Where the offending token starts (or the end of the file).
    pub at: Position,
    /// What the grammar wanted there.
    pub expected: String,
    /// What was there (quoted), or "the end of the file".
    pub found: String,
}

/// Splits a text into tokens; `{` and `}` are always tokens of their own.
pub struct Tokens<'a> {
    file: String,
    text: &'a str,
    offset: usize,
    at: Position,
    last_end: Position,
}

impl<'a> Tokens<'a> {
    /// Tokenize `text`, naming it `file` in errors.
    pub fn new(file: &str, text: &'a str) -> Tokens<'a> {
        let start = Position { line: 1, column: 1 };
        Tokens {
            file: file.to_string(),
            text,
            offset: 0,
            at: start,
            last_end: start,
        }
    }

    /// Skip exactly what ends a token (any Unicode white space), so a token is never empty.
    fn skip_space(&mut self) {
        let bytes = self.text.as_bytes();
        while let Some(c) = self.text[self.offset..].chars().next() {
            match c {
                '\n' => self.newline(1),
                '\r' => {
                    let crlf = bytes.get(self.offset + 1) == Some(&b'\n');
                    self.newline(if crlf { 2 } else { 1 });
                }
                c if c.is_whitespace() => {
                    self.offset += c.len_utf8();
                    self.at.column += 1;
                }
                _ => break,
            }
        }
    }

    fn newline(&mut self, width: usize) {
        self.offset += width;
        self.at.line += 1;
        self.at.column = 1;
    }

    /// The next token, or `None` at the end of the text.
    pub fn next_token(&mut self) -> Option<Token<'a>> {
        self.skip_space();
        let rest = &self.text[self.offset..];
        let first = rest.chars().next()?;
        let len = if first == '{' || first == '}' {
            1
        } else {
            rest.find(|c: char| c.is_whitespace() || c == '{' || c == '}')
                .unwrap_or(rest.len())
                .max(first.len_utf8()) // always progress
        };
        let token = Token {
            text: &rest[..len],
            at: self.at,
        };
        self.offset += len;
        self.at.column += token.text.chars().count();
        self.last_end = self.at;
        Some(token)
    }

    /// Look at the next token without taking it.
    pub fn peek(&mut self) -> Option<Token<'a>> {
        let saved = (self.offset, self.at, self.last_end);
        let t = self.next_token();
        (self.offset, self.at, self.last_end) = saved;
        t
    }

    /// An error at `token` (or at the end of the file when `None`).
    pub fn error_at(&self, token: Option<Token<'_>>, expected: impl Into<String>) -> ParseError {
        ParseError {
            file: self.file.clone(),
            at: token.map_or(self.last_end, |t| t.at),
            expected: expected.into(),
            found: token.map_or_else(|| "the end of the file".to_string(), |t| quote_token(t.text)),
        }
    }

    /// Take the next token, or fail naming what was expected.
    pub fn expect_any(&mut self, expected: &str) -> Result<Token<'a>, ParseError> {
        let t = self.next_token();
        t.ok_or_else(|| self.error_at(None, expected))
    }

    /// Take the next token and require it to be `word`.
    pub fn expect_word(&mut self, word: &str) -> Result<Token<'a>, ParseError> {
        let t = self.next_token();
        match t {
            Some(tok) if tok.text == word => Ok(tok),
            _ => Err(self.error_at(t, format!("'{word}'"))),
        }
    }

    /// Take the next token as a finite number.
    pub fn expect_number(&mut self, what: &str) -> Result<f64, ParseError> {
        let t = self.expect_any(what)?;
        parse_finite(t.text).ok_or_else(|| self.error_at(Some(t), what))
    }

    /// Take the next token as a non-negative whole number.
    pub fn expect_count(&mut self, what: &str) -> Result<usize, ParseError> {
        let t = self.expect_any(what)?;
        t.text.parse::<usize>().map_err(|_| self.error_at(Some(t), what))
    }

    /// Require the end of the text.
    pub fn expect_end(&mut self) -> Result<(), ParseError> {
        match self.next_token() {
            None => Ok(()),
            t => Err(self.error_at(t, "the end of the file")),
        }
    }
}

/// The most characters of a token an error message quotes.
pub const QUOTED_CHARS: usize = 40;

/// A token as an error quotes it: in full when short, else its first [`QUOTED_CHARS`]
/// characters and its length (a 50 MB token must not become a 50 MB message).
pub fn quote_token(text: &str) -> String {
    match text.char_indices().nth(QUOTED_CHARS) {
        None => format!("'{text}'"),
        Some((cut, _)) => format!("'{}...' (a token of {} bytes)", &text[..cut], text.len()),
    }
}

/// A finite decimal number, or `None` (words such as `inf` and `nan` are refused).
pub fn parse_finite(text: &str) -> Option<f64> {
    let looks_numeric = text
        .bytes()
        .all(|b| b.is_ascii_digit() || matches!(b, b'.' | b'-' | b'+' | b'e' | b'E'));
    if !looks_numeric {
        return None;
    }
    text.parse::<f64>().ok().filter(|x| x.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_count_lf_crlf_and_bare_cr_as_one_line_each() {
        let mut t = Tokens::new("f", "a\nb\r\nc\rd\r\r\ne\t{x}");
        let got: Vec<(String, usize, usize)> = std::iter::from_fn(|| t.next_token())
            .map(|k| (k.text.to_string(), k.at.line, k.at.column))
            .collect();
        let want = [
            ("a", 1, 1),
            ("b", 2, 1),
            ("c", 3, 1),
            ("d", 4, 1),
            ("e", 6, 1),
            ("{", 6, 3),
            ("x", 6, 4),
            ("}", 6, 5),
        ];
        let want: Vec<(String, usize, usize)> = want.iter().map(|&(s, l, c)| (s.to_string(), l, c)).collect();
        assert_eq!(got, want);
    }

    #[test]
    fn unicode_white_space_separates_tokens_and_always_progresses() {
        // Found by fuzzing bvh_parse: a no-break space made an empty token forever.
        let mut t = Tokens::new("f", "a\u{a0}b\u{2003}\u{85}c");
        let got: Vec<&str> = std::iter::from_fn(|| t.next_token()).map(|k| k.text).collect();
        assert_eq!(got, ["a", "b", "c"]);
    }

    #[test]
    fn a_huge_token_is_quoted_short() {
        let text = format!("x{}", "9".repeat(50_000_000));
        let mut t = Tokens::new("f", &text);
        let e = t.expect_number("a number").unwrap_err().to_string();
        assert!(e.len() < 200, "{} bytes", e.len());
        assert!(
            e.ends_with(&format!("'x{}...' (a token of 50000001 bytes)", "9".repeat(39))),
            "{e}"
        );
        assert_eq!(quote_token("short"), "'short'");
        assert_eq!(quote_token(&"é".repeat(40)), format!("'{}'", "é".repeat(40)));
    }

    #[test]
    fn numbers_refuse_words_and_infinities() {
        for bad in ["inf", "nan", "Infinity", "1e999", "0x10", "", "1.2.3"] {
            assert_eq!(parse_finite(bad), None, "{bad:?}");
        }
        assert_eq!(parse_finite(".0083333"), Some(0.0083333));
        assert_eq!(parse_finite("-1.5e-007"), Some(-1.5e-7));
    }
}
