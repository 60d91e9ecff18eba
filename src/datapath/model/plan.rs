//! A graph compiled for evaluation: one step per computed node, with its operand slots,
//! shifts and masks resolved and the word it runs in chosen — u64 wherever the node's held
//! bits and its operands fit, u128 only where a value needs more. A product wider than 64
//! bits that is only read by a right shift or a rounding is fused with it and formed in
//! 128 bits from 64-bit words.

use super::word::op;
use crate::datapath::format::Signal;
use crate::datapath::graph::{Graph, NodeId, Op, Port, RoundMode};

/// Where a node's value is held while a batch is evaluated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Lane {
    /// Not computed (a shift folded into its reader, a product fused into its rounding).
    None,
    /// A u64 column.
    Narrow(usize),
    /// A u128 column.
    Wide(usize),
}

/// What a step computes; its operands are the step's `args`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) enum Kind {
    Const(u128),
    Mul,
    /// A product of two operands below 2^32 (one 32 × 32 → 64 multiply a lane).
    Mul32,
    Add,
    Sub,
    /// (a·2^ka) + (b·2^kb).
    AddShifted(u32, u32),
    /// (a·2^ka) − (b·2^kb).
    SubShifted(u32, u32),
    Shl(u32),
    Xor(u128),
    Shr(u32),
    RoundNearest(u32),
    Saturate(u128),
    /// Leading zeros of x >> frac within int_bits.
    LeadingZeros(u32, u32),
    ShlBy,
    ShrBy,
    Ge,
    NonZero,
    Select,
    /// hi·2^k | lo.
    Concat(u32),
    /// Index into the plan's tables.
    Table(usize),
    /// A product held in `pm`, moved right by k with `half` added first (0: truncated).
    MulShr {
        pm: u128,
        k: u32,
        half: u128,
    },
    /// The same when the product's 32-bit limbs can be summed in 64 bits (k ≥ 32).
    MulShrSplit {
        k: u32,
        half_hi: u64,
    },
    /// A product whose first operand is below 2^32, in u64.
    MulNarrow,
    /// Leading zeros of an integer part below 2^52, in u64.
    LeadingZerosSmall(u32, u32),
}

/// One compiled step.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) struct Step {
    pub kind: Kind,
    /// Operand slots (unused ones repeat the first).
    pub args: [usize; 3],
    /// Number of operands.
    pub arity: usize,
    /// The bits the node holds.
    pub mask: u128,
    /// The node written.
    pub dst: usize,
    /// Whether the step runs in u128.
    pub wide: bool,
    /// A one-operand step fused onto this one's result before it is stored (u64 steps).
    pub post: Post,
}

/// A one-operand operation applied to a u64 step's result in the same loop, when nothing
/// else reads the intermediate value: one pass over the batch instead of two.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(super) enum Post {
    /// Store the result as it is.
    #[default]
    None,
    /// floor(v / 2^k), held in the mask.
    Shr(u32, u64),
    /// (v + half) / 2^k, held in the mask.
    RoundNearest(u32, u64, u64),
    /// v ^ x, held in the mask.
    Xor(u64, u64),
    /// min(v, max).
    Saturate(u64),
}

impl Step {
    /// A step for node `dst` with its held bits' mask, in u128 when the node holds more than
    /// 64 bits, an operand does (a fused product excepted), or a rounding's carry could leave
    /// a full 64-bit word.
    fn new(kind: Kind, args: &[usize], mask: u128, dst: usize, held: &[u32]) -> Step {
        let mut full = [args.first().copied().unwrap_or(0); 3];
        full[..args.len()].copy_from_slice(args);
        let wide = held[dst] > 64
            || args.iter().any(|&a| held[a] > 64) && !matches!(kind, Kind::MulShr { .. })
            || matches!(kind, Kind::RoundNearest(_)) && held[args[0]] >= 64;
        Step {
            kind,
            args: full,
            arity: args.len(),
            mask,
            dst,
            wide,
            post: Post::None,
        }
    }
}

