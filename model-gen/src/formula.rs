//! Formulas written in a topology file: `"l1/2"`, `"c_x - r*sin(theta)*u_x"`.
//!
//! Grammar (usual precedence, `^` binds tightest and takes an integer literal):
//!
//! ```text
//! sum     := product (('+' | '-') product)*
//! product := unary (('*' | '/') unary)*
//! unary   := '-' unary | power
//! power   := atom ('^' '-'? INTEGER)?
//! atom    := NUMBER | NAME | FUNC '(' sum ')' | '(' sum ')'      FUNC: sin cos sqrt
//! ```
//! `pi` is the constant π. Names are resolved later, against the symbols the
//! field may use (see [`crate::topology`]).
//!
//! A formula has at most [`MAX_TOKENS`] tokens and nests at most
//! [`MAX_DEPTH`] levels (parentheses, calls, unary signs): every pass over a
//! formula (this parser, the checker, the symbolic engine) recurses over its
//! tree, and the limits keep that recursion far inside any thread's stack. A
//! formula beyond them is an error at the token where the limit is passed.

use std::ops::Range;

/// The most tokens a formula may have (the driver arm's longest has 21).
pub const MAX_TOKENS: usize = 2000;
/// The deepest a formula may nest parentheses, calls and unary signs.
pub const MAX_DEPTH: usize = 64;

/// A function a formula may call.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Func {
    /// sin
    Sin,
    /// cos
    Cos,
    /// sqrt
    Sqrt,
}

/// A parsed formula. Spans are byte ranges in the topology file.
#[derive(Clone, Debug, PartialEq)]
pub enum Ast {
    /// A literal.
    Num(f64),
    /// A parameter, input, definition or coordinate, by name.
    Name(String, Range<usize>),
    /// −a
    Neg(Box<Ast>),
    /// a + b
    Add(Box<Ast>, Box<Ast>),
    /// a − b
    Sub(Box<Ast>, Box<Ast>),
    /// a · b
    Mul(Box<Ast>, Box<Ast>),
    /// a / b
    Div(Box<Ast>, Box<Ast>),
    /// aⁿ
    Pow(Box<Ast>, i32),
    /// f(a)
    Call(Func, Box<Ast>),
}

/// A syntax error: where (a byte range in the topology file) and what.
#[derive(Clone, Debug, PartialEq)]
pub struct SyntaxError {
    /// Where.
    pub span: Range<usize>,
    /// What is wrong.
    pub message: String,
    /// What to write instead.
    pub help: Option<String>,
}

impl Ast {
    /// Every name the formula mentions, with its span, in order.
    pub fn names(&self) -> Vec<(&str, Range<usize>)> {
        let mut out = Vec::new();
        self.walk_names(&mut out);
        out
    }

    fn walk_names<'a>(&'a self, out: &mut Vec<(&'a str, Range<usize>)>) {
        match self {
            Ast::Num(_) => {}
            Ast::Name(n, s) => out.push((n, s.clone())),
            Ast::Neg(a) | Ast::Pow(a, _) | Ast::Call(_, a) => a.walk_names(out),
            Ast::Add(a, b) | Ast::Sub(a, b) | Ast::Mul(a, b) | Ast::Div(a, b) => {
                a.walk_names(out);
                b.walk_names(out);
            }
        }
    }

    /// The formula's value if it mentions no name (π counts as a number).
    pub fn constant(&self) -> Option<f64> {
        self.eval_with(&|_| None)
    }

    fn eval_with(&self, env: &dyn Fn(&str) -> Option<f64>) -> Option<f64> {
        Some(match self {
            Ast::Num(v) => *v,
            Ast::Name(n, _) => env(n)?,
            Ast::Neg(a) => -a.eval_with(env)?,
            Ast::Add(a, b) => a.eval_with(env)? + b.eval_with(env)?,
            Ast::Sub(a, b) => a.eval_with(env)? - b.eval_with(env)?,
            Ast::Mul(a, b) => a.eval_with(env)? * b.eval_with(env)?,
            Ast::Div(a, b) => a.eval_with(env)? / b.eval_with(env)?,
            Ast::Pow(a, n) => a.eval_with(env)?.powi(*n),
            Ast::Call(Func::Sin, a) => a.eval_with(env)?.sin(),
            Ast::Call(Func::Cos, a) => a.eval_with(env)?.cos(),
            Ast::Call(Func::Sqrt, a) => a.eval_with(env)?.sqrt(),
        })
    }

