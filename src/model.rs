//! The bit-accurate model: the datapath's [`Graph`] compiled once into a [`Plan`] (resolved
//! shifts, masks and table references) and interpreted on raw integer codes, exactly as the
//! generated Verilog computes them: every result is formed at its natural width and held in
//! its node's width, so even bits the range analysis proves zero are dropped as the hardware
//! drops them.

use crate::datapath::{Datapath, Signal};
use crate::graph::{Graph, NodeId, Op, Port, RoundMode};

/// The named signals of one evaluation, as raw codes in the formats the datapath gives.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Trace {
    /// s = c².
    pub s: u128,
    /// u = 1 − s.
    pub u: u128,
    /// a = n·u, rounded.
    pub a: u128,
    /// b = a + c + c/4.
    pub b: u128,
    /// The denominator d.
    pub d: u128,
    /// e = floor(log2 d).
    pub e: u32,
    /// m = d·2^−e, truncated.
    pub m: u128,
    /// Table entry.
    pub y0: u128,
    /// Newton products q1.. (index k−1).
    pub q: [u128; 4],
    /// Newton estimates y1.. (index k−1).
    pub y: [u128; 4],
    /// r = y·2^−e.
    pub r: u128,
    /// f = s·r, rounded.
    pub f: u128,
    /// The output, rounded and saturated.
    pub out: u128,
    /// Whether the output was clamped at its maximum.
    pub saturated: bool,
}

impl Trace {
    /// The raw value of any signal.
    pub fn get(&self, signal: Signal) -> u128 {
        match signal {
            Signal::S => self.s,
            Signal::U => self.u,
            Signal::A => self.a,
            Signal::B => self.b,
            Signal::D => self.d,
            Signal::E => self.e as u128,
            Signal::M => self.m,
            Signal::Y0 => self.y0,
            Signal::Q(k) => self.q[k as usize - 1],
            Signal::Y(k) => self.y[k as usize - 1],
            Signal::R => self.r,
            Signal::F => self.f,
            Signal::Out => self.out,
        }
    }

    fn set(&mut self, signal: Signal, value: u128) {
        match signal {
            Signal::S => self.s = value,
            Signal::U => self.u = value,
            Signal::A => self.a = value,
            Signal::B => self.b = value,
            Signal::D => self.d = value,
            Signal::E => self.e = value as u32,
            Signal::M => self.m = value,
            Signal::Y0 => self.y0 = value,
            Signal::Q(k) => self.q[k as usize - 1] = value,
            Signal::Y(k) => self.y[k as usize - 1] = value,
            Signal::R => self.r = value,
            Signal::F => self.f = value,
            Signal::Out => self.out = value,
        }
    }
}

/// Moves `x` from `from` to `to` fraction bits, rounding to nearest (ties up) when bits drop.
#[inline(always)]
pub fn round_nearest(x: u128, from: u32, to: u32) -> u128 {
    if to >= from {
        x << (to - from)
    } else {
        let shift = from - to;
        (x + (1u128 << (shift - 1))) >> shift
    }
}

/// Moves `x` from `from` to `to` fraction bits, truncating when bits drop.
#[inline(always)]
pub fn truncate(x: u128, from: u32, to: u32) -> u128 {
    if to >= from {
        x << (to - from)
    } else {
        x >> (from - to)
    }
}

fn mask(width: u32) -> u128 {
    if width >= 128 {
        u128::MAX
    } else {
        (1u128 << width) - 1
    }
}

