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

use std::ops::Range;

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
    let mut p = Parser { tokens: &tokens, pos: 0, end: offset + text.len() };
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
        if self.eat_op('-') {
            return Ok(Ast::Neg(Box::new(self.unary()?)));
        }
        if self.eat_op('+') {
            return self.unary();
        }
        self.power()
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
                let inner = self.sum()?;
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
                        let arg = self.sum()?;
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
}
