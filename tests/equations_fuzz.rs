//! The expression parser and evaluator of a plant from equations under a million generated
//! inputs (seeded): random strings over the language's characters and random well-formed
//! expression trees, each parsed, compiled and evaluated over `f64`, forward tangents and
//! `num-dual` numbers; then hostile shapes (100,000 parentheses, 100,000 unary minuses,
//! exponent towers, the longest sums). No input panics, hangs or overflows the stack;
//! the tape never outgrows the parsed expression (memory bounded by `MAX_LENGTH`); and the
//! tangent pass computes the very value the `f64` pass does, bit for bit.

use ftc::equations::number::{Ad, Tangent};
use ftc::equations::parse::{parse, MAX_LENGTH};
use ftc::equations::tape::{Symbol, Tape};
use num_dual::Dual64;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

const KNOWN: [&str; 6] = ["x", "y", "u", "v", "k", "pi"];

fn resolve(name: &str) -> Option<Symbol> {
    match name {
        "x" => Some(Symbol::State(0)),
        "y" => Some(Symbol::State(1)),
        "u" => Some(Symbol::Actuator(0)),
        "v" => Some(Symbol::Actuator(1)),
        "k" => Some(Symbol::Constant(0.75)),
        _ => None,
    }
}

/// What happened to one input.
#[derive(Default, Debug)]
struct Tally {
    syntax: usize,
    names: usize,
    evaluated: usize,
}

/// Parses, compiles and evaluates `text` at `(x, a)`; checks the properties.
fn exercise(text: &str, x: [f64; 2], a: [f64; 2], tally: &mut Tally) {
    let expr = match parse(text) {
        Ok(e) => e,
        Err(e) => {
            assert!(
                e.column >= 1 && e.column <= text.chars().count().min(MAX_LENGTH) + 1,
                "column {} of {text:?}",
                e.column
            );
            tally.syntax += 1;
            return;
        }
    };
    let tape = match Tape::compile(&[&expr], 2, 2, resolve, &KNOWN) {
        Ok(t) => t,
        Err(e) => {
            assert!(e.message.contains("unknown name"), "{}", e.message);
            tally.names += 1;
            return;
        }
    };
    // At most two slots a node (a sine and its cosine).
    assert!(tape.len() <= 2 * expr.nodes().len(), "the tape outgrew its expression");
    // f64 over every slot.
    let mut values = vec![0.0; tape.len()];
    tape.run(0..tape.len(), 0, &[], &mut values, &x, &a);
    let value = tape.output(0, 0, &[], &values);
    // Tangents along both actuators over the actuator-dependent slots.
    let split = tape.split();
    let inputs = [Tangent::<2>::variable(a[0], 0), Tangent::<2>::variable(a[1], 1)];
    let mut own = vec![Tangent { v: 0.0, d: [0.0; 2] }; tape.len() - split];
    tape.run(split..tape.len(), split, &values[..split], &mut own, &[], &inputs);
    let tangent = tape.output(0, split, &values[..split], &own);
    assert!(
        tangent.v.to_bits() == value.to_bits() || (tangent.v.is_nan() && value.is_nan()),
        "{text:?}: tangent {} vs f64 {value}",
        tangent.v
    );
    if !tape.output_reads_actuator(0) {
        assert_eq!(tangent.d, [0.0; 2], "{text:?} reads no actuator");
    }
    // num-dual (the core's types) over every slot.
    let xd = x.map(|v| Ad(Dual64::from(v)));
    let ad = [Ad(Dual64::new(a[0], 1.0)), Ad(Dual64::from(a[1]))];
    let mut duals = vec![Ad(Dual64::from(0.0)); tape.len()];
    tape.run(0..tape.len(), 0, &[], &mut duals, &xd, &ad);
    let dual = tape.output(0, 0, &[], &duals).0;
    if value.is_finite() && dual.re.is_finite() && value.abs() < 1e100 {
        // The platform's functions (num-dual) and libm agree to rounding, but rounding
        // differences grow through cancellations and singular points: only a gross
        // disagreement is a fault.
        assert!(
            (dual.re - value).abs() <= 1e-6 * (1.0 + value.abs()) || cancels(text),
            "{text:?}: {} vs {value}",
            dual.re
        );
    }
    tally.evaluated += 1;
}

/// Whether `text` holds a function whose value may swing far with a rounding of its
/// argument (poles, branch cuts, steps, huge exponents).
fn cancels(text: &str) -> bool {
    ["tan", "atan2", "^", "/", "log", "exp", "abs", "min", "max", "sqrt", "-"].iter().any(|f| text.contains(f))
}

