//! Expression channels: a formula of `t`, parsed once, evaluated without allocation.
//!
//! The grammar is ordinary arithmetic: `+ - * / ^` (`^` binds tightest and to the
//! right, `-2^2 = -4`), parentheses, numbers (`1`, `.5`, `2e-3`), the variable `t`, the
//! constants `pi`, `tau` and `e`, and the functions `sin cos tan asin acos atan exp ln
//! log10 log2 sqrt abs floor ceil round sign` (one argument) and `atan2 min max pow
//! mod` (two), `clamp lerp smoothstep` (three). A formula compiles to a postfix
//! program run on a fixed stack, so evaluation allocates nothing.
//!
//! ```
//! use animcurve::ExpressionChannel;
//! let wave = ExpressionChannel::parse("0.3*sin(2*pi*t) + 0.1*t").unwrap();
//! assert!((wave.evaluate(0.25) - 0.325).abs() < 1e-12);
//! let err = ExpressionChannel::parse("0.3*sinn(t)").unwrap_err();
//! assert_eq!(err.to_string(), "column 5: expected a function (sin, cos, tan, asin, acos, atan, exp, ln, log10, log2, sqrt, abs, floor, ceil, round, sign, atan2, min, max, pow, mod, clamp, lerp, smoothstep), found 'sinn'");
//! ```
//!
//! An expression channel may be given a domain `[t0, t1]`; outside it, the channel
//! extrapolates through the same time mapping as every other kind (a formula over one
//! cycle, repeated with `cycle`). Without a domain the formula holds for every time.

use crate::extrapolation::{evaluate_extrapolated, Ends, Extrapolation, KeyRange, Query};

/// The deepest stack a formula may need (nesting beyond this is refused at parse time).
pub const MAX_STACK: usize = 32;

/// A formula that could not be parsed: where (1-based column), what was expected, what was found.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("column {column}: expected {expected}, found {found}")]
pub struct ExpressionError {
    /// 1-based character column.
    pub column: usize,
    /// What the grammar wanted.
    pub expected: String,
    /// What was there.
    pub found: String,
}

#[derive(Clone, Copy, Debug)]
enum Op {
    Num(f64),
    T,
    Neg,
    Add,
    Sub,
    Mul,
    Div,
    Pow,
    F1(fn(f64) -> f64),
    F2(fn(f64, f64) -> f64),
    F3(fn(f64, f64, f64) -> f64),
}

const FUNCTIONS: &str = "a function (sin, cos, tan, asin, acos, atan, exp, ln, log10, log2, sqrt, abs, floor, ceil, round, sign, atan2, min, max, pow, mod, clamp, lerp, smoothstep)";

fn function(name: &str) -> Option<(usize, Op)> {
    let f1 = |f: fn(f64) -> f64| Some((1, Op::F1(f)));
    let f2 = |f: fn(f64, f64) -> f64| Some((2, Op::F2(f)));
    let f3 = |f: fn(f64, f64, f64) -> f64| Some((3, Op::F3(f)));
    match name {
        "sin" => f1(f64::sin),
        "cos" => f1(f64::cos),
        "tan" => f1(f64::tan),
        "asin" => f1(f64::asin),
        "acos" => f1(f64::acos),
        "atan" => f1(f64::atan),
        "exp" => f1(f64::exp),
        "ln" => f1(f64::ln),
        "log10" => f1(f64::log10),
        "log2" => f1(f64::log2),
        "sqrt" => f1(f64::sqrt),
        "abs" => f1(f64::abs),
        "floor" => f1(f64::floor),
        "ceil" => f1(f64::ceil),
        "round" => f1(f64::round),
        "sign" => f1(|x| {
            if x > 0.0 {
                1.0
            } else if x < 0.0 {
                -1.0
            } else {
                0.0
            }
        }),
        "atan2" => f2(f64::atan2),
        "min" => f2(f64::min),
        "max" => f2(f64::max),
        "pow" => f2(f64::powf),
        "mod" => f2(f64::rem_euclid),
        "clamp" => f3(|x, lo, hi| x.max(lo).min(hi)),
        "lerp" => f3(|a, b, u| a + (b - a) * u),
        "smoothstep" => f3(|e0, e1, x| {
            let u = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
            u * u * (3.0 - 2.0 * u)
        }),
        _ => None,
    }
}