impl Step {
    fn operands(&self) -> &[usize] {
        &self.args[..self.arity]
    }
}

/// A graph compiled for the model.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Plan {
    pub(super) steps: Vec<Step>,
    /// Every node's lane.
    pub(super) lanes: Vec<Lane>,
    /// u64 and u128 columns.
    pub(super) narrow_cols: usize,
    pub(super) wide_cols: usize,
    pub(super) inputs: Vec<(usize, Port)>,
    /// Constant nodes and their codes, written once when a batch's columns are laid out.
    pub(super) consts: Vec<(usize, u128)>,
    pub(super) tables: Vec<Vec<u64>>,
    pub(super) tags: Vec<(Signal, usize)>,
    pub(super) output: usize,
    /// The saturation's input and the output's largest code, when the output saturates.
    pub(super) saturate: Option<(usize, u128)>,
    /// The leading-zero count and the largest exponent: e = max − lz.
    pub(super) exponent: Option<(usize, u32)>,
}

fn mask(width: u32) -> u128 {
    if width >= 128 {
        u128::MAX
    } else {
        (1u128 << width) - 1
    }
}

/// Bits of the held value: what the node keeps of its natural result.
fn held_bits(graph: &Graph, id: NodeId, hold: bool) -> u32 {
    let natural = graph.natural_width(id);
    if hold {
        graph.nodes[id].format.width().min(natural)
    } else {
        natural
    }
}

impl Plan {
    /// Compiles a graph: one step per node, so every node's value can be read back.
    pub fn compile(graph: &Graph) -> Plan {
        Plan::compile_with(graph, true, false)
    }

    /// Compiles a graph for speed: constant shifts are folded into the additions and
    /// subtractions that read them, wide products into the roundings that read them, and a
    /// node nothing else reads gets no step (the named signals and the output are kept).
    pub fn compile_fast(graph: &Graph) -> Plan {
        Plan::compile_with(graph, true, true)
    }

    /// Compiles a graph that keeps every result at its natural width (no top bit dropped),
    /// to check the range analysis: see [`super::overflows`].
    pub fn compile_natural(graph: &Graph) -> Plan {
        Plan::compile_with(graph, false, false)
    }

    fn compile_with(graph: &Graph, hold: bool, fast: bool) -> Plan {
        let nodes = &graph.nodes;
        let held: Vec<u32> = (0..nodes.len())
            .map(|i| held_bits(graph, i, hold))
            .collect();
        let mut plan = Plan {
            output: graph.output,
            lanes: vec![Lane::None; nodes.len()],
            ..Plan::default()
        };
        let mut steps: Vec<Step> = Vec::new();
        for (id, node) in nodes.iter().enumerate() {
            if let Some((kind, args)) = plan.translate(graph, id, &held, fast) {
                steps.push(Step::new(kind, &args, mask(held[id]), id, &held));
            }
            if let Some(signal) = node.signal {
                plan.tags.push((signal, id));
            }
        }
        let root = plan.alias_identities(&mut steps, &held, fast);
        let kept = |i: usize| nodes[i].signal.is_some() || i == graph.output;
        let needed = plan.needed(&mut steps, &kept, fast);
        if fast {
            fuse_posts(&mut steps, &needed, &plan, &kept);
        }
        plan.lay_out(&mut steps, &root, &held);
        plan.steps = steps;
        plan
    }