/// One resolved step of the plan: operands are slots (node ids), shifts and masks are
/// constants, so the interpreter does no format arithmetic.
#[derive(Clone, Debug, PartialEq, Eq)]
enum Step {
    Const(u128),
    Mul(usize, usize, u128),
    /// Both operands and the product fit in 64 bits.
    Mul64(usize, usize, u128),
    Add(usize, usize, u128),
    Sub(usize, usize, u128),
    /// (a << ka) + (b << kb): an addition with its constant-shift operands folded in.
    AddShifted(usize, u32, usize, u32, u128),
    /// (a << ka) − (b << kb).
    SubShifted(usize, u32, usize, u32, u128),
    Shl(usize, u32, u128),
    Xor(usize, u128, u128),
    Shr(usize, u32, u128),
    /// (x + half) >> k.
    RoundNearest(usize, u32, u128),
    Saturate(usize, u128),
    /// Leading zeros of x >> frac within `int_bits`, at most int_bits − 1.
    LeadingZeros(usize, u32, u32),
    ShlBy(usize, usize, u128),
    ShrBy(usize, usize, u128),
    Ge(usize, usize),
    NonZero(usize),
    Select(usize, usize, usize, u128),
    /// (hi << k) | lo.
    Concat(usize, usize, u32, u128),
    Table(usize, usize),
}

impl Step {
    /// The slots a step reads.
    fn reads(&self) -> Vec<usize> {
        match *self {
            Step::Const(_) => vec![],
            Step::Mul(a, b, _)
            | Step::Mul64(a, b, _)
            | Step::Add(a, b, _)
            | Step::Sub(a, b, _)
            | Step::AddShifted(a, _, b, _, _)
            | Step::SubShifted(a, _, b, _, _)
            | Step::ShlBy(a, b, _)
            | Step::ShrBy(a, b, _)
            | Step::Ge(a, b)
            | Step::Concat(a, b, ..) => vec![a, b],
            Step::Select(s, y, n, _) => vec![s, y, n],
            Step::NonZero(x) => vec![x],
            Step::Shl(x, ..)
            | Step::Xor(x, ..)
            | Step::Shr(x, ..)
            | Step::RoundNearest(x, ..)
            | Step::Saturate(x, _)
            | Step::LeadingZeros(x, ..)
            | Step::Table(x, _) => vec![x],
        }
    }
}

/// Items per column of the batch evaluations (a batch's columns stay in the L2 cache).
const BATCH: usize = 256;

/// A graph compiled for interpretation.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Plan {
    /// (slot, step) in order; input slots are loaded before the first step.
    steps: Vec<(usize, Step)>,
    slots: usize,
    inputs: Vec<(usize, Port)>,
    tables: Vec<Vec<u64>>,
    tags: Vec<(Signal, usize)>,
    output: usize,
    /// The saturation's input and the output's largest code, when the output saturates.
    saturate: Option<(usize, u128)>,
    /// The leading-zero count and the largest exponent: e = max − lz.
    exponent: Option<(usize, u32)>,
}

impl Plan {
    /// Compiles a graph: one step per node, so every node's value is in its slot.
    pub fn compile(graph: &Graph) -> Plan {
        Plan::compile_with(graph, true)
    }

    /// Compiles a graph for speed: constant shifts are folded into the additions and
    /// subtractions that read them, and a shift nothing else reads gets no step (its slot is
    /// then not filled; the named signals and the output are).
    pub fn compile_fast(graph: &Graph) -> Plan {
        let mut plan = Plan::compile_with(graph, true);
        // A shift is folded when its own result is not cut to a narrower width.
        let shift = |i: usize| match graph.nodes[i].op {
            Op::Shl(x, k) if graph.natural_width(i) <= graph.nodes[i].format.width() => {
                Some((x, k))
            }
            _ => None,
        };
        let fold = |i: usize| shift(i).unwrap_or((i, 0));
        for (_, step) in plan.steps.iter_mut() {
            match *step {
                Step::Add(a, b, m) if shift(a).is_some() || shift(b).is_some() => {
                    let ((a, ka), (b, kb)) = (fold(a), fold(b));
                    *step = Step::AddShifted(a, ka, b, kb, m);
                }
                Step::Sub(a, b, m) if shift(a).is_some() || shift(b).is_some() => {
                    let ((a, ka), (b, kb)) = (fold(a), fold(b));
                    *step = Step::SubShifted(a, ka, b, kb, m);
                }
                _ => {}
            }
        }
        // Slots still read directly, or reported.
        let mut read = vec![false; plan.slots];
        for (_, step) in &plan.steps {
            for slot in step.reads() {
                read[slot] = true;
            }
        }
        for &(_, slot) in &plan.tags {
            read[slot] = true;
        }
        read[plan.output] = true;
        plan.steps.retain(|(dst, step)| {
            !matches!(step, Step::Shl(..)) || read[*dst] || shift(*dst).is_none()
        });
        plan
    }

