//! Parsed expressions compiled into one tape: a list of instructions, each writing the slot
//! of its own index from earlier slots, evaluated in one loop over any [`Number`].
//!
//! Compiling resolves the names (states, actuators, constants, `pi`), folds every
//! constant subexpression (with the same functions the evaluation uses), shares common
//! subexpressions (`cos(gamma)` in two rates is computed once), computes `sin` and `cos` of
//! one argument in one reduction, drops what no output reads, and puts first every
//! instruction that depends on no actuator: that part is evaluated once per state
//! ([`super::EquationPlant`] keeps it, as the native UAV keeps its state's terms), the rest
//! once per input, over `f64` or with derivatives.

use std::collections::HashMap;

use super::number::Number;
use super::parse::{BinOp, Expr, Func, Node};

/// The most instructions one tape may hold.
pub const MAX_INSTRUCTIONS: usize = 100_000;

/// One instruction; operands are slots of earlier instructions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Instr {
    /// A constant.
    Const(f64),
    /// The state `x_i`.
    State(u32),
    /// The delivered actuator value `sigma_i u_i` (eq. 2).
    Input(u32),
    /// `-a`.
    Neg(u32),
    /// `a + b`.
    Add(u32, u32),
    /// `a - b`.
    Sub(u32, u32),
    /// `a * b`.
    Mul(u32, u32),
    /// `a / b`.
    Div(u32, u32),
    /// `a^n` for a constant integer `n`.
    Powi(u32, i32),
    /// `a^p` for a constant `p`.
    Powf(u32, f64),
    /// `a^b` for a variable `b`.
    Pow(u32, u32),
    /// `sin(a)` into this slot and `cos(a)` into the next, which holds [`Instr::Cos`].
    SinCos(u32),
    /// The cosine written by the [`Instr::SinCos`] before it.
    Cos,
    /// `tan(a)`.
    Tan(u32),
    /// `exp(a)`.
    Exp(u32),
    /// The natural logarithm of `a`.
    Ln(u32),
    /// `sqrt(a)`.
    Sqrt(u32),
    /// `|a|`.
    Abs(u32),
    /// `tanh(a)`.
    Tanh(u32),
    /// `atan2(a, b)`, the angle of the point `(b, a)`.
    Atan2(u32, u32),
    /// `min(a, b)`.
    Min(u32, u32),
    /// `max(a, b)`.
    Max(u32, u32),
}

impl Instr {
    /// The operands.
    fn operands(&self) -> ([u32; 2], usize) {
        use Instr::*;
        match *self {
            Const(_) | State(_) | Input(_) | Cos => ([0, 0], 0),
            Neg(a) | Powi(a, _) | Powf(a, _) | SinCos(a) | Tan(a) | Exp(a) | Ln(a) | Sqrt(a) | Abs(a) | Tanh(a) => {
                ([a, 0], 1)
            }
            Add(a, b) | Sub(a, b) | Mul(a, b) | Div(a, b) | Pow(a, b) | Atan2(a, b) | Min(a, b) | Max(a, b) => {
                ([a, b], 2)
            }
        }
    }

    /// The same instruction with its operands renumbered.
    fn renumbered(self, map: &[u32]) -> Self {
        use Instr::*;
        let m = |s: u32| map[s as usize];
        match self {
            Const(_) | State(_) | Input(_) | Cos => self,
            Neg(a) => Neg(m(a)),
            Add(a, b) => Add(m(a), m(b)),
            Sub(a, b) => Sub(m(a), m(b)),
            Mul(a, b) => Mul(m(a), m(b)),
            Div(a, b) => Div(m(a), m(b)),
            Powi(a, n) => Powi(m(a), n),
            Powf(a, p) => Powf(m(a), p),
            Pow(a, b) => Pow(m(a), m(b)),
            SinCos(a) => SinCos(m(a)),
            Tan(a) => Tan(m(a)),
            Exp(a) => Exp(m(a)),
            Ln(a) => Ln(m(a)),
            Sqrt(a) => Sqrt(m(a)),
            Abs(a) => Abs(m(a)),
            Tanh(a) => Tanh(m(a)),
            Atan2(a, b) => Atan2(m(a), m(b)),
            Min(a, b) => Min(m(a), m(b)),
            Max(a, b) => Max(m(a), m(b)),
        }
    }