/// How deeply a formula may nest (parentheses, unary signs, powers, function calls). The
/// parser recurses once per level, so the limit is checked before each step down: a long
/// run of `(` or `-` is refused, not a stack overflow.
pub const MAX_NESTING: usize = 200;

struct Parser<'a> {
    src: &'a str,
    pos: usize,
    program: Vec<Op>,
    nesting: usize,
}

impl Parser<'_> {
    fn column(&self) -> usize {
        self.src[..self.pos].chars().count() + 1
    }

    fn skip_space(&mut self) {
        while self.src[self.pos..].starts_with(char::is_whitespace) {
            self.pos += self.src[self.pos..].chars().next().map_or(1, char::len_utf8);
        }
    }

    fn peek(&mut self) -> Option<char> {
        self.skip_space();
        self.src[self.pos..].chars().next()
    }

    fn error(&mut self, expected: &str) -> ExpressionError {
        self.skip_space();
        let rest = &self.src[self.pos..];
        let found = if rest.is_empty() {
            "the end of the formula".to_string()
        } else {
            let word: String = rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_' || *c == '.')
                .collect();
            let shown = if word.is_empty() {
                rest.chars().next().map(String::from).unwrap_or_default()
            } else {
                word
            };
            format!("'{shown}'")
        };
        ExpressionError {
            column: self.column(),
            expected: expected.to_string(),
            found,
        }
    }

    fn eat(&mut self, c: char) -> bool {
        if self.peek() == Some(c) {
            self.pos += c.len_utf8();
            true
        } else {
            false
        }
    }

    fn expr(&mut self) -> Result<(), ExpressionError> {
        self.term()?;
        loop {
            if self.eat('+') {
                self.term()?;
                self.program.push(Op::Add);
            } else if self.eat('-') {
                self.term()?;
                self.program.push(Op::Sub);
            } else {
                return Ok(());
            }
        }
    }

    fn term(&mut self) -> Result<(), ExpressionError> {
        self.unary()?;
        loop {
            if self.eat('*') {
                self.unary()?;
                self.program.push(Op::Mul);
            } else if self.eat('/') {
                self.unary()?;
                self.program.push(Op::Div);
            } else {
                return Ok(());
            }
        }
    }

    /// Every recursion of the grammar passes through here, so the nesting is counted here.
    fn unary(&mut self) -> Result<(), ExpressionError> {
        if self.nesting >= MAX_NESTING {
            return Err(self.error(&format!("a formula nested at most {MAX_NESTING} deep")));
        }
        self.nesting += 1;
        let result = self.unary_inner();
        self.nesting -= 1;
        result
    }

    fn unary_inner(&mut self) -> Result<(), ExpressionError> {
        if self.eat('-') {
            self.unary()?;
            self.program.push(Op::Neg);
            Ok(())
        } else if self.eat('+') {
            self.unary()
        } else {
            self.power()
        }
    }

    fn power(&mut self) -> Result<(), ExpressionError> {
        self.atom()?;
        if self.eat('^') {
            self.unary()?; // right-associative, and 2^-1 works
            self.program.push(Op::Pow);
        }
        Ok(())
    }

    fn atom(&mut self) -> Result<(), ExpressionError> {
        const ATOM: &str = "a number, 't', a constant (pi, tau, e), a function or '('";
        match self.peek() {
            Some('(') => {
                self.pos += 1;
                self.expr()?;
                if !self.eat(')') {
                    return Err(self.error("')'"));
                }
                Ok(())
            }
            Some(c) if c.is_ascii_digit() || c == '.' => {
                let rest = &self.src[self.pos..];
                let mut len = rest
                    .find(|c: char| !(c.is_ascii_digit() || c == '.'))
                    .unwrap_or(rest.len());
                // An exponent: e or E, an optional sign, digits.
                let tail = &rest[len..];
                if tail.starts_with(['e', 'E']) {
                    let after = &tail[1..];
                    let sign = usize::from(after.starts_with(['+', '-']));
                    let digits = after[sign..]
                        .find(|c: char| !c.is_ascii_digit())
                        .unwrap_or(after.len() - sign);
                    if digits > 0 {
                        len += 1 + sign + digits;
                    }
                }
                match rest[..len].parse::<f64>() {
                    Ok(v) => {
                        self.program.push(Op::Num(v));
                        self.pos += len;
                        Ok(())
                    }
                    Err(_) => Err(self.error("a number")),
                }
            }
            Some(c) if c.is_alphabetic() || c == '_' => {
                let rest = &self.src[self.pos..];
                let len = rest
                    .find(|c: char| !(c.is_alphanumeric() || c == '_'))
                    .unwrap_or(rest.len());
                let name = &rest[..len];
                let constant = match name {
                    "t" => Some(Op::T),
                    "pi" => Some(Op::Num(std::f64::consts::PI)),
                    "tau" => Some(Op::Num(std::f64::consts::TAU)),
                    "e" => Some(Op::Num(std::f64::consts::E)),
                    _ => None,
                };
                if let Some(op) = constant {
                    self.pos += len;
                    self.program.push(op);
                    return Ok(());
                }
                let Some((arity, op)) = function(name) else {
                    return Err(self.error(FUNCTIONS));
                };
                self.pos += len;
                if !self.eat('(') {
                    return Err(self.error(&format!("'(' after {name}")));
                }
                for i in 0..arity {
                    if i > 0 && !self.eat(',') {
                        return Err(self.error(&format!("',' and argument {} of {name} (it takes {arity})", i + 1)));
                    }
                    self.expr()?;
                }
                if !self.eat(')') {
                    return Err(self.error(&format!(
                        "')' closing {name} (it takes {arity} argument{})",
                        if arity == 1 { "" } else { "s" }
                    )));
                }
                self.program.push(op);
                Ok(())
            }
            _ => Err(self.error(ATOM)),
        }
    }
}