    /// Compiles a graph that keeps every result at its natural width (no top bit dropped),
    /// to check the range analysis: see [`overflows`].
    pub fn compile_natural(graph: &Graph) -> Plan {
        Plan::compile_with(graph, false)
    }

    fn compile_with(graph: &Graph, hold: bool) -> Plan {
        let mut plan = Plan {
            slots: graph.nodes.len(),
            output: graph.output,
            ..Plan::default()
        };
        for (id, node) in graph.nodes.iter().enumerate() {
            let width = node.format.width();
            let natural = graph.natural_width(id);
            let m = mask(if hold { width.min(natural) } else { natural });
            let f = |i: NodeId| graph.nodes[i].format;
            let step = match &node.op {
                Op::Input(port) => {
                    plan.inputs.push((id, *port));
                    None
                }
                Op::Const(v) => Some(Step::Const(*v & mask(width))),
                &Op::Mul(a, b) => Some(if natural <= 64 {
                    Step::Mul64(a, b, m)
                } else {
                    Step::Mul(a, b, m)
                }),
                &Op::Add(a, b) => Some(Step::Add(a, b, m)),
                &Op::Sub(a, b) => Some(Step::Sub(a, b, mask(natural) & m)),
                &Op::Shl(x, k) => Some(Step::Shl(x, k, m)),
                &Op::Xor(x, v) => Some(Step::Xor(x, v, mask(f(x).width()) & m)),
                &Op::Slice(x, lo) => Some(Step::Shr(x, lo, m)),
                &Op::Round(x, mode) => {
                    let (from, to) = (f(x).frac_bits, node.format.frac_bits);
                    Some(if to >= from {
                        Step::Shl(x, to - from, m)
                    } else if mode == RoundMode::Nearest {
                        Step::RoundNearest(x, from - to, m)
                    } else {
                        Step::Shr(x, from - to, m)
                    })
                }
                &Op::Saturate(x) => {
                    // The output's saturation (a float's subnormal shift clamps too).
                    if node.signal == Some(Signal::Out) {
                        plan.saturate = Some((x, node.format.max_raw()));
                    }
                    Some(Step::Saturate(x, node.format.max_raw()))
                }
                &Op::LeadingZeros(x) => {
                    // The exponent e of d; other normalizations count zeros of their own.
                    if graph.counts_d_zeros(id) {
                        plan.exponent = Some((id, f(x).int_bits.saturating_sub(1)));
                    }
                    Some(Step::LeadingZeros(x, f(x).frac_bits, f(x).int_bits))
                }
                &Op::ShlBy { x, amount, .. } => Some(Step::ShlBy(x, amount, m)),
                &Op::ShrBy { x, amount, .. } => Some(Step::ShrBy(x, amount, m)),
                &Op::Ge(a, b) => Some(Step::Ge(a, b)),
                &Op::NonZero(x) => Some(Step::NonZero(x)),
                &Op::Select { sel, yes, no } => Some(Step::Select(sel, yes, no, m)),
                &Op::Concat(hi, lo) => Some(Step::Concat(hi, lo, f(lo).width(), m)),
                Op::Table { index, entries } => {
                    plan.tables.push(entries.clone());
                    Some(Step::Table(*index, plan.tables.len() - 1))
                }
            };
            if let Some(step) = step {
                plan.steps.push((id, step));
            }
            if let Some(signal) = node.signal {
                plan.tags.push((signal, id));
            }
        }
        plan
    }

