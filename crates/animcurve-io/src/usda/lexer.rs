//! Tokens of a `.usda` text: words (identifiers, numbers, namespaced and dotted names such
//! as `xformOp:rotateXYZ` or `x.spline`), quoted strings, and single punctuation marks.
//! `#` starts a comment to the end of the line (the `#usda 1.0` header is checked before).

use crate::text::{quote_token, ParseError, Position};

/// What a token is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Kind {
    /// An identifier, keyword or number.
    Word,
    /// A quoted string (its text without the quotes, escapes left as written), an
    /// `@asset@` path or a `</prim/path>`.
    Str,
    /// One of `{ } ( ) [ ] = , ; : &`.
    Punct,
}

/// One token and where it starts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Tok<'a> {
    pub kind: Kind,
    pub text: &'a str,
    pub at: Position,
}

impl Tok<'_> {
    /// True for the punctuation mark `c`.
    pub fn is(&self, c: &str) -> bool {
        self.kind == Kind::Punct && self.text == c
    }
}

/// Splits a `.usda` text into tokens.
pub(super) struct Lexer<'a> {
    file: String,
    text: &'a str,
    offset: usize,
    at: Position,
    peeked: Option<Tok<'a>>,
}

fn word_char(c: char) -> bool {
    c.is_alphanumeric() || matches!(c, '_' | '.' | '-' | '+')
}

impl<'a> Lexer<'a> {
    pub fn new(file: &str, text: &'a str) -> Lexer<'a> {
        Lexer {
            file: file.to_string(),
            text,
            offset: 0,
            at: Position { line: 1, column: 1 },
            peeked: None,
        }
    }

    /// The file's name, as errors give it.
    pub fn file(&self) -> &str {
        &self.file
    }

    /// An error at `token` (or at the end of the text).
    pub fn error_at(&self, token: Option<Tok<'_>>, expected: impl Into<String>) -> ParseError {
        ParseError {
            file: self.file.clone(),
            at: token.map_or(self.at, |t| t.at),
            expected: expected.into(),
            found: token.map_or_else(
                || "the end of the file".to_string(),
                |t| match t.kind {
                    Kind::Str => format!("the string {}", quote_token(t.text)),
                    _ => quote_token(t.text),
                },
            ),
        }
    }

    fn advance(&mut self, len: usize) {
        for c in self.text[self.offset..self.offset + len].chars() {
            if c == '\n' {
                self.at.line += 1;
                self.at.column = 1;
            } else {
                self.at.column += 1;
            }
        }
        self.offset += len;
    }

    fn skip_space_and_comments(&mut self) {
        loop {
            let rest = &self.text[self.offset..];
            let Some(c) = rest.chars().next() else { return };
            if c.is_whitespace() {
                self.advance(c.len_utf8());
            } else if c == '#' {
                self.advance(rest.find('\n').unwrap_or(rest.len()));
            } else {
                return;
            }
        }
    }

    fn scan(&mut self) -> Result<Option<Tok<'a>>, ParseError> {
        self.skip_space_and_comments();
        let rest = &self.text[self.offset..];
        let at = self.at;
        let Some(first) = rest.chars().next() else {
            return Ok(None);
        };
        let (kind, start, len, skip) = match first {
            '"' | '\'' | '@' | '<' => {
                let triple: String = std::iter::repeat_n(first, 3).collect();
                let (open, close) = if first == '<' {
                    (1, ">".to_string())
                } else if first != '@' && rest.starts_with(&triple) {
                    (3, triple.clone())
                } else {
                    (1, first.to_string())
                };
                let body = &rest[open..];
                let mut end = None;
                let mut escaped = false;
                for (i, c) in body.char_indices() {
                    if escaped {
                        escaped = false;
                    } else if c == '\\' && first != '@' && first != '<' {
                        escaped = true;
                    } else if body[i..].starts_with(&close) {
                        end = Some(i);
                        break;
                    }
                }
                let Some(end) = end else {
                    let token = Tok {
                        kind: Kind::Punct,
                        text: &rest[..first.len_utf8()],
                        at,
                    };
                    return Err(self.error_at(Some(token), "a string closed before the end of the file"));
                };
                (Kind::Str, open, end, open + end + close.len())
            }
            c if word_char(c) => {
                // ':' joins a namespaced name (`xformOp:rotateXYZ`), not `0: 1` or `pre: held`.
                let mut len = 0;
                let mut chars = rest.char_indices().peekable();
                while let Some((i, c)) = chars.next() {
                    let joins = c == ':' && chars.peek().is_some_and(|&(_, n)| n.is_alphabetic() || n == '_') && i > 0;
                    if word_char(c) || joins {
                        len = i + c.len_utf8();
                    } else {
                        break;
                    }
                }
                (Kind::Word, 0, len, len)
            }
            c if "{}()[]=,;:&".contains(c) => (Kind::Punct, 0, 1, 1),
            _ => {
                let token = Tok {
                    kind: Kind::Punct,
                    text: &rest[..first.len_utf8()],
                    at,
                };
                return Err(self.error_at(Some(token), "a name, a number, a string or punctuation"));
            }
        };
        let token = Tok {
            kind,
            text: &rest[start..start + len],
            at,
        };
        self.advance(skip);
        Ok(Some(token))
    }