/// A channel whose value is a formula of `t`.
///
/// Two expression channels are equal when their source text, domain and modes are.
#[derive(Clone, Debug)]
pub struct ExpressionChannel {
    source: String,
    program: Vec<Op>,
    domain: Option<Ends>,
    before: Extrapolation,
    after: Extrapolation,
}

impl PartialEq for ExpressionChannel {
    fn eq(&self, other: &Self) -> bool {
        (&self.source, self.domain, self.before, self.after) == (&other.source, other.domain, other.before, other.after)
    }
}

impl ExpressionChannel {
    /// Parse a formula; errors name the column.
    pub fn parse(source: &str) -> Result<ExpressionChannel, ExpressionError> {
        let mut p = Parser {
            src: source,
            pos: 0,
            program: Vec::new(),
            nesting: 0,
        };
        p.expr()?;
        if p.peek().is_some() {
            return Err(p.error("an operator (+ - * / ^) or the end of the formula"));
        }
        let mut depth = 0usize;
        let mut deepest = 0usize;
        for op in &p.program {
            depth = match op {
                Op::Num(_) | Op::T => depth + 1,
                Op::Neg | Op::F1(_) => depth,
                Op::Add | Op::Sub | Op::Mul | Op::Div | Op::Pow | Op::F2(_) => depth - 1,
                Op::F3(_) => depth - 2,
            };
            deepest = deepest.max(depth);
        }
        if deepest > MAX_STACK {
            return Err(ExpressionError {
                column: 1,
                expected: format!("a formula nested at most {MAX_STACK} deep"),
                found: format!("one that needs {deepest}"),
            });
        }
        Ok(ExpressionChannel {
            source: source.to_string(),
            program: p.program,
            domain: None,
            before: Extrapolation::Constant,
            after: Extrapolation::Constant,
        })
    }