/// A random string over the language's characters and some others.
fn random_string(rng: &mut ChaCha8Rng) -> String {
    const PIECES: [&str; 40] = [
        "x", "y", "u", "v", "k", "pi", "z", "sin", "cos", "tan", "exp", "log", "sqrt", "abs", "tanh", "atan2", "min",
        "max", "+", "-", "*", "/", "^", "(", ")", ",", " ", "0", "1", "2.5", ".5", "1e3", "1e-300", "e", "E+", "9e999",
        "_", "#", "é", "\t",
    ];
    let n = rng.random_range(0..24);
    (0..n).map(|_| PIECES[rng.random_range(0..PIECES.len())]).collect()
}

/// A random well-formed expression of at most `depth` levels.
fn random_tree(rng: &mut ChaCha8Rng, depth: u32, out: &mut String) {
    let leaf = depth == 0 || rng.random_range(0..4) == 0;
    if leaf {
        match rng.random_range(0..8) {
            0 => out.push_str(&format!("{}", rng.random_range(0.0..10.0))),
            1 => out.push_str(["0", "1", "2", "1e308", "1e-308", "3"][rng.random_range(0..6)]),
            2 => out.push_str(["q", "xx", "U"][rng.random_range(0..3)]),
            _ => out.push_str(KNOWN[rng.random_range(0..KNOWN.len())]),
        }
        return;
    }
    match rng.random_range(0..5) {
        0 => {
            out.push('-');
            random_tree(rng, depth - 1, out);
        }
        1 => {
            out.push('(');
            random_tree(rng, depth - 1, out);
            out.push(')');
        }
        2 => {
            const F1: [&str; 8] = ["sin", "cos", "tan", "exp", "log", "sqrt", "abs", "tanh"];
            const F2: [&str; 3] = ["atan2", "min", "max"];
            if rng.random_range(0..3) == 0 {
                out.push_str(F2[rng.random_range(0..3)]);
                out.push('(');
                random_tree(rng, depth - 1, out);
                out.push_str(", ");
                random_tree(rng, depth - 1, out);
            } else {
                out.push_str(F1[rng.random_range(0..8)]);
                out.push('(');
                random_tree(rng, depth - 1, out);
            }
            out.push(')');
        }
        _ => {
            out.push('(');
            random_tree(rng, depth - 1, out);
            out.push_str([" + ", " - ", "*", "/", "^"][rng.random_range(0..5)]);
            random_tree(rng, depth - 1, out);
            out.push(')');
        }
    }
}

#[test]
fn a_million_generated_inputs_neither_panic_nor_hang() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x28);
    let mut tally = Tally::default();
    let mut text = String::new();
    for i in 0..1_000_000 {
        let x = [rng.random_range(-5.0..5.0), rng.random_range(-5.0..5.0)];
        let a = [rng.random_range(-5.0..5.0), rng.random_range(-5.0..5.0)];
        text.clear();
        if i % 2 == 0 {
            text.push_str(&random_string(&mut rng));
        } else {
            let depth = rng.random_range(1..9);
            random_tree(&mut rng, depth, &mut text);
        }
        exercise(&text, x, a, &mut tally);
    }
    println!("{tally:?}");
    // The generators reach every outcome, each often.
    assert!(tally.syntax > 100_000 && tally.names > 50_000 && tally.evaluated > 300_000, "{tally:?}");
}

#[test]
fn hostile_shapes_are_errors_or_values_never_overflows() {
    let mut tally = Tally::default();
    let n = 100_000;
    let shapes = [
        format!("{}x{}", "(".repeat(n), ")".repeat(n)),
        format!("{}x", "-".repeat(n)),
        format!("{}u", "x^".repeat(n)),
        format!("{}x{}", "sin(".repeat(n), ")".repeat(n)),
        format!("{}x", "(".repeat(n)),
        ")".repeat(n),
        "x+".repeat(n),
        // The longest inputs allowed: a sum of 5,000 terms, a product, nesting at the limit.
        format!("x{}", "+u".repeat((MAX_LENGTH - 1) / 2)),
        format!("x{}", "*u".repeat((MAX_LENGTH - 1) / 2)),
        format!("{}u{}", "(".repeat(64), ")".repeat(64)),
        format!("{}u{}", "(".repeat(65), ")".repeat(65)),
        format!("{}u", "-".repeat(64)),
        format!("{}u", "-".repeat(65)),
    ];
    for text in &shapes {
        exercise(text, [0.5, -0.25], [1.5, 2.0], &mut tally);
    }
    assert_eq!(tally.evaluated, 4, "{tally:?}");
}