    /// The step a node compiles to (its kind and operand slots), `None` for an input; notes
    /// the output's saturation, d's leading-zero count and the tables on the way. A right
    /// shift or rounding of a product too wide for u64 reads the product's operands instead.
    fn translate(
        &mut self,
        graph: &Graph,
        id: NodeId,
        held: &[u32],
        fast: bool,
    ) -> Option<(Kind, Vec<usize>)> {
        let nodes = &graph.nodes;
        let node = &nodes[id];
        // A constant shift that does not cut its result (wires), folded into its readers.
        let shift = |i: usize| match nodes[i].op {
            Op::Shl(x, k) if fast && graph.natural_width(i) <= nodes[i].format.width() => {
                Some((x, k))
            }
            _ => None,
        };
        // A product too wide for u64 from u64 operands, read only by shifts down into u64.
        let fusable_mul = |i: usize| match nodes[i].op {
            Op::Mul(a, b) if fast && held[i] > 64 && held[a] <= 64 && held[b] <= 64 => Some((a, b)),
            _ => None,
        };
        let f = |i: NodeId| nodes[i].format;
        let one = |kind: Kind, x: usize| (kind, vec![x]);
        let two = |kind: Kind, a: usize, b: usize| (kind, vec![a, b]);
        let (kind, args) = match &node.op {
            Op::Input(port) => {
                self.inputs.push((id, *port));
                return None;
            }
            Op::Const(v) => (Kind::Const(*v & mask(f(id).width())), vec![]),
            &Op::Mul(a, b) => two(Kind::Mul, a, b),
            &Op::Add(a, b) | &Op::Sub(a, b) => {
                let sub = matches!(node.op, Op::Sub(..));
                match (shift(a), shift(b)) {
                    (None, None) => two(if sub { Kind::Sub } else { Kind::Add }, a, b),
                    (sa, sb) => {
                        let ((a, ka), (b, kb)) = (sa.unwrap_or((a, 0)), sb.unwrap_or((b, 0)));
                        let kind = if sub {
                            Kind::SubShifted(ka, kb)
                        } else {
                            Kind::AddShifted(ka, kb)
                        };
                        two(kind, a, b)
                    }
                }
            }
            &Op::Shl(x, k) => one(Kind::Shl(k), x),
            &Op::Xor(x, v) => one(Kind::Xor(v & mask(f(x).width())), x),
            &Op::Slice(x, lo) => one(Kind::Shr(lo), x),
            &Op::Round(x, mode) => {
                let (from, to) = (f(x).frac_bits, node.format.frac_bits);
                if to >= from {
                    one(Kind::Shl(to - from), x)
                } else if mode == RoundMode::Nearest {
                    one(Kind::RoundNearest(from - to), x)
                } else {
                    one(Kind::Shr(from - to), x)
                }
            }
            &Op::Saturate(x) => {
                // The output's saturation (a float's subnormal shift clamps too).
                if node.signal == Some(Signal::Out) {
                    self.saturate = Some((x, node.format.max_raw()));
                }
                one(Kind::Saturate(node.format.max_raw()), x)
            }
            &Op::LeadingZeros(x) => {
                // The exponent e of d; other normalizations count zeros of their own.
                if graph.counts_d_zeros(id) {
                    self.exponent = Some((id, f(x).int_bits.saturating_sub(1)));
                }
                one(Kind::LeadingZeros(f(x).frac_bits, f(x).int_bits), x)
            }
            &Op::ShlBy { x, amount, .. } => two(Kind::ShlBy, x, amount),
            &Op::ShrBy { x, amount, .. } => two(Kind::ShrBy, x, amount),
            &Op::Ge(a, b) => two(Kind::Ge, a, b),
            &Op::NonZero(x) => one(Kind::NonZero, x),
            &Op::Select { sel, yes, no } => (Kind::Select, vec![sel, yes, no]),
            &Op::Concat(hi, lo) => two(Kind::Concat(f(lo).width()), hi, lo),
            Op::Table { index, entries } => {
                self.tables.push(entries.clone());
                one(Kind::Table(self.tables.len() - 1), *index)
            }
        };
        // A right shift or rounding of a fusable product reads the product's operands.
        let (kind, args) = match (&kind, args.as_slice()) {
            (Kind::Shr(k) | Kind::RoundNearest(k), &[x]) if held[id] <= 64 => {
                match fusable_mul(x) {
                    Some((a, b)) => {
                        let half = if matches!(kind, Kind::RoundNearest(_)) {
                            1u128 << (k - 1)
                        } else {
                            0
                        };
                        let pm = mask(held[x]);
                        (Kind::MulShr { pm, k: *k, half }, vec![a, b])
                    }
                    None => (kind, args),
                }
            }
            _ => (kind, args),
        };
        Some((kind, args))
    }