    /// A key under which equal instructions meet (constants by their bits).
    fn key(&self) -> (u8, u32, u32, u64) {
        use Instr::*;
        match *self {
            Const(v) => (0, 0, 0, v.to_bits()),
            State(i) => (1, i, 0, 0),
            Input(i) => (2, i, 0, 0),
            Neg(a) => (3, a, 0, 0),
            Add(a, b) => (4, a, b, 0),
            Sub(a, b) => (5, a, b, 0),
            Mul(a, b) => (6, a, b, 0),
            Div(a, b) => (7, a, b, 0),
            Powi(a, n) => (8, a, 0, n as u64),
            Powf(a, p) => (9, a, 0, p.to_bits()),
            Pow(a, b) => (10, a, b, 0),
            SinCos(a) => (11, a, 0, 0),
            Cos => (12, 0, 0, 0),
            Tan(a) => (13, a, 0, 0),
            Exp(a) => (14, a, 0, 0),
            Ln(a) => (15, a, 0, 0),
            Sqrt(a) => (16, a, 0, 0),
            Abs(a) => (17, a, 0, 0),
            Tanh(a) => (18, a, 0, 0),
            Atan2(a, b) => (19, a, b, 0),
            Min(a, b) => (20, a, b, 0),
            Max(a, b) => (21, a, b, 0),
        }
    }
}

/// What a name stands for in the expressions being compiled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Symbol {
    /// The state at this position.
    State(usize),
    /// The actuator at this position (its delivered value `sigma_i u_i`).
    Actuator(usize),
    /// A parameter's value, or `pi`.
    Constant(f64),
}

/// Why an expression does not compile: which one (its index in the list), where, what.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CompileError {
    /// The expression's index in the list compiled.
    pub expr: usize,
    /// 1-based column, in characters, in that expression.
    pub column: usize,
    /// What is wrong there.
    pub message: String,
}

/// The compiled expressions.
#[derive(Debug, Clone, PartialEq)]
pub struct Tape {
    instrs: Vec<Instr>,
    /// `instrs[..split]` depend on no actuator.
    split: usize,
    /// The slot of each expression's value.
    outputs: Vec<u32>,
    states: usize,
    actuators: usize,
}

/// The value of slot `s` while the slots from `offset` on are being written into `own`
/// (those before it are `lower`, constants to this pass).
#[inline(always)]
fn read<T: Number>(s: u32, offset: usize, lower: &[f64], own: &[T]) -> T {
    let s = s as usize;
    if s < offset {
        T::constant(lower[s])
    } else {
        own[s - offset]
    }
}

/// The value of a non-load instruction, its operands read by `r` (one dispatch per
/// instruction: the evaluation's inner loop).
#[inline(always)]
fn apply<T: Number>(instr: &Instr, r: impl Fn(u32) -> T) -> T {
    use Instr::*;
    match *instr {
        Neg(a) => -r(a),
        Add(a, b) => r(a) + r(b),
        Sub(a, b) => r(a) - r(b),
        Mul(a, b) => r(a) * r(b),
        Div(a, b) => r(a) / r(b),
        Powi(a, n) => r(a).powi(n),
        Powf(a, p) => r(a).powf(p),
        Pow(a, b) => r(a).powd(r(b)),
        SinCos(a) => r(a).sin_cos().0,
        Tan(a) => r(a).tan(),
        Exp(a) => r(a).exp(),
        Ln(a) => r(a).ln(),
        Sqrt(a) => r(a).sqrt(),
        Abs(a) => r(a).abs(),
        Tanh(a) => r(a).tanh(),
        Atan2(a, b) => r(a).atan2(r(b)),
        Min(a, b) => r(a).min(r(b)),
        Max(a, b) => r(a).max(r(b)),
        Const(_) | State(_) | Input(_) | Cos => unreachable!("loads have no operands"),
    }
}