    /// Slots needed by [`Plan::run`].
    pub fn slots(&self) -> usize {
        self.slots
    }

    /// Evaluates every node into `values` (one slot per node) from raw inputs.
    #[inline]
    pub fn run(&self, values: &mut [u128], c: u64, n: u64, coef: u64) {
        assert!(values.len() >= self.slots, "a slot per node");
        for &(slot, port) in &self.inputs {
            values[slot] = match port {
                Port::C => c,
                Port::N => n,
                Port::Coef => coef,
            } as u128;
        }
        // SAFETY: `compile` takes every slot from a node id of the graph, and every node id
        // is below `self.slots`, which `values` covers (asserted above).
        let get = |values: &[u128], i: usize| unsafe { *values.get_unchecked(i) };
        for (dst, step) in &self.steps {
            let v = match *step {
                Step::Const(v) => v,
                Step::Mul64(a, b, m) => {
                    ((get(values, a) as u64).wrapping_mul(get(values, b) as u64)) as u128 & m
                }
                Step::Mul(a, b, m) => get(values, a).wrapping_mul(get(values, b)) & m,
                Step::Add(a, b, m) => (get(values, a) + get(values, b)) & m,
                Step::Sub(a, b, m) => get(values, a).wrapping_sub(get(values, b)) & m,
                Step::AddShifted(a, ka, b, kb, m) => {
                    ((get(values, a) << ka) + (get(values, b) << kb)) & m
                }
                Step::SubShifted(a, ka, b, kb, m) => {
                    (get(values, a) << ka).wrapping_sub(get(values, b) << kb) & m
                }
                Step::Shl(x, k, m) => (get(values, x) << k) & m,
                Step::Xor(x, v, m) => (get(values, x) ^ v) & m,
                Step::Shr(x, k, m) => (get(values, x) >> k) & m,
                Step::RoundNearest(x, k, m) => ((get(values, x) + (1u128 << (k - 1))) >> k) & m,
                Step::Saturate(x, max) => get(values, x).min(max),
                Step::LeadingZeros(x, frac, int_bits) => {
                    let int = get(values, x) >> frac;
                    let lz = if int == 0 {
                        int_bits
                    } else {
                        int_bits - (128 - int.leading_zeros())
                    };
                    lz.min(int_bits.saturating_sub(1)) as u128
                }
                Step::ShlBy(x, amount, m) => (get(values, x) << get(values, amount)) & m,
                Step::ShrBy(x, amount, m) => (get(values, x) >> get(values, amount)) & m,
                Step::Ge(a, b) => u128::from(get(values, a) >= get(values, b)),
                Step::NonZero(x) => u128::from(get(values, x) != 0),
                Step::Select(sel, yes, no, m) => {
                    (if get(values, sel) != 0 {
                        get(values, yes)
                    } else {
                        get(values, no)
                    }) & m
                }
                Step::Concat(hi, lo, k, m) => ((get(values, hi) << k) | get(values, lo)) & m,
                Step::Table(index, table) => {
                    self.tables[table][get(values, index) as usize] as u128
                }
            };
            // SAFETY: as above.
            unsafe { *values.get_unchecked_mut(*dst) = v };
        }
    }

    /// Evaluates the codes c ∈ [lo, hi) for one n and coefficient, column by column: each
    /// step runs over the whole batch, so its dispatch is paid once per batch. Calls `each`
    /// with every c and its named signals, in order.
    pub fn run_codes(
        &self,
        lo: u64,
        hi: u64,
        n: u64,
        coef: u64,
        mut each: impl FnMut(u64, &Trace),
    ) {
        self.in_batches(lo, hi, n, coef, |start, len, cols| {
            for i in 0..len {
                each(
                    start + i as u64,
                    &self.trace_with(|slot| cols[slot * BATCH + i]),
                );
            }
        });
    }

