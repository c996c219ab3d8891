//! The expression language of a plant from equations (`docs/plants.md`, "A plant from
//! equations"): numbers, names, `+ - * / ^`, unary minus, parentheses and calls of the
//! functions of [`Func`], parsed once into an arena whose nodes come after their operands
//! (post-order), so that everything after the parser walks it in one loop, never by recursion.
//!
//! ```text
//! expr    = term { ("+" | "-") term }
//! term    = factor { ("*" | "/") factor }
//! factor  = "-" factor | power
//! power   = primary [ "^" factor ]          (right-associative: 2^3^2 = 2^9; -x^2 = -(x^2))
//! primary = number | name | name "(" expr { "," expr } ")" | "(" expr ")"
//! ```
//!
//! The parser's recursion is bounded by [`MAX_DEPTH`] and its input by [`MAX_LENGTH`]: a
//! hostile expression is an error, never a stack overflow.

use std::fmt;

/// The longest expression, in characters.
pub const MAX_LENGTH: usize = 10_000;

/// The deepest nesting of parentheses, calls, unary minus and exponents.
pub const MAX_DEPTH: usize = 64;

/// A function of the language.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Func {
    /// `sin(x)`, x in rad.
    Sin,
    /// `cos(x)`, x in rad.
    Cos,
    /// `tan(x)`, x in rad.
    Tan,
    /// `exp(x)`.
    Exp,
    /// `log(x)`, the natural logarithm.
    Log,
    /// `sqrt(x)`.
    Sqrt,
    /// `abs(x)`.
    Abs,
    /// `tanh(x)`.
    Tanh,
    /// `atan2(y, x)`, the angle of the point `(x, y)` (rad).
    Atan2,
    /// `min(a, b)`.
    Min,
    /// `max(a, b)`.
    Max,
}

impl Func {
    /// Every function, by its name in the language.
    pub const ALL: [(&'static str, Func); 11] = [
        ("sin", Func::Sin),
        ("cos", Func::Cos),
        ("tan", Func::Tan),
        ("exp", Func::Exp),
        ("log", Func::Log),
        ("sqrt", Func::Sqrt),
        ("abs", Func::Abs),
        ("tanh", Func::Tanh),
        ("atan2", Func::Atan2),
        ("min", Func::Min),
        ("max", Func::Max),
    ];

    /// The function of that name.
    pub fn named(name: &str) -> Option<Func> {
        Self::ALL.iter().find(|(n, _)| *n == name).map(|&(_, f)| f)
    }

    /// Its name in the language.
    pub fn name(self) -> &'static str {
        Self::ALL.iter().find(|(_, f)| *f == self).map(|&(n, _)| n).expect("every function is named")
    }

    /// How many arguments it takes.
    pub fn arity(self) -> usize {
        match self {
            Func::Atan2 | Func::Min | Func::Max => 2,
            _ => 1,
        }
    }
}

/// A binary operator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BinOp {
    /// `a + b`.
    Add,
    /// `a - b`.
    Sub,
    /// `a * b`.
    Mul,
    /// `a / b`.
    Div,
    /// `a ^ b`.
    Pow,
}

/// One node of a parsed expression; operands are indices of earlier nodes.
#[derive(Debug, Clone, PartialEq)]
pub enum Node {
    /// A number literal.
    Number(f64),
    /// A name: a state, an actuator, a parameter or `pi`.
    Name(String),
    /// Unary minus of the node at the index.
    Neg(usize),
    /// An operator on the nodes at the two indices (left, right).
    Binary(BinOp, usize, usize),
    /// A function applied to the nodes at the indices, in argument order.
    Call(Func, Vec<usize>),
}

/// A parsed expression: its nodes in post-order (the last is the root), each with the
/// column (1-based, in characters) where it starts.
#[derive(Debug, Clone, PartialEq)]
pub struct Expr {
    nodes: Vec<(Node, usize)>,
}

impl Expr {
    /// The nodes in post-order with their columns.
    pub fn nodes(&self) -> &[(Node, usize)] {
        &self.nodes
    }
}

/// Why an expression does not parse, and where.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParseError {
    /// 1-based column, in characters.
    pub column: usize,
    /// What is wrong there.
    pub message: String,
}

impl fmt::Display for ParseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "syntax error at column {}: {}", self.column, self.message)
    }
}

#[derive(Debug, Clone, PartialEq)]
enum Token {
    Number(f64),
    Name(String),
    Op(char),
    End,
}

impl fmt::Display for Token {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Token::Number(v) => write!(f, "the number {v}"),
            Token::Name(n) => write!(f, "`{n}`"),
            Token::Op(c) => write!(f, "`{c}`"),
            Token::End => write!(f, "the end"),
        }
    }
}