    /// Limit the formula to `[t0, t1]` and extrapolate outside it. Refuses a bad domain.
    pub fn with_domain(
        mut self,
        t0: f64,
        t1: f64,
        before: Extrapolation,
        after: Extrapolation,
    ) -> Result<Self, ExpressionError> {
        if !(t0.is_finite() && t1.is_finite() && t0 <= t1) {
            return Err(ExpressionError {
                column: 0,
                expected: "a domain with finite t0 <= t1".to_string(),
                found: format!("[{t0}, {t1}]"),
            });
        }
        let h = 1e-6 * (1.0 + t0.abs().max(t1.abs()));
        let (p0, p1) = (self.formula(t0), self.formula(t1));
        let (s0, s1) = ((self.formula(t0 + h) - p0) / h, (p1 - self.formula(t1 - h)) / h);
        self.domain = Some(Ends::new(t0, t1, p0, p1, s0, s1));
        self.before = before;
        self.after = after;
        Ok(self)
    }

    /// The formula as written.
    pub fn source(&self) -> &str {
        &self.source
    }

    /// The domain, if one was set.
    pub fn domain(&self) -> Option<(f64, f64)> {
        self.domain.map(|e| (e.t0, e.t1))
    }

    /// Extrapolation before and after the domain.
    pub fn extrapolation(&self) -> (Extrapolation, Extrapolation) {
        (self.before, self.after)
    }

    /// Run the program at `t` (no domain applied). Allocates nothing.
    pub fn formula(&self, t: f64) -> f64 {
        let mut stack = [0.0f64; MAX_STACK];
        let mut top = 0usize; // number of values on the stack
        for op in &self.program {
            match *op {
                Op::Num(v) => {
                    stack[top] = v;
                    top += 1;
                }
                Op::T => {
                    stack[top] = t;
                    top += 1;
                }
                Op::Neg => stack[top - 1] = -stack[top - 1],
                Op::F1(f) => stack[top - 1] = f(stack[top - 1]),
                Op::F3(f) => {
                    top -= 2;
                    stack[top - 1] = f(stack[top - 1], stack[top], stack[top + 1]);
                }
                binary => {
                    top -= 1;
                    let (a, b) = (stack[top - 1], stack[top]);
                    stack[top - 1] = match binary {
                        Op::Add => a + b,
                        Op::Sub => a - b,
                        Op::Mul => a * b,
                        Op::Div => a / b,
                        Op::Pow => a.powf(b),
                        Op::F2(f) => f(a, b),
                        _ => f64::NAN,
                    };
                }
            }
        }
        stack[0]
    }

    /// The value at `t` (through the domain's extrapolation when there is one).
    pub fn evaluate(&self, t: f64) -> f64 {
        self.sample(t, Query::Value)
    }

    /// Any [`Query`]; derivatives are central differences (one-sided for the left and
    /// right variants), step `1e-6 (1 + |t|)`.
    pub fn sample(&self, t: f64, query: Query) -> f64 {
        if self.domain.is_some() {
            evaluate_extrapolated(self, self.before, self.after, t, query, &mut ())
        } else {
            self.in_range(t, query, &mut ())
        }
    }
}

impl KeyRange for ExpressionChannel {
    type Cursor = ();

    fn ends(&self) -> Option<Ends> {
        self.domain
    }