    /// The output codes of c ∈ [lo, hi) for one n and coefficient (see [`Plan::run_codes`]).
    pub fn output_codes(&self, lo: u64, hi: u64, n: u64, coef: u64, out: &mut Vec<u128>) {
        self.in_batches(lo, hi, n, coef, |_, len, cols| {
            out.extend_from_slice(&cols[self.output * BATCH..self.output * BATCH + len]);
        });
    }

    /// Runs c ∈ [lo, hi) in batches of [`BATCH`]; `done(first c, count, columns)` reads each.
    fn in_batches(
        &self,
        lo: u64,
        hi: u64,
        n: u64,
        coef: u64,
        mut done: impl FnMut(u64, usize, &[u128]),
    ) {
        let mut cols = vec![0u128; self.slots * BATCH];
        let mut start = lo;
        while start < hi {
            let len = ((hi - start) as usize).min(BATCH);
            self.run_columns(&mut cols, BATCH, len, start, n, coef);
            done(start, len, &cols);
            start += len as u64;
        }
    }

    /// Column-wise evaluation: slot s of item i lives at `cols[s * stride + i]`; c runs from
    /// `c0` over `len` items.
    fn run_columns(
        &self,
        cols: &mut [u128],
        stride: usize,
        len: usize,
        c0: u64,
        n: u64,
        coef: u64,
    ) {
        self.run_columns_with(cols, stride, len, |port, i| match port {
            Port::C => c0 + i as u64,
            Port::N => n,
            Port::Coef => coef,
        });
    }

    /// Column-wise evaluation of `len` items whose inputs `input(port, i)` gives.
    fn run_columns_with(
        &self,
        cols: &mut [u128],
        stride: usize,
        len: usize,
        input: impl Fn(Port, usize) -> u64,
    ) {
        for &(slot, port) in &self.inputs {
            let col = &mut cols[slot * stride..slot * stride + len];
            for (i, v) in col.iter_mut().enumerate() {
                *v = input(port, i) as u128;
            }
        }
        for (dst, step) in &self.steps {
            // The destination column is written from source columns that precede it in
            // topological order, so they never alias it.
            let (before, rest) = cols.split_at_mut(dst * stride);
            let out = &mut rest[..len];
            let col = |i: usize| &before[i * stride..i * stride + len];
            macro_rules! map1 {
                ($x:expr, |$v:ident| $e:expr) => {
                    for (o, &$v) in out.iter_mut().zip(col($x)) {
                        *o = $e;
                    }
                };
            }
            macro_rules! map2 {
                ($a:expr, $b:expr, |$x:ident, $y:ident| $e:expr) => {
                    for ((o, &$x), &$y) in out.iter_mut().zip(col($a)).zip(col($b)) {
                        *o = $e;
                    }
                };
            }
            match *step {
                Step::Const(v) => out.fill(v),
                Step::Mul64(a, b, m) => {
                    map2!(a, b, |x, y| ((x as u64).wrapping_mul(y as u64)) as u128 & m)
                }
                Step::Mul(a, b, m) => map2!(a, b, |x, y| x.wrapping_mul(y) & m),
                Step::Add(a, b, m) => map2!(a, b, |x, y| (x + y) & m),
                Step::Sub(a, b, m) => map2!(a, b, |x, y| x.wrapping_sub(y) & m),
                Step::AddShifted(a, ka, b, kb, m) => {
                    map2!(a, b, |x, y| ((x << ka) + (y << kb)) & m)
                }
                Step::SubShifted(a, ka, b, kb, m) => {
                    map2!(a, b, |x, y| (x << ka).wrapping_sub(y << kb) & m)
                }
                Step::Shl(x, k, m) => map1!(x, |v| (v << k) & m),
                Step::Xor(x, c, m) => map1!(x, |v| (v ^ c) & m),
                Step::Shr(x, k, m) => map1!(x, |v| (v >> k) & m),
                Step::RoundNearest(x, k, m) => map1!(x, |v| ((v + (1u128 << (k - 1))) >> k) & m),
                Step::Saturate(x, max) => map1!(x, |v| v.min(max)),
                Step::LeadingZeros(x, frac, int_bits) => map1!(x, |v| {
                    let int = v >> frac;
                    let lz = if int == 0 {
                        int_bits
                    } else {
                        int_bits - (128 - int.leading_zeros())
                    };
                    lz.min(int_bits.saturating_sub(1)) as u128
                }),
                Step::ShlBy(x, amount, m) => map2!(x, amount, |v, k| (v << k) & m),
                Step::ShrBy(x, amount, m) => map2!(x, amount, |v, k| (v >> k) & m),
                Step::Ge(a, b) => map2!(a, b, |x, y| u128::from(x >= y)),
                Step::NonZero(x) => map1!(x, |v| u128::from(v != 0)),
                Step::Select(sel, yes, no, m) => {
                    for (((o, &s), &y), &n) in
                        out.iter_mut().zip(col(sel)).zip(col(yes)).zip(col(no))
                    {
                        *o = (if s != 0 { y } else { n }) & m;
                    }
                }
                Step::Concat(hi, lo, k, m) => map2!(hi, lo, |h, l| ((h << k) | l) & m),
                Step::Table(index, table) => {
                    let t = &self.tables[table];
                    map1!(index, |v| t[v as usize] as u128)
                }
            }
        }
    }