/// The tokens of `text` with their columns.
fn tokens(text: &str) -> Result<Vec<(Token, usize)>, ParseError> {
    let chars: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        let column = i + 1;
        if c.is_whitespace() {
            i += 1;
        } else if c.is_ascii_digit() || (c == '.' && chars.get(i + 1).is_some_and(char::is_ascii_digit)) {
            let start = i;
            while i < chars.len() && (chars[i].is_ascii_digit() || chars[i] == '.') {
                i += 1;
            }
            if i < chars.len() && (chars[i] == 'e' || chars[i] == 'E') {
                let mut j = i + 1;
                if j < chars.len() && (chars[j] == '+' || chars[j] == '-') {
                    j += 1;
                }
                if j < chars.len() && chars[j].is_ascii_digit() {
                    i = j;
                    while i < chars.len() && chars[i].is_ascii_digit() {
                        i += 1;
                    }
                }
            }
            let literal: String = chars[start..i].iter().collect();
            let value: f64 =
                literal.parse().map_err(|_| ParseError { column, message: format!("`{literal}` is not a number") })?;
            if !value.is_finite() {
                return Err(ParseError { column, message: format!("`{literal}` is too large for a number") });
            }
            out.push((Token::Number(value), column));
        } else if c.is_ascii_alphabetic() || c == '_' {
            let start = i;
            while i < chars.len() && (chars[i].is_ascii_alphanumeric() || chars[i] == '_') {
                i += 1;
            }
            out.push((Token::Name(chars[start..i].iter().collect()), column));
        } else if "+-*/^(),".contains(c) {
            out.push((Token::Op(c), column));
            i += 1;
        } else {
            return Err(ParseError { column, message: format!("unexpected character `{c}`") });
        }
    }
    out.push((Token::End, chars.len() + 1));
    Ok(out)
}

/// Parses one expression.
pub fn parse(text: &str) -> Result<Expr, ParseError> {
    let length = text.chars().count();
    if length > MAX_LENGTH {
        return Err(ParseError {
            column: MAX_LENGTH + 1,
            message: format!("the expression is {length} characters long, more than the {MAX_LENGTH} allowed"),
        });
    }
    let tokens = tokens(text)?;
    let mut parser = Parser { tokens, at: 0, nodes: Vec::new() };
    if parser.peek() == &Token::End {
        return Err(ParseError { column: 1, message: "the expression is empty".into() });
    }
    parser.expr(0)?;
    match parser.peek() {
        Token::End => Ok(Expr { nodes: parser.nodes }),
        Token::Op(')') => Err(parser.error("a `)` without its `(`".into())),
        other => {
            let message = format!("expected an operator, found {other}");
            Err(parser.error(message))
        }
    }
}

struct Parser {
    tokens: Vec<(Token, usize)>,
    at: usize,
    nodes: Vec<(Node, usize)>,
}

impl Parser {
    fn peek(&self) -> &Token {
        &self.tokens[self.at].0
    }

    fn column(&self) -> usize {
        self.tokens[self.at].1
    }

    fn error(&self, message: String) -> ParseError {
        ParseError { column: self.column(), message }
    }

    fn push(&mut self, node: Node, column: usize) -> usize {
        self.nodes.push((node, column));
        self.nodes.len() - 1
    }

    fn deeper(&self, depth: usize) -> Result<usize, ParseError> {
        if depth >= MAX_DEPTH {
            Err(self.error(format!("nested more than {MAX_DEPTH} levels deep")))
        } else {
            Ok(depth + 1)
        }
    }

    fn expr(&mut self, depth: usize) -> Result<usize, ParseError> {
        let column = self.column();
        let mut left = self.term(depth)?;
        while let Token::Op(c @ ('+' | '-')) = *self.peek() {
            self.at += 1;
            let right = self.term(depth)?;
            let op = if c == '+' { BinOp::Add } else { BinOp::Sub };
            left = self.push(Node::Binary(op, left, right), column);
        }
        Ok(left)
    }

    fn term(&mut self, depth: usize) -> Result<usize, ParseError> {
        let column = self.column();
        let mut left = self.factor(depth)?;
        while let Token::Op(c @ ('*' | '/')) = *self.peek() {
            self.at += 1;
            let right = self.factor(depth)?;
            let op = if c == '*' { BinOp::Mul } else { BinOp::Div };
            left = self.push(Node::Binary(op, left, right), column);
        }
        Ok(left)
    }