    /// Specializes each step and makes identities (a slice or a rounding that keeps every
    /// held bit) read their operand's column; returns each node's root (itself, or the node
    /// whose column it shares).
    fn alias_identities(&mut self, steps: &mut Vec<Step>, held: &[u32], fast: bool) -> Vec<usize> {
        // Identities (a slice or a rounding that keeps every held bit) read their operand's
        // column; constants are written once per batch layout.
        let mut root: Vec<usize> = (0..self.lanes.len()).collect();
        for step in steps.iter_mut() {
            for a in step.args.iter_mut() {
                *a = root[*a];
            }
            let keeps_all = matches!(step.kind, Kind::Shr(0) | Kind::Shl(0))
                && held[step.args[0]] <= held[step.dst]
                && step.wide == (held[step.args[0]] > 64);
            if fast && keeps_all {
                root[step.dst] = step.args[0];
            }
            specialize(step, held);
        }
        steps.retain(|s| root[s.dst] == s.dst);
        for (_, slot) in self.tags.iter_mut() {
            *slot = root[*slot];
        }
        self.output = root[self.output];
        if let Some((x, _)) = self.saturate.as_mut() {
            *x = root[*x];
        }
        if let Some((lz, _)) = self.exponent.as_mut() {
            *lz = root[*lz];
        }
        root
    }

    /// Keeps only the steps something needs (a fast plan: the signals, the output and what
    /// they read; every step otherwise); returns which nodes are needed.
    fn needed(&self, steps: &mut Vec<Step>, kept: &dyn Fn(usize) -> bool, fast: bool) -> Vec<bool> {
        // Keep only the steps something needs: the kept nodes and what they read.
        let mut needed = vec![!fast; self.lanes.len()];
        for (i, need) in needed.iter_mut().enumerate() {
            if kept(i) {
                *need = true;
            }
        }
        for &(_, slot) in &self.tags {
            needed[slot] = true;
        }
        needed[self.output] = true;
        if let Some((x, _)) = self.saturate {
            needed[x] = true;
        }
        if let Some((lz, _)) = self.exponent {
            needed[lz] = true;
        }
        for step in steps.iter().rev() {
            if needed[step.dst] {
                for &a in step.operands() {
                    needed[a] = true;
                }
            }
        }
        steps.retain(|s| needed[s.dst]);
        needed
    }

    /// Gives every computed node a column in node order (so a step's operands always sit in
    /// earlier columns), an identity its root's, and moves the constants out of the steps.
    fn lay_out(&mut self, steps: &mut Vec<Step>, root: &[usize], held: &[u32]) {
        // Columns in node order, so a step's operands always sit in earlier columns.
        let mut computed = vec![false; self.lanes.len()];
        for &(slot, _) in &self.inputs {
            computed[slot] = true;
        }
        for s in steps.iter() {
            computed[s.dst] = true;
        }
        for id in 0..self.lanes.len() {
            self.lanes[id] = if root[id] != id {
                self.lanes[root[id]]
            } else if !computed[id] {
                Lane::None
            } else if held[id] > 64 {
                self.wide_cols += 1;
                Lane::Wide(self.wide_cols - 1)
            } else {
                self.narrow_cols += 1;
                Lane::Narrow(self.narrow_cols - 1)
            };
        }
        for s in steps.iter() {
            if let Kind::Const(v) = s.kind {
                self.consts.push((s.dst, v));
            }
        }
        steps.retain(|s| !matches!(s.kind, Kind::Const(_)));
    }