    /// The named signals of an evaluated slot vector.
    pub fn trace(&self, values: &[u128]) -> Trace {
        self.trace_with(|slot| values[slot])
    }

    /// The named signals, reading each slot's value through `value`.
    fn trace_with(&self, value: impl Fn(usize) -> u128) -> Trace {
        let mut trace = Trace::default();
        for &(signal, slot) in &self.tags {
            trace.set(signal, value(slot));
        }
        if let Some((lz, max)) = self.exponent {
            trace.e = max - value(lz) as u32;
        }
        trace.saturated = self.saturate.is_some_and(|(x, max)| value(x) > max);
        trace
    }

    /// The output code of an evaluated slot vector.
    pub fn output(&self, values: &[u128]) -> u128 {
        values[self.output]
    }

    /// The output codes of many inputs (c, n, coef), evaluated column by column in batches.
    pub fn outputs(&self, inputs: &[(u64, u64, u64)]) -> Vec<u128> {
        let mut cols = vec![0u128; self.slots * BATCH];
        let mut out = Vec::with_capacity(inputs.len());
        for chunk in inputs.chunks(BATCH) {
            self.run_columns_with(&mut cols, BATCH, chunk.len(), |port, i| {
                let (c, n, coef) = chunk[i];
                match port {
                    Port::C => c,
                    Port::N => n,
                    Port::Coef => coef,
                }
            });
            out.extend_from_slice(&cols[self.output * BATCH..self.output * BATCH + chunk.len()]);
        }
        out
    }
}

/// Slots a plan may have for the stack-held evaluation of [`evaluate_plan`]; larger plans
/// use the heap.
const STACK_SLOTS: usize = 96;

/// Evaluates a compiled plan on raw inputs.
#[inline]
pub fn evaluate_plan(plan: &Plan, c: u64, n: u64, coef: u64) -> Trace {
    if plan.slots <= STACK_SLOTS {
        let mut values = [0u128; STACK_SLOTS];
        plan.run(&mut values, c, n, coef);
        plan.trace(&values)
    } else {
        let mut values = vec![0u128; plan.slots];
        plan.run(&mut values, c, n, coef);
        plan.trace(&values)
    }
}