    fn factor(&mut self, depth: usize) -> Result<usize, ParseError> {
        let column = self.column();
        if self.peek() == &Token::Op('-') {
            let depth = self.deeper(depth)?;
            self.at += 1;
            let operand = self.factor(depth)?;
            return Ok(self.push(Node::Neg(operand), column));
        }
        let base = self.primary(depth)?;
        if self.peek() == &Token::Op('^') {
            let depth = self.deeper(depth)?;
            self.at += 1;
            let exponent = self.factor(depth)?;
            return Ok(self.push(Node::Binary(BinOp::Pow, base, exponent), column));
        }
        Ok(base)
    }

    fn expect(&mut self, c: char, what: &str) -> Result<(), ParseError> {
        if self.peek() == &Token::Op(c) {
            self.at += 1;
            Ok(())
        } else {
            let message = format!("expected `{c}` {what}, found {}", self.peek());
            Err(self.error(message))
        }
    }

    fn primary(&mut self, depth: usize) -> Result<usize, ParseError> {
        let column = self.column();
        match self.peek().clone() {
            Token::Number(v) => {
                self.at += 1;
                Ok(self.push(Node::Number(v), column))
            }
            Token::Name(name) => {
                self.at += 1;
                if self.peek() != &Token::Op('(') {
                    return Ok(self.push(Node::Name(name), column));
                }
                let Some(func) = Func::named(&name) else {
                    let known: Vec<&str> = Func::ALL.iter().map(|(n, _)| *n).collect();
                    return Err(ParseError {
                        column,
                        message: format!("unknown function `{name}`; the functions are {}", known.join(", ")),
                    });
                };
                let depth = self.deeper(depth)?;
                self.at += 1;
                let mut args = vec![self.expr(depth)?];
                while self.peek() == &Token::Op(',') {
                    self.at += 1;
                    args.push(self.expr(depth)?);
                }
                self.expect(')', &format!("to close the call of `{name}`"))?;
                if args.len() != func.arity() {
                    let n = func.arity();
                    return Err(ParseError {
                        column,
                        message: format!(
                            "`{name}` takes {n} argument{}, not {}",
                            if n == 1 { "" } else { "s" },
                            args.len()
                        ),
                    });
                }
                Ok(self.push(Node::Call(func, args), column))
            }
            Token::Op('(') => {
                let depth = self.deeper(depth)?;
                self.at += 1;
                let inner = self.expr(depth)?;
                self.expect(')', "to close the `(`")?;
                Ok(inner)
            }
            other => {
                let message = match other {
                    Token::End => "the expression ends where an operand was expected".to_owned(),
                    other => format!("expected a number, a name or `(`, found {other}"),
                };
                Err(self.error(message))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(text: &str) -> ParseError {
        parse(text).unwrap_err()
    }

    #[test]
    fn precedence_and_associativity() {
        let e = parse("-x^2").unwrap();
        assert!(matches!(e.nodes().last().unwrap().0, Node::Neg(_)));
        let e = parse("2^3^2").unwrap();
        // The root is 2 ^ (3 ^ 2).
        let (Node::Binary(BinOp::Pow, base, exp), _) = e.nodes().last().unwrap() else { panic!() };
        assert_eq!(e.nodes()[*base].0, Node::Number(2.0));
        assert!(matches!(e.nodes()[*exp].0, Node::Binary(BinOp::Pow, ..)));
        let e = parse("a - b - c").unwrap();
        let (Node::Binary(BinOp::Sub, left, _), _) = e.nodes().last().unwrap() else { panic!() };
        assert!(matches!(e.nodes()[*left].0, Node::Binary(BinOp::Sub, ..)));
        assert!(parse("2^-x").is_ok());
        assert!(parse("1.5e-3 * .5 + 2E+2").is_ok());
    }

    #[test]
    fn errors_say_where() {
        assert_eq!(err("V +* 2").column, 4);
        assert_eq!(err("(V + 2").column, 7);
        assert_eq!(err("V + 2)").column, 6);
        assert_eq!(err("2 V").column, 3);
        assert_eq!(err("V # 2").column, 3);
        assert_eq!(err("").column, 1);
        assert_eq!(err("1e999").column, 1);
        assert!(err("sinh(V)").message.contains("unknown function `sinh`"));
        assert!(err("atan2(V)").message.contains("takes 2 arguments, not 1"));
        let deep = format!("{}V{}", "(".repeat(100_000), ")".repeat(100_000));
        assert!(err(&deep).message.contains("characters long"));
        let deep = format!("{}V{}", "(".repeat(1000), ")".repeat(1000));
        assert_eq!(err(&deep).column, MAX_DEPTH + 1);
        assert!(err(&"-".repeat(5000)).message.contains("nested"));
    }
}
