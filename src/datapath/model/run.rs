//! Running a compiled [`Plan`] over a batch of inputs, column by column: each step is one
//! loop over the batch in the word it was compiled for, so its dispatch is paid once per
//! batch and the loop vectorizes (with AVX2 where the processor has it).

use super::plan::{Kind, Lane, Plan, Post, Step, kernel};
use super::word::op;
use crate::datapath::graph::Port;

/// Inputs per column of the batch evaluations (a batch's columns stay in the L2 cache).
pub const BATCH: usize = 256;

/// The columns of one batch: slot s of item i lives at `[column(s) * stride + i]`.
#[derive(Clone, Debug, Default)]
pub struct Columns {
    stride: usize,
    narrow: Vec<u64>,
    wide: Vec<u128>,
    /// Three widened operands and one result of a u128 step.
    scratch: Vec<u128>,
}

impl Columns {
    /// Columns for `plan`, `stride` items each.
    pub fn new(plan: &Plan, stride: usize) -> Columns {
        let mut cols = Columns {
            stride,
            narrow: vec![0; plan.narrow_cols * stride],
            wide: vec![0; plan.wide_cols * stride],
            scratch: vec![0; 4 * stride],
        };
        cols.load_constants(plan);
        cols
    }

    /// Writes the plan's constant nodes into their columns.
    pub fn load_constants(&mut self, plan: &Plan) {
        let s = self.stride;
        for &(slot, v) in &plan.consts {
            match plan.lanes[slot] {
                Lane::Narrow(c) => self.narrow[c * s..(c + 1) * s].fill(v as u64),
                Lane::Wide(c) => self.wide[c * s..(c + 1) * s].fill(v),
                Lane::None => {}
            }
        }
    }

    /// Whether these columns were laid out for `plan` with at least `stride` items.
    pub fn fits(&self, plan: &Plan, stride: usize) -> bool {
        self.stride >= stride
            && self.narrow.len() == plan.narrow_cols * self.stride
            && self.wide.len() == plan.wide_cols * self.stride
    }

    /// Writes a node's values for the first `values.len()` items.
    pub fn load_narrow(&mut self, plan: &Plan, slot: usize, values: &[u64]) {
        if let Lane::Narrow(c) = plan.lanes[slot] {
            let s = self.stride;
            self.narrow[c * s..c * s + values.len()].copy_from_slice(values);
        }
    }

    /// The same for a node held in u128.
    pub fn load_wide(&mut self, plan: &Plan, slot: usize, values: &[u128]) {
        if let Lane::Wide(c) = plan.lanes[slot] {
            let s = self.stride;
            self.wide[c * s..c * s + values.len()].copy_from_slice(values);
        }
    }

    /// Item i of a node's value (0 for a node the plan does not compute).
    #[inline(always)]
    pub fn value(&self, plan: &Plan, slot: usize, i: usize) -> u128 {
        match plan.lanes[slot] {
            Lane::Narrow(c) => u128::from(self.narrow[c * self.stride + i]),
            Lane::Wide(c) => self.wide[c * self.stride + i],
            Lane::None => 0,
        }
    }

    /// A node's u64 column, when it is held in one.
    pub fn narrow_column(&self, plan: &Plan, slot: usize, len: usize) -> Option<&[u64]> {
        match plan.lanes[slot] {
            Lane::Narrow(c) => Some(&self.narrow[c * self.stride..c * self.stride + len]),
            _ => None,
        }
    }
}

/// Evaluates `len` items whose inputs `input(port, i)` gives.
#[inline]
pub fn run(plan: &Plan, cols: &mut Columns, len: usize, input: impl Fn(Port, usize) -> u64) {
    debug_assert!(cols.fits(plan, len));
    let s = cols.stride;
    for &(slot, port) in &plan.inputs {
        if let Lane::Narrow(c) = plan.lanes[slot] {
            for (i, v) in cols.narrow[c * s..c * s + len].iter_mut().enumerate() {
                *v = input(port, i);
            }
        }
    }
    execute(plan, cols, len);
}

fn execute(plan: &Plan, cols: &mut Columns, len: usize) {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") {
        // SAFETY: the processor has the features the function is compiled for.
        unsafe { execute_avx2(plan, cols, len) };
        return;
    }
    execute_steps(plan, cols, len);
}