/// The nodes whose result, at its natural width, does not fit the node's format on these
/// inputs: the bits the hardware drops there would not be zero (the range analysis would be
/// wrong). `natural` is [`Plan::compile_natural`] of `graph`.
pub fn overflows(graph: &Graph, natural: &Plan, c: u64, n: u64, coef: u64) -> Vec<NodeId> {
    let values = evaluate_nodes(natural, c, n, coef);
    graph
        .nodes
        .iter()
        .enumerate()
        .filter(|&(id, node)| {
            !matches!(node.op, Op::Saturate(_)) && values[id] > node.format.max_raw()
        })
        .map(|(id, _)| id)
        .collect()
}

/// Every node's value on raw inputs (for the per-register checks of the co-simulation).
pub fn evaluate_nodes(plan: &Plan, c: u64, n: u64, coef: u64) -> Vec<u128> {
    let mut values = vec![0u128; plan.slots];
    plan.run(&mut values, c, n, coef);
    values
}

/// Evaluates the datapath on raw inputs: `c` in UQ1.W, `n` and `coef` in their datapath formats.
/// Inputs must be legal (c ≤ 1, n in range, coef within its format); the CLI and the vector
/// generator check that before calling.
#[inline]
pub fn evaluate(dp: &Datapath, c: u64, n: u64, coef: u64) -> Trace {
    evaluate_plan(&dp.fast, c, n, coef)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::datapath::Config;
    use crate::math::reference::Form;

    #[test]
    fn rounding_helpers() {
        assert_eq!(round_nearest(0b1011, 2, 0), 0b11); // 2.75 → 3
        assert_eq!(round_nearest(0b1010, 2, 0), 0b11); // 2.5 → 3 (ties up)
        assert_eq!(round_nearest(0b1001, 2, 0), 0b10); // 2.25 → 2
        assert_eq!(truncate(0b1011, 2, 0), 0b10);
        assert_eq!(round_nearest(3, 0, 2), 12);
    }

    #[test]
    fn batch_paths_equal_one_input_at_a_time_and_the_tiled_graph() {
        for (bits, form) in [
            (8, Form::Integral),
            (16, Form::Printed),
            (32, Form::Integral),
        ] {
            let dp = Datapath::new(&Config::new(bits, form).unwrap()).unwrap();
            let one = 1u64 << bits;
            let coef = (1u64 << dp.coef.frac_bits) * 3;
            let inputs: Vec<(u64, u64, u64)> = (0..1000u64)
                .map(|i| ((i * 7919) % (one + 1), 1 + (i * 31) % 1023, coef + i))
                .collect();
            let batch = dp.fast.outputs(&inputs);
            for (&(c, n, k), &out) in inputs.iter().zip(&batch) {
                let t = evaluate(&dp, c, n, k);
                assert_eq!(t.out, out, "W={bits} c={c} n={n}");
                // The tiled graph (the RTL's) gives the same named signals.
                let tiled = dp.plan.trace(&evaluate_nodes(&dp.plan, c, n, k));
                assert_eq!(tiled, t, "W={bits} c={c} n={n}");
            }
            let mut traces = Vec::new();
            dp.fast
                .run_codes(0, 700, 5, coef, |c, t| traces.push((c, *t)));
            assert_eq!(traces.len(), 700);
            for (c, t) in traces {
                assert_eq!(t, evaluate(&dp, c, 5, coef));
            }
        }
    }

    #[test]
    fn peak_value_at_c_one() {
        let dp = Datapath::new(&Config::new(16, Form::Integral).unwrap()).unwrap();
        let one = 1u64 << 16;
        let coef_one = 1u64 << dp.coef.frac_bits;
        let t = evaluate(&dp, one, 7, coef_one);
        // u = 0, a = 0, b = 1.25, d = 1.5625, f = 0.64.
        assert_eq!(t.u, 0);
        assert_eq!(t.a, 0);
        assert_eq!(dp.d.value(t.d), 1.5625);
        assert!((dp.out.value(t.out) - 0.64).abs() <= dp.out.value(1));
    }
}