    /// One line per step: the node, what it computes and its word (for people tuning it).
    pub fn describe(&self) -> String {
        self.steps
            .iter()
            .map(|s| {
                format!(
                    "{:>3} {:?} {:?} {}{}\n",
                    s.dst,
                    s.kind,
                    s.operands(),
                    if s.wide { "u128" } else { "u64" },
                    if s.post == Post::None {
                        String::new()
                    } else {
                        format!(" then {:?}", s.post)
                    }
                )
            })
            .collect()
    }

    /// Steps the plan runs per input.
    pub fn steps_len(&self) -> usize {
        self.steps.len()
    }

    /// Nodes in the compiled graph (the length of [`super::evaluate_nodes`]'s result).
    pub fn slots(&self) -> usize {
        self.lanes.len()
    }
}

/// Fuses a one-operand u64 step onto the u64 step that makes its operand when nothing else
/// reads that operand (it is not a signal, the output, the saturation's input or the
/// exponent's count): the fused step writes the second node, the first is not stored.
fn fuse_posts(steps: &mut Vec<Step>, needed: &[bool], plan: &Plan, kept: &dyn Fn(usize) -> bool) {
    let mut readers = vec![0usize; needed.len()];
    for step in steps.iter() {
        for &a in step.operands() {
            readers[a] += 1;
        }
    }
    let pinned = |slot: usize| {
        kept(slot)
            || plan.tags.iter().any(|&(_, t)| t == slot)
            || plan.output == slot
            || plan.saturate.is_some_and(|(x, _)| x == slot)
            || plan.exponent.is_some_and(|(lz, _)| lz == slot)
    };
    let mut producer: Vec<Option<usize>> = vec![None; needed.len()];
    let mut removed = vec![false; steps.len()];
    for i in 0..steps.len() {
        let (arg, wide, mask) = (steps[i].args[0], steps[i].wide, steps[i].mask as u64);
        let post = match steps[i].kind {
            _ if wide || steps[i].arity != 1 => Post::None,
            Kind::Shr(k) => Post::Shr(k, mask),
            Kind::RoundNearest(k) => Post::RoundNearest(k, 1u64 << (k - 1), mask),
            Kind::Xor(v) => Post::Xor(v as u64, mask),
            Kind::Saturate(max) => Post::Saturate(max as u64),
            _ => Post::None,
        };
        if post != Post::None
            && readers[arg] == 1
            && !pinned(arg)
            && let Some(p) = producer[arg]
            && !steps[p].wide
            && steps[p].post == Post::None
            && !matches!(steps[p].kind, Kind::Const(_))
        {
            steps[p].post = post;
            steps[p].dst = steps[i].dst;
            producer[steps[i].dst] = Some(p);
            removed[i] = true;
            continue;
        }
        producer[steps[i].dst] = Some(i);
    }
    let mut k = 0;
    steps.retain(|_| {
        k += 1;
        !removed[k - 1]
    });
}

/// Picks the fastest form of a u64 step that computes the same bits: products by their
/// operands' widths, leading zeros by the integer part's, and constant shifts of a whole
/// word or more run in u128 (where they are still below the width).
fn specialize(step: &mut Step, held: &[u32]) {
    if step.wide {
        return;
    }
    let [a, b, _] = step.args;
    match step.kind {
        Kind::Mul if held[a] <= 32 && held[b] <= 32 => step.kind = Kind::Mul32,
        Kind::Mul if held[a] <= 32 => step.kind = Kind::MulNarrow,
        Kind::Mul if held[b] <= 32 => {
            step.args.swap(0, 1);
            step.kind = Kind::MulNarrow;
        }
        // Half's low 32 bits must be zero (k ≥ 33 when rounding), the shift k − 32 below 64,
        // and p + half below 2^96 (p < 2^95, half ≤ 2^94).
        Kind::MulShr { pm, k, half }
            if (if half == 0 { k >= 32 } else { k >= 33 })
                && k < 96
                && held[a] <= 63
                && held[b] <= 63
                && held[a] + held[b] <= 95
                && pm == mask(held[a] + held[b]) =>
        {
            step.kind = Kind::MulShrSplit {
                k,
                half_hi: (half >> 32) as u64,
            };
        }
        Kind::LeadingZeros(frac, int_bits) if int_bits <= 52 => {
            step.kind = Kind::LeadingZerosSmall(frac, int_bits)
        }
        Kind::Shl(k) | Kind::Shr(k) | Kind::RoundNearest(k) | Kind::Concat(k) if k >= 64 => {
            step.wide = true
        }
        Kind::AddShifted(ka, kb) | Kind::SubShifted(ka, kb) if ka >= 64 || kb >= 64 => {
            step.wide = true
        }
        _ => {}
    }
}