impl Tape {
    /// Compiles `exprs` with the names of `resolve` (and `pi`) into one tape over
    /// `states` states and `actuators` actuators; `known` are the names a misspelt one is
    /// compared with.
    pub fn compile(
        exprs: &[&Expr],
        states: usize,
        actuators: usize,
        resolve: impl Fn(&str) -> Option<Symbol>,
        known: &[&str],
    ) -> Result<Self, CompileError> {
        let mut b = Builder::default();
        let mut outputs = Vec::with_capacity(exprs.len());
        for (index, expr) in exprs.iter().enumerate() {
            let nodes = expr.nodes();
            let mut slots: Vec<u32> = Vec::with_capacity(nodes.len());
            for (node, column) in nodes {
                let error = |message: String| CompileError { expr: index, column: *column, message };
                let slot = match node {
                    Node::Number(v) => b.emit(Instr::Const(*v)),
                    Node::Name(name) => match (name.as_str(), resolve(name)) {
                        (_, Some(Symbol::State(i))) => b.emit(Instr::State(i as u32)),
                        (_, Some(Symbol::Actuator(i))) => b.emit(Instr::Input(i as u32)),
                        (_, Some(Symbol::Constant(v))) => b.emit(Instr::Const(v)),
                        ("pi", None) => b.emit(Instr::Const(std::f64::consts::PI)),
                        (_, None) => return Err(error(unknown(name, known))),
                    },
                    Node::Neg(a) => b.unary(Instr::Neg(slots[*a])),
                    Node::Binary(op, l, r) => {
                        let (l, r) = (slots[*l], slots[*r]);
                        match op {
                            BinOp::Add => b.binary(Instr::Add(l, r)),
                            BinOp::Sub => b.binary(Instr::Sub(l, r)),
                            BinOp::Mul => b.binary(Instr::Mul(l, r)),
                            BinOp::Div => b.binary(Instr::Div(l, r)),
                            BinOp::Pow => b.power(l, r),
                        }
                    }
                    Node::Call(func, args) => {
                        let a = slots[args[0]];
                        match func {
                            Func::Sin => b.sin_cos(a, false),
                            Func::Cos => b.sin_cos(a, true),
                            Func::Tan => b.unary(Instr::Tan(a)),
                            Func::Exp => b.unary(Instr::Exp(a)),
                            Func::Log => b.unary(Instr::Ln(a)),
                            Func::Sqrt => b.unary(Instr::Sqrt(a)),
                            Func::Abs => b.unary(Instr::Abs(a)),
                            Func::Tanh => b.unary(Instr::Tanh(a)),
                            Func::Atan2 => b.binary(Instr::Atan2(a, slots[args[1]])),
                            Func::Min => b.binary(Instr::Min(a, slots[args[1]])),
                            Func::Max => b.binary(Instr::Max(a, slots[args[1]])),
                        }
                    }
                };
                if b.instrs.len() > MAX_INSTRUCTIONS {
                    return Err(error(format!("the equations need more than {MAX_INSTRUCTIONS} operations")));
                }
                slots.push(slot);
            }
            outputs.push(*slots.last().expect("a parsed expression has a node"));
        }
        Ok(b.finish(outputs, states, actuators))
    }

    /// How many values it computes.
    pub fn outputs(&self) -> usize {
        self.outputs.len()
    }

    /// How many slots an evaluation writes.
    pub fn len(&self) -> usize {
        self.instrs.len()
    }

    /// Whether it computes nothing.
    pub fn is_empty(&self) -> bool {
        self.instrs.is_empty()
    }

    /// How many of the slots depend on no actuator (the first ones).
    pub fn split(&self) -> usize {
        self.split
    }

    /// Whether any output reads state `i`.
    pub fn reads_state(&self, i: usize) -> bool {
        self.instrs.contains(&Instr::State(i as u32))
    }

    /// Whether any output reads actuator `i`.
    pub fn reads_actuator(&self, i: usize) -> bool {
        self.instrs.contains(&Instr::Input(i as u32))
    }

    /// Whether output `k` depends on an actuator.
    pub fn output_reads_actuator(&self, k: usize) -> bool {
        self.outputs[k] as usize >= self.split
    }

    /// The value of each output of a tape that reads neither states nor actuators.
    pub fn constants(&self) -> Vec<f64> {
        let mut values = vec![0.0; self.len()];
        self.run(0..self.len(), 0, &[], &mut values, &[], &[]);
        self.outputs.iter().map(|&s| values[s as usize]).collect()
    }

    /// Evaluates `instrs[range]` into `own` (slot `s` at `own[s - offset]`; the slots
    /// before `offset` are read from `lower` as constants), with states `x` and actuator
    /// values `a`.
    #[inline]
    pub fn run<T: Number>(
        &self,
        range: std::ops::Range<usize>,
        offset: usize,
        lower: &[f64],
        own: &mut [T],
        x: &[T],
        a: &[T],
    ) {
        let mut i = range.start;
        while i < range.end {
            let instr = &self.instrs[i];
            let value = match *instr {
                Instr::Const(v) => T::constant(v),
                Instr::State(k) => x[k as usize],
                Instr::Input(k) => a[k as usize],
                Instr::SinCos(s) => {
                    let (sin, cos) = read(s, offset, lower, own).sin_cos();
                    own[i + 1 - offset] = cos;
                    own[i - offset] = sin;
                    i += 2;
                    continue;
                }
                Instr::Cos => unreachable!("a cosine is written by its SinCos"),
                _ => {
                    let own = &*own;
                    apply(instr, |s| read(s, offset, lower, own))
                }
            };
            own[i - offset] = value;
            i += 1;
        }
    }