    /// Why the formula is not finite whatever its names' values, if it is
    /// not: a division by a part that is the constant 0, or a constant part
    /// that overflows or has no real value (`1e308*10`, `sqrt(-1)`, `0^-1`).
    pub fn non_finite(&self) -> Option<String> {
        if let Some(v) = self.constant() {
            return (!v.is_finite()).then(|| format!("it evaluates to {v}"));
        }
        match self {
            Ast::Num(_) | Ast::Name(..) => None,
            Ast::Div(a, b) => match b.constant() {
                Some(0.0) => Some("it divides by zero".into()),
                _ => a.non_finite().or_else(|| b.non_finite()),
            },
            Ast::Neg(a) | Ast::Pow(a, _) | Ast::Call(_, a) => a.non_finite(),
            Ast::Add(a, b) | Ast::Sub(a, b) | Ast::Mul(a, b) => a.non_finite().or_else(|| b.non_finite()),
        }
    }

    /// Evaluates the formula directly (no symbolic engine involved), with `env`
    /// giving each name's value. Used by reference implementations in tests.
    pub fn eval(&self, env: &dyn Fn(&str) -> f64) -> f64 {
        match self {
            Ast::Num(v) => *v,
            Ast::Name(n, _) => env(n),
            Ast::Neg(a) => -a.eval(env),
            Ast::Add(a, b) => a.eval(env) + b.eval(env),
            Ast::Sub(a, b) => a.eval(env) - b.eval(env),
            Ast::Mul(a, b) => a.eval(env) * b.eval(env),
            Ast::Div(a, b) => a.eval(env) / b.eval(env),
            Ast::Pow(a, n) => a.eval(env).powi(*n),
            Ast::Call(Func::Sin, a) => a.eval(env).sin(),
            Ast::Call(Func::Cos, a) => a.eval(env).cos(),
            Ast::Call(Func::Sqrt, a) => a.eval(env).sqrt(),
        }
    }
}

/// Parses `text`, which starts at byte `offset` of the topology file (spans in
/// the result and in errors are file positions).
pub fn parse(text: &str, offset: usize) -> Result<Ast, SyntaxError> {
    let tokens = lex(text, offset)?;
    if let Some(t) = tokens.get(MAX_TOKENS) {
        return Err(SyntaxError {
            span: t.span.clone(),
            message: format!("the formula has more than {MAX_TOKENS} tokens"),
            help: Some("split it into named parts under [definitions]".into()),
        });
    }
    let mut p = Parser { tokens: &tokens, pos: 0, end: offset + text.len(), depth: 0 };
    if tokens.is_empty() {
        return Err(SyntaxError {
            span: offset..offset,
            message: "empty formula".into(),
            help: Some("write a number or an expression such as \"l1/2\"".into()),
        });
    }
    let ast = p.sum()?;
    if let Some(t) = p.peek() {
        return Err(SyntaxError {
            span: t.span.clone(),
            message: format!("unexpected `{}` after the formula", t.text),
            help: Some("is an operator missing?".into()),
        });
    }
    Ok(ast)
}

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Num(f64),
    Ident,
    Op(char),
}

#[derive(Clone, Debug)]
struct Token {
    kind: Tok,
    text: String,
    span: Range<usize>,
}

fn lex(text: &str, offset: usize) -> Result<Vec<Token>, SyntaxError> {
    let b = text.as_bytes();
    let mut i = 0;
    let mut out = Vec::new();
    while i < b.len() {
        let c = b[i] as char;
        if c.is_ascii_whitespace() {
            i += 1;
            continue;
        }
        let start = i;
        if c.is_ascii_digit() || c == '.' {
            while i < b.len() && (b[i].is_ascii_digit() || b[i] == b'.') {
                i += 1;
            }
            if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
                let mut j = i + 1;
                if j < b.len() && (b[j] == b'+' || b[j] == b'-') {
                    j += 1;
                }
                if j < b.len() && b[j].is_ascii_digit() {
                    while j < b.len() && b[j].is_ascii_digit() {
                        j += 1;
                    }
                    i = j;
                }
            }
            let s = &text[start..i];
            let v = s.parse::<f64>().map_err(|_| SyntaxError {
                span: offset + start..offset + i,
                message: format!("`{s}` is not a number"),
                help: Some("write numbers as 0.5, 2 or 1e-3".into()),
            })?;
            out.push(Token { kind: Tok::Num(v), text: s.into(), span: offset + start..offset + i });
        } else if c.is_ascii_alphabetic() || c == '_' {
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                i += 1;
            }
            out.push(Token { kind: Tok::Ident, text: text[start..i].into(), span: offset + start..offset + i });
        } else if "+-*/^()".contains(c) {
            i += 1;
            out.push(Token { kind: Tok::Op(c), text: c.to_string(), span: offset + start..offset + i });
        } else {
            let ch = text[start..].chars().next().unwrap_or(c);
            return Err(SyntaxError {
                span: offset + start..offset + start + ch.len_utf8(),
                message: format!("unexpected character `{ch}` in a formula"),
                help: Some("formulas use numbers, names, + - * / ^, parentheses and sin, cos, sqrt".into()),
            });
        }
    }
    Ok(out)
}