/// One step applied to u64 or u128 columns: `out[i]` from `a[i]`, `b[i]`, `c[i]`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn kernel<T: super::word::Word>(
    kind: &Kind,
    mask: u128,
    tables: &[Vec<u64>],
    out: &mut [T],
    a: &[T],
    b: &[T],
    c: &[T],
    post: impl Fn(T) -> T,
) {
    let m = T::from_u128(mask);
    let len = out.len();
    let (a, b, c) = (&a[..len], &b[..len], &c[..len]);
    macro_rules! map1 {
        (|$x:ident| $e:expr) => {
            for (o, &$x) in out.iter_mut().zip(a) {
                *o = post($e);
            }
        };
    }
    macro_rules! map2 {
        (|$x:ident, $y:ident| $e:expr) => {
            for ((o, &$x), &$y) in out.iter_mut().zip(a).zip(b) {
                *o = post($e);
            }
        };
    }
    match *kind {
        Kind::Const(_) => unreachable!("constants are filled, not mapped"),
        Kind::Mul | Kind::Mul32 => map2!(|x, y| op::mul(x, y, m)),
        Kind::Add => map2!(|x, y| op::add(x, y, m)),
        Kind::Sub => map2!(|x, y| op::sub(x, y, m)),
        Kind::AddShifted(ka, kb) => map2!(|x, y| op::add_shifted(x, ka, y, kb, m)),
        Kind::SubShifted(ka, kb) => map2!(|x, y| op::sub_shifted(x, ka, y, kb, m)),
        Kind::Shl(k) => map1!(|x| op::shl(x, k, m)),
        Kind::Xor(v) => {
            let v = T::from_u128(v);
            map1!(|x| op::xor(x, v, m))
        }
        Kind::Shr(k) => map1!(|x| op::shr(x, k, m)),
        Kind::RoundNearest(k) => {
            let half = T::ONE.shl(k - 1);
            map1!(|x| op::round_nearest(x, k, half, m))
        }
        Kind::Saturate(max) => {
            let max = T::from_u128(max);
            map1!(|x| op::saturate(x, max))
        }
        Kind::LeadingZeros(frac, int_bits) => map1!(|x| op::leading_zeros(x, frac, int_bits)),
        Kind::ShlBy => map2!(|x, k| op::shl_by(x, k, m)),
        Kind::ShrBy => map2!(|x, k| op::shr_by(x, k, m)),
        Kind::Ge => map2!(|x, y| op::ge(x, y)),
        Kind::NonZero => map1!(|x| op::non_zero(x)),
        Kind::Select => {
            for (((o, &s), &y), &n) in out.iter_mut().zip(a).zip(b).zip(c) {
                *o = post(op::select(s, y, n, m));
            }
        }
        Kind::Concat(k) => map2!(|h, l| op::concat(h, l, k, m)),
        Kind::Table(t) => {
            let entries = &tables[t];
            map1!(|x| op::table(entries, x))
        }
        Kind::LeadingZerosSmall(frac, int_bits) => map1!(|x| op::leading_zeros(x, frac, int_bits)),
        Kind::MulNarrow => map2!(|x, y| op::mul(x, y, m)),
        Kind::MulShr { .. } | Kind::MulShrSplit { .. } => {
            unreachable!("fused products run in the u64 path")
        }
    }
}