    /// The next token, or `None` at the end.
    pub fn next(&mut self) -> Result<Option<Tok<'a>>, ParseError> {
        match self.peeked.take() {
            Some(t) => Ok(Some(t)),
            None => self.scan(),
        }
    }

    /// The next token without taking it.
    pub fn peek(&mut self) -> Result<Option<Tok<'a>>, ParseError> {
        if self.peeked.is_none() {
            self.peeked = self.scan()?;
        }
        Ok(self.peeked)
    }

    /// Put back a token just taken (nothing may have been peeked since).
    pub fn peeked_back(&mut self, t: Tok<'a>) {
        debug_assert!(self.peeked.is_none());
        self.peeked = Some(t);
    }

    /// The next token, which must exist.
    pub fn expect_any(&mut self, expected: &str) -> Result<Tok<'a>, ParseError> {
        let t = self.next()?;
        t.ok_or_else(|| self.error_at(None, expected))
    }

    /// The punctuation mark `c`.
    pub fn expect(&mut self, c: &str) -> Result<Tok<'a>, ParseError> {
        let t = self.next()?;
        match t {
            Some(tok) if tok.is(c) => Ok(tok),
            _ => Err(self.error_at(t, format!("'{c}'"))),
        }
    }

    /// A finite number.
    pub fn expect_number(&mut self, what: &str) -> Result<f64, ParseError> {
        let t = self.expect_any(what)?;
        match t.kind {
            Kind::Word => crate::text::parse_finite(t.text).ok_or_else(|| self.error_at(Some(t), what)),
            _ => Err(self.error_at(Some(t), what)),
        }
    }

    /// Skip one value: a word or string, or a bracketed group with all it holds.
    pub fn skip_value(&mut self) -> Result<(), ParseError> {
        let first = self.expect_any("a value")?;
        let close = match first.text {
            "(" if first.kind == Kind::Punct => ")",
            "[" if first.kind == Kind::Punct => "]",
            "{" if first.kind == Kind::Punct => "}",
            _ if first.kind != Kind::Punct => return Ok(()),
            _ => return Err(self.error_at(Some(first), "a value")),
        };
        let mut stack = vec![close];
        while let Some(&want) = stack.last() {
            let t = self.expect_any(&format!("'{want}'"))?;
            if t.kind != Kind::Punct {
                continue;
            }
            match t.text {
                "(" => stack.push(")"),
                "[" => stack.push("]"),
                "{" => stack.push("}"),
                ")" | "]" | "}" if t.text == want => {
                    stack.pop();
                }
                ")" | "]" | "}" => return Err(self.error_at(Some(t), format!("'{want}'"))),
                _ => {}
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn words(text: &str) -> Vec<(Kind, String)> {
        let mut l = Lexer::new("t", text);
        std::iter::from_fn(|| l.next().unwrap())
            .map(|t| (t.kind, t.text.to_string()))
            .collect()
    }

    #[test]
    fn colons_join_namespaces_but_not_knots_or_keys() {
        let w: Vec<String> = words("xformOp:rotateXYZ.spline 0: 1; pre: held 1.5:2 # note\n\"a \\\" b\"")
            .into_iter()
            .map(|(_, t)| t)
            .collect();
        assert_eq!(
            w,
            vec![
                "xformOp:rotateXYZ.spline",
                "0",
                ":",
                "1",
                ";",
                "pre",
                ":",
                "held",
                "1.5",
                ":",
                "2",
                "a \\\" b"
            ]
        );
    }

    #[test]
    fn an_open_string_is_an_error_with_its_place() {
        let mut l = Lexer::new("f.usda", "x\n  \"open");
        l.next().unwrap();
        let e = l.next().unwrap_err().to_string();
        assert!(e.starts_with("f.usda:2:3: expected a string closed"), "{e}");
    }
}