/// The same steps compiled for AVX2 (four u64 lanes a vector).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,bmi1,bmi2,lzcnt,popcnt")]
unsafe fn execute_avx2(plan: &Plan, cols: &mut Columns, len: usize) {
    execute_steps(plan, cols, len);
}

/// One u64 step over the batch, `post` applied to each result before it is stored.
#[inline(always)]
fn narrow_step(
    plan: &Plan,
    step: &Step,
    out: &mut [u64],
    a: &[u64],
    b: &[u64],
    c: &[u64],
    post: impl Fn(u64) -> u64,
) {
    let m = step.mask as u64;
    macro_rules! map2 {
        (|$x:ident, $y:ident| $e:expr) => {
            for ((o, &$x), &$y) in out.iter_mut().zip(a).zip(b) {
                *o = post($e);
            }
        };
    }
    match step.kind {
        Kind::MulShr { pm, k, half } => map2!(|x, y| op::mul_shr(x, y, pm, k, half, m)),
        Kind::MulShrSplit { k, half_hi } => map2!(|x, y| op::mul_shr_split(x, y, k, half_hi, m)),
        Kind::Mul32 => map2!(|x, y| op::mul32(x, y, m)),
        Kind::MulNarrow => map2!(|x, y| op::mul_narrow(x, y, m)),
        Kind::LeadingZerosSmall(frac, int_bits) => {
            for (o, &x) in out.iter_mut().zip(a) {
                *o = post(op::leading_zeros_small(x, frac, int_bits));
            }
        }
        _ => kernel::<u64>(&step.kind, step.mask, &plan.tables, out, a, b, c, post),
    }
}

#[inline(always)]
fn execute_steps(plan: &Plan, cols: &mut Columns, len: usize) {
    let s = cols.stride;
    let Columns {
        narrow,
        wide,
        scratch,
        ..
    } = cols;
    for step in &plan.steps {
        let lane = |slot: usize| plan.lanes[slot];
        if !step.wide {
            let Lane::Narrow(j) = lane(step.dst) else {
                unreachable!("a u64 step writes a u64 column")
            };
            // Operands precede the destination in node order, so they sit in earlier
            // columns and never alias it.
            let (before, rest) = narrow.split_at_mut(j * s);
            let out = &mut rest[..len];
            let col = |k: usize| match lane(step.args[k]) {
                Lane::Narrow(i) => &before[i * s..i * s + len],
                _ => unreachable!("a u64 step reads u64 columns"),
            };
            let (a, b, c) = (col(0), col(1), col(2));
            match step.post {
                Post::None => narrow_step(plan, step, out, a, b, c, |v| v),
                Post::Shr(k, m) => narrow_step(plan, step, out, a, b, c, |v| op::shr(v, k, m)),
                Post::RoundNearest(k, half, m) => narrow_step(plan, step, out, a, b, c, |v| {
                    op::round_nearest(v, k, half, m)
                }),
                Post::Xor(x, m) => narrow_step(plan, step, out, a, b, c, |v| op::xor(v, x, m)),
                Post::Saturate(max) => {
                    narrow_step(plan, step, out, a, b, c, |v| op::saturate(v, max))
                }
            }
            continue;
        }
        // A u128 step: u64 operands are widened into scratch columns first.
        let (operands, result) = scratch.split_at_mut(3 * s);
        for k in 0..step.arity {
            if let Lane::Narrow(i) = lane(step.args[k]) {
                for (w, &v) in operands[k * s..k * s + len]
                    .iter_mut()
                    .zip(&narrow[i * s..i * s + len])
                {
                    *w = u128::from(v);
                }
            }
        }
        // Formed in the result column, then stored in the node's own.
        let out = &mut result[..len];
        let col = |k: usize| match lane(step.args[k]) {
            Lane::Wide(i) => &wide[i * s..i * s + len],
            _ => &operands[k * s..k * s + len],
        };
        kernel::<u128>(
            &step.kind,
            step.mask,
            &plan.tables,
            out,
            col(0),
            col(1),
            col(2),
            |v| v,
        );
        match lane(step.dst) {
            Lane::Wide(j) => wide[j * s..j * s + len].copy_from_slice(out),
            Lane::Narrow(j) => {
                for (n, &v) in narrow[j * s..j * s + len].iter_mut().zip(out.iter()) {
                    *n = v as u64;
                }
            }
            Lane::None => unreachable!("a step writes its node"),
        }
    }
}