    fn in_range(&self, local: f64, query: Query, _: &mut ()) -> f64 {
        let h = 1e-6 * (1.0 + local.abs());
        match query {
            Query::Value | Query::ValueLeft => self.formula(local),
            Query::Derivative => (self.formula(local + h) - self.formula(local)) / h,
            Query::DerivativeLeft => (self.formula(local) - self.formula(local - h)) / h,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arithmetic_follows_the_usual_precedence() {
        let table = [
            ("1 + 2 * 3", 7.0),
            ("(1 + 2) * 3", 9.0),
            ("-2^2", -4.0),
            ("2^3^2", 512.0),
            ("2^-1", 0.5),
            ("10 / 4 / 5", 0.5),
            ("1e3 + .5 + 2E-1", 1000.7),
            ("min(3, max(1, 2)) + clamp(5, 0, 4)", 6.0),
            ("mod(-1, 3)", 2.0),
            ("smoothstep(0, 2, 1)", 0.5),
            ("lerp(10, 20, 0.25)", 12.5),
            ("t * t - t", 2.0),
        ];
        for (src, want) in table {
            let e = ExpressionChannel::parse(src).unwrap();
            assert!((e.evaluate(2.0) - want).abs() < 1e-12, "{src} = {}", e.evaluate(2.0));
        }
    }

    #[test]
    fn bad_formulas_name_the_column() {
        let table = [
            ("", "column 1: expected a number, 't', a constant (pi, tau, e), a function or '(', found the end of the formula"),
            ("1 +", "column 4: expected a number, 't', a constant (pi, tau, e), a function or '(', found the end of the formula"),
            ("(t", "column 3: expected ')', found the end of the formula"),
            ("sin t", "column 5: expected '(' after sin, found 't'"),
            ("max(1)", "column 6: expected ',' and argument 2 of max (it takes 2), found ')'"),
            ("2 t", "column 3: expected an operator (+ - * / ^) or the end of the formula, found 't'"),
            ("x + 1", "column 1: expected a function (sin, cos, tan, asin, acos, atan, exp, ln, log10, log2, sqrt, abs, floor, ceil, round, sign, atan2, min, max, pow, mod, clamp, lerp, smoothstep), found 'x'"),
        ];
        for (src, want) in table {
            assert_eq!(ExpressionChannel::parse(src).unwrap_err().to_string(), want, "{src:?}");
        }
        let deep = format!("{}1{}", "(1+".repeat(40), ")".repeat(40));
        assert!(ExpressionChannel::parse(&deep)
            .unwrap_err()
            .to_string()
            .contains("nested at most 32 deep"));
    }

    #[test]
    fn long_runs_of_nesting_are_refused_before_they_recurse() {
        // Found when fuzzing from Python: a million '(' overflowed the stack.
        for src in [
            "(".repeat(1_000_000),
            "-".repeat(1_000_000) + "1",
            "2^".repeat(1_000_000) + "2",
            "sin(".repeat(1_000_000),
        ] {
            let e = ExpressionChannel::parse(&src).unwrap_err();
            assert!(e.expected.contains("nested at most 200 deep"), "{e}");
        }
        // Within the limit, nesting still works (and only the value stack is bounded).
        let ok = format!("{}t{}", "(".repeat(150), ")".repeat(150));
        assert_eq!(ExpressionChannel::parse(&ok).unwrap().evaluate(2.0), 2.0);
    }

    #[test]
    fn a_domain_extrapolates_like_any_channel() {
        let e = ExpressionChannel::parse("t * t")
            .unwrap()
            .with_domain(0.0, 2.0, Extrapolation::Constant, Extrapolation::Cycle)
            .unwrap();
        assert_eq!(e.evaluate(-1.0), 0.0);
        assert_eq!(e.evaluate(3.0), 1.0);
        assert!((e.derivative_check(1.0) - 2.0).abs() < 1e-5);
        assert!(ExpressionChannel::parse("t")
            .unwrap()
            .with_domain(1.0, 0.0, Extrapolation::Constant, Extrapolation::Constant)
            .is_err());
    }

    impl ExpressionChannel {
        fn derivative_check(&self, t: f64) -> f64 {
            self.sample(t, Query::Derivative)
        }
    }
}