    /// Output `k` after a pass that wrote the slots from `offset` into `own`.
    #[inline]
    pub fn output<T: Number>(&self, k: usize, offset: usize, lower: &[f64], own: &[T]) -> T {
        read(self.outputs[k], offset, lower, own)
    }

    /// The dimensions it was compiled for: states and actuators.
    pub fn dimensions(&self) -> (usize, usize) {
        (self.states, self.actuators)
    }
}

/// `unknown name `X``, with the nearest known name when one is near.
fn unknown(name: &str, known: &[&str]) -> String {
    let nearest = known
        .iter()
        .map(|k| (distance(&name.to_lowercase(), &k.to_lowercase()), *k))
        .filter(|&(d, k)| d <= 2.max(k.chars().count() / 3))
        .min_by_key(|&(d, _)| d);
    match nearest {
        Some((_, k)) => format!("unknown name `{name}`; did you mean `{k}`?"),
        None if known.is_empty() => format!("unknown name `{name}`"),
        None => format!("unknown name `{name}`; the names are {}", known.join(", ")),
    }
}

/// The Levenshtein distance of `a` and `b`.
fn distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let above = row[j + 1];
            row[j + 1] = (above + 1).min(row[j] + 1).min(diagonal + usize::from(ca != cb));
            diagonal = above;
        }
    }
    row[b.len()]
}

/// The tape under construction: instructions in the order made, each made once.
#[derive(Default)]
struct Builder {
    instrs: Vec<Instr>,
    made: HashMap<(u8, u32, u32, u64), u32>,
}

impl Builder {
    fn emit(&mut self, instr: Instr) -> u32 {
        if let Some(&slot) = self.made.get(&instr.key()) {
            return slot;
        }
        let slot = self.instrs.len() as u32;
        self.instrs.push(instr);
        self.made.insert(instr.key(), slot);
        slot
    }

    fn constant(&self, slot: u32) -> Option<f64> {
        match self.instrs[slot as usize] {
            Instr::Const(v) => Some(v),
            _ => None,
        }
    }

    /// A one-operand instruction, folded when its operand is a constant.
    fn unary(&mut self, instr: Instr) -> u32 {
        let ([a, _], _) = instr.operands();
        match self.constant(a) {
            Some(v) => self.emit(Instr::Const(apply(&instr, |_| v))),
            None => self.emit(instr),
        }
    }

    /// A two-operand instruction, folded when both are constants.
    fn binary(&mut self, instr: Instr) -> u32 {
        let ([a, b], _) = instr.operands();
        match (self.constant(a), self.constant(b)) {
            (Some(x), Some(y)) => self.emit(Instr::Const(apply(&instr, |s| if s == a { x } else { y }))),
            _ => self.emit(instr),
        }
    }

    /// `base^exponent`: by multiplications for a small integer constant exponent.
    fn power(&mut self, base: u32, exponent: u32) -> u32 {
        match self.constant(exponent) {
            Some(p) if p.fract() == 0.0 && p.abs() <= 64.0 => self.unary(Instr::Powi(base, p as i32)),
            Some(p) => self.unary(Instr::Powf(base, p)),
            None => self.binary(Instr::Pow(base, exponent)),
        }
    }

    /// `sin(a)` or `cos(a)`: both from one [`Instr::SinCos`].
    fn sin_cos(&mut self, a: u32, cos: bool) -> u32 {
        if let Some(v) = self.constant(a) {
            let (s, c) = Number::sin_cos(v);
            return self.emit(Instr::Const(if cos { c } else { s }));
        }
        let key = Instr::SinCos(a).key();
        let slot = match self.made.get(&key) {
            Some(&slot) => slot,
            None => {
                let slot = self.instrs.len() as u32;
                self.instrs.push(Instr::SinCos(a));
                self.instrs.push(Instr::Cos);
                self.made.insert(key, slot);
                slot
            }
        };
        slot + u32::from(cos)
    }