struct Parser<'a> {
    tokens: &'a [Token],
    pos: usize,
    end: usize,
    /// The nesting at `pos`: open parentheses, calls and unary signs.
    depth: usize,
}

impl Parser<'_> {
    fn peek(&self) -> Option<&Token> {
        self.tokens.get(self.pos)
    }

    fn eat_op(&mut self, op: char) -> bool {
        if self.peek().is_some_and(|t| t.kind == Tok::Op(op)) {
            self.pos += 1;
            true
        } else {
            false
        }
    }

    /// One level deeper (at the token just eaten), or the error past [`MAX_DEPTH`].
    fn deeper(&mut self) -> Result<(), SyntaxError> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            let span = self.tokens[self.pos - 1].span.clone();
            return Err(SyntaxError {
                span,
                message: format!("the formula nests deeper than {MAX_DEPTH} levels here"),
                help: Some("split it into named parts under [definitions]".into()),
            });
        }
        Ok(())
    }

    fn missing(&self, what: &str) -> SyntaxError {
        SyntaxError { span: self.end..self.end, message: format!("the formula ends where {what} was expected"), help: None }
    }

    fn sum(&mut self) -> Result<Ast, SyntaxError> {
        let mut a = self.product()?;
        loop {
            if self.eat_op('+') {
                a = Ast::Add(Box::new(a), Box::new(self.product()?));
            } else if self.eat_op('-') {
                a = Ast::Sub(Box::new(a), Box::new(self.product()?));
            } else {
                return Ok(a);
            }
        }
    }

    fn product(&mut self) -> Result<Ast, SyntaxError> {
        let mut a = self.unary()?;
        loop {
            if self.eat_op('*') {
                a = Ast::Mul(Box::new(a), Box::new(self.unary()?));
            } else if self.eat_op('/') {
                a = Ast::Div(Box::new(a), Box::new(self.unary()?));
            } else {
                return Ok(a);
            }
        }
    }

    fn unary(&mut self) -> Result<Ast, SyntaxError> {
        let negate = if self.eat_op('-') {
            true
        } else if self.eat_op('+') {
            false
        } else {
            return self.power();
        };
        self.deeper()?;
        let a = self.unary()?;
        self.depth -= 1;
        Ok(if negate { Ast::Neg(Box::new(a)) } else { a })
    }

    fn power(&mut self) -> Result<Ast, SyntaxError> {
        let base = self.atom()?;
        if !self.eat_op('^') {
            return Ok(base);
        }
        let neg = self.eat_op('-');
        match self.peek().cloned() {
            Some(Token { kind: Tok::Num(v), span, text }) => {
                self.pos += 1;
                if v.fract() != 0.0 || v.abs() > 64.0 {
                    return Err(SyntaxError {
                        span,
                        message: format!("the exponent `{text}` is not a small integer"),
                        help: Some("write sqrt(x) for a square root; other exponents must be integers from -64 to 64".into()),
                    });
                }
                let n = v as i32;
                Ok(Ast::Pow(Box::new(base), if neg { -n } else { n }))
            }
            Some(t) => Err(SyntaxError {
                span: t.span,
                message: format!("the exponent `{}` is not an integer literal", t.text),
                help: Some("exponents are integer literals, as in x^2 or x^-1".into()),
            }),
            None => Err(self.missing("an exponent")),
        }
    }

    fn atom(&mut self) -> Result<Ast, SyntaxError> {
        let Some(t) = self.peek().cloned() else {
            return Err(self.missing("a number or a name"));
        };
        self.pos += 1;
        match t.kind {
            Tok::Num(v) => Ok(Ast::Num(v)),
            Tok::Op('(') => {
                self.deeper()?;
                let inner = self.sum()?;
                self.depth -= 1;
                if !self.eat_op(')') {
                    return Err(match self.peek() {
                        Some(u) => SyntaxError { span: u.span.clone(), message: format!("expected `)`, found `{}`", u.text), help: None },
                        None => self.missing("`)`"),
                    });
                }
                Ok(inner)
            }
            Tok::Op(c) => Err(SyntaxError { span: t.span, message: format!("expected a number or a name, found `{c}`"), help: None }),
            Tok::Ident => {
                let func = match t.text.as_str() {
                    "sin" => Some(Func::Sin),
                    "cos" => Some(Func::Cos),
                    "sqrt" => Some(Func::Sqrt),
                    "pi" => return Ok(Ast::Num(std::f64::consts::PI)),
                    _ => None,
                };
                match func {
                    Some(f) => {
                        if !self.eat_op('(') {
                            return Err(SyntaxError {
                                span: t.span,
                                message: format!("`{}` is a function and needs an argument", t.text),
                                help: Some(format!("write {}(x)", t.text)),
                            });
                        }
                        self.deeper()?;
                        let arg = self.sum()?;
                        self.depth -= 1;
                        if !self.eat_op(')') {
                            return Err(self.missing("`)`"));
                        }
                        Ok(Ast::Call(f, Box::new(arg)))
                    }
                    None => Ok(Ast::Name(t.text, t.span)),
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ev(s: &str) -> f64 {
        parse(s, 0).unwrap().eval(&|n| match n {
            "x" => 2.0,
            "y" => 3.0,
            _ => f64::NAN,
        })
    }

    #[test]
    fn precedence() {
        assert_eq!(ev("1 + 2*3"), 7.0);
        assert_eq!(ev("-x^2"), -4.0);
        assert_eq!(ev("x/y*3"), 2.0);
        assert_eq!(ev("x - y - 1"), -2.0);
        assert_eq!(ev("(x + y)^2"), 25.0);
        assert_eq!(ev("x^-1"), 0.5);
        assert_eq!(ev("sqrt(x*8)"), 4.0);
        assert_eq!(ev("1e-1 * 10"), 1.0);
        assert!((ev("sin(pi/2)") - 1.0).abs() < 1e-15);
    }

    #[test]
    fn spans_are_file_positions() {
        let a = parse("l1 / 2", 100).unwrap();
        assert_eq!(a.names(), vec![("l1", 100..102)]);
    }

    #[test]
    fn errors() {
        assert!(parse("x^0.5", 0).unwrap_err().message.contains("not a small integer"));
        assert!(parse("x +", 0).unwrap_err().message.contains("ends"));
        assert!(parse("x $ y", 0).unwrap_err().message.contains("unexpected character"));
        assert!(parse("sin x", 0).unwrap_err().message.contains("needs an argument"));
        assert!(parse("(x", 0).unwrap_err().message.contains("`)`"));
        assert!(parse("x y", 0).unwrap_err().message.contains("unexpected `y`"));
        assert_eq!(parse("x $", 5).unwrap_err().span, 7..8);
    }

    /// Deep nesting and long formulas are errors at the token past the limit,
    /// not a stack overflow (of this parser, or of the passes after it).
    #[test]
    fn limits() {
        let nested = |n: usize| format!("{}x{}", "(".repeat(n), ")".repeat(n));
        assert!(parse(&nested(MAX_DEPTH), 0).is_ok());
        let e = parse(&nested(100), 0).unwrap_err();
        assert_eq!((e.span, e.message.contains("deeper than 64")), (MAX_DEPTH..MAX_DEPTH + 1, true), "the 65th `(`");
        assert!(parse(&format!("{}x", "-".repeat(100)), 0).unwrap_err().message.contains("deeper than 64"));
        for huge in [nested(10_000), format!("{}x", "-".repeat(100_000))] {
            assert!(parse(&huge, 0).unwrap_err().message.contains("more than 2000 tokens"));
        }
        assert!(parse(&format!("{}(x)", "sin(".repeat(70)), 0).unwrap_err().message.contains("deeper than 64"));
        let terms = |n: usize| vec!["x"; n].join("+");
        let ok = parse(&terms(MAX_TOKENS / 2), 0).unwrap();
        assert_eq!(ok.eval(&|_| 1.0), (MAX_TOKENS / 2) as f64);
        let e = parse(&terms(200_000), 0).unwrap_err();
        assert_eq!((e.span.start, e.message.contains("more than 2000 tokens")), (MAX_TOKENS, true), "the 2001st token, one byte each");
    }

    #[test]
    fn constants_that_are_not_finite() {
        let why = |s: &str| parse(s, 0).unwrap().non_finite();
        assert_eq!(why("l/0").as_deref(), Some("it divides by zero"));
        assert_eq!(why("l/(2 - 2)").as_deref(), Some("it divides by zero"));
        assert_eq!(why("1e308*10").as_deref(), Some("it evaluates to inf"));
        assert_eq!(why("sqrt(-1) + l").as_deref(), Some("it evaluates to NaN"));
        assert_eq!(why("l + 0^-1").as_deref(), Some("it evaluates to inf"));
        assert_eq!(why("l/(x - x)"), None, "not a constant: the symbolic engine may cancel it, or not");
        assert_eq!(why("sin(l)/2 + pi"), None);
    }
}