    /// Drops what no output reads and puts first what depends on no actuator.
    fn finish(self, outputs: Vec<u32>, states: usize, actuators: usize) -> Tape {
        let n = self.instrs.len();
        let mut live = vec![false; n];
        for &o in &outputs {
            live[o as usize] = true;
        }
        for i in (0..n).rev() {
            if !live[i] {
                continue;
            }
            if self.instrs[i] == Instr::Cos {
                live[i - 1] = true;
            }
            let (ops, k) = self.instrs[i].operands();
            for &p in &ops[..k] {
                live[p as usize] = true;
            }
        }
        for i in 0..n {
            if matches!(self.instrs[i], Instr::SinCos(_)) && live[i] {
                live[i + 1] = true;
            }
        }
        // Whether each instruction depends on an actuator (operands come first).
        let mut input = vec![false; n];
        for i in 0..n {
            input[i] = match self.instrs[i] {
                Instr::Input(_) => true,
                Instr::Cos => input[i - 1],
                instr => {
                    let (ops, k) = instr.operands();
                    ops[..k].iter().any(|&p| input[p as usize])
                }
            };
        }
        let order: Vec<usize> =
            (0..n).filter(|&i| live[i] && !input[i]).chain((0..n).filter(|&i| live[i] && input[i])).collect();
        let split = order.iter().filter(|&&i| !input[i]).count();
        let mut map = vec![u32::MAX; n];
        for (new, &old) in order.iter().enumerate() {
            map[old] = new as u32;
        }
        let instrs = order.iter().map(|&old| self.instrs[old].renumbered(&map)).collect();
        let outputs = outputs.iter().map(|&o| map[o as usize]).collect();
        Tape { instrs, split, outputs, states, actuators }
    }
}

#[cfg(test)]
mod tests {
    use super::super::parse::parse;
    use super::*;

    fn tape(texts: &[&str]) -> Result<Tape, CompileError> {
        let exprs: Vec<Expr> = texts.iter().map(|t| parse(t).unwrap()).collect();
        let refs: Vec<&Expr> = exprs.iter().collect();
        let resolve = |name: &str| match name {
            "x" => Some(Symbol::State(0)),
            "y" => Some(Symbol::State(1)),
            "u" => Some(Symbol::Actuator(0)),
            "k" => Some(Symbol::Constant(2.0)),
            _ => None,
        };
        Tape::compile(&refs, 2, 1, resolve, &["x", "y", "u", "k"])
    }

    fn eval(t: &Tape, x: [f64; 2], u: f64) -> Vec<f64> {
        let mut v = vec![0.0; t.len()];
        t.run(0..t.len(), 0, &[], &mut v, &x, &[u]);
        (0..t.outputs()).map(|k| t.output(k, 0, &[], &v)).collect()
    }

    #[test]
    fn folds_shares_and_orders() {
        // k*pi folds; cos(x) is shared with sin(x) in one SinCos; u's part comes last.
        let t = tape(&["k*pi*sin(x) + u*cos(x)", "cos(x)*u - y^2"]).unwrap();
        let sincos = t.instrs.iter().filter(|i| matches!(i, Instr::SinCos(_))).count();
        assert_eq!(sincos, 1);
        assert!(t.instrs[..t.split].iter().all(|i| !matches!(i, Instr::Input(_))));
        assert!(t.instrs.contains(&Instr::Const(2.0 * std::f64::consts::PI)));
        assert!(!t.instrs.contains(&Instr::Const(2.0)), "the folded operand is dropped");
        let (x, y, u) = (0.3_f64, -1.5_f64, 4.0_f64);
        let (s, c) = crate::math::sin_cos(x);
        assert_eq!(eval(&t, [x, y], u), vec![2.0 * std::f64::consts::PI * s + u * c, c * u - y * y]);
    }

    #[test]
    fn unknown_names_suggest_the_nearest() {
        let e = tape(&["x + yy"]).unwrap_err();
        assert_eq!((e.expr, e.column), (0, 5));
        assert_eq!(e.message, "unknown name `yy`; did you mean `y`?");
        let e = tape(&["x", "K * x"]).unwrap_err();
        assert_eq!(e.expr, 1);
        assert!(e.message.contains("did you mean `k`"), "{}", e.message);
        assert!(tape(&["zzzzzz"]).unwrap_err().message.contains("the names are x, y, u, k"));
    }

    #[test]
    fn powers() {
        let t = tape(&["x^2", "x^-1", "x^0.5", "x^y", "2^3^2"]).unwrap();
        let got = eval(&t, [3.0, 2.0], 0.0);
        assert_eq!(got, vec![9.0, 1.0 / 3.0, crate::math::powf(3.0, 0.5), 9.0, 512.0]);
    }
}
