//! The bit-accurate model: the datapath's [`Graph`] compiled once into a [`Plan`] (resolved
//! shifts, masks and table references) and interpreted on raw integer codes, exactly as the
//! generated Verilog computes them: every result is formed at its natural width and held in
//! its node's width, so even bits the range analysis proves zero are dropped as the hardware
//! drops them.

mod frozen;
mod plan;
mod run;
mod word;

pub use frozen::Frozen;
pub use plan::Plan;
pub use run::BATCH;
pub use word::{Word, op};

use crate::datapath::format::{Signal, SignalMap};
use crate::datapath::graph::{Graph, NodeId, Op};
use run::Columns;

/// The named signals of one evaluation, as raw codes in the formats the datapath gives
/// (indexed by [`Signal`]; e is the exponent floor(log2 d)), and whether the output was
/// clamped at its largest code.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Trace {
    /// Every signal's raw value (0 for one the design does not have).
    pub signals: SignalMap<u128>,
    /// Whether the output was clamped at its maximum.
    pub saturated: bool,
}

impl Trace {
    /// The raw value of any signal.
    pub fn get(&self, signal: Signal) -> u128 {
        self.signals[signal]
    }

    /// The output code.
    pub fn out(&self) -> u128 {
        self.signals[Signal::Out]
    }
}

impl std::ops::Index<Signal> for Trace {
    type Output = u128;
    fn index(&self, signal: Signal) -> &u128 {
        &self.signals[signal]
    }
}

impl std::ops::IndexMut<Signal> for Trace {
    fn index_mut(&mut self, signal: Signal) -> &mut u128 {
        &mut self.signals[signal]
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

/// The signals of one batch of evaluations: the columns a [`Plan`] wrote, read item by item.
pub struct Batch<'a> {
    plan: &'a Plan,
    cols: &'a Columns,
    len: usize,
}

impl<'a> Batch<'a> {
    pub(crate) fn new(plan: &'a Plan, cols: &'a Columns, len: usize) -> Batch<'a> {
        Batch { plan, cols, len }
    }

    /// Item i of any node's value.
    #[inline(always)]
    pub fn value(&self, slot: usize, i: usize) -> u128 {
        self.cols.value(self.plan, slot, i)
    }

    /// Items in the batch.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether the batch is empty.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The output code of item i.
    #[inline(always)]
    pub fn output(&self, i: usize) -> u128 {
        self.cols.value(self.plan, self.plan.output, i)
    }

    /// The output codes, when the output is held in 64 bits.
    pub fn outputs_u64(&self) -> Option<&[u64]> {
        self.cols
            .narrow_column(self.plan, self.plan.output, self.len)
    }

    /// Whether item i's output was clamped at its largest code.
    #[inline(always)]
    pub fn saturated(&self, i: usize) -> bool {
        self.plan
            .saturate
            .is_some_and(|(x, max)| self.cols.value(self.plan, x, i) > max)
    }

    /// A named signal's values over the batch (an empty column when the graph has no such
    /// signal; the exponent e is read through [`Batch::signal`]).
    pub fn column(&self, signal: Signal) -> impl Iterator<Item = u128> + '_ {
        let slot = self
            .plan
            .tags
            .iter()
            .find(|(s, _)| *s == signal)
            .map(|&(_, slot)| slot);
        (0..if slot.is_some() { self.len } else { 0 })
            .map(move |i| self.cols.value(self.plan, slot.unwrap_or(0), i))
    }

    /// The output codes over the batch.
    pub fn outputs(&self) -> impl Iterator<Item = u128> + '_ {
        (0..self.len).map(|i| self.output(i))
    }

    /// The raw value of a named signal for item i (0 when the graph has no such signal).
    pub fn signal(&self, signal: Signal, i: usize) -> u128 {
        if signal == Signal::E
            && let Some((lz, max)) = self.plan.exponent
        {
            return u128::from(max) - self.cols.value(self.plan, lz, i);
        }
        self.plan
            .tags
            .iter()
            .find(|(s, _)| *s == signal)
            .map_or(0, |&(_, slot)| self.cols.value(self.plan, slot, i))
    }

    /// Item i's named signals.
    pub fn trace(&self, i: usize) -> Trace {
        self.plan
            .trace_with(|slot| self.cols.value(self.plan, slot, i))
    }

    /// Every node's value for item i.
    pub fn nodes(&self, i: usize) -> Vec<u128> {
        (0..self.plan.slots())
            .map(|slot| self.cols.value(self.plan, slot, i))
            .collect()
    }
}

impl Plan {
    /// Evaluates the codes c ∈ [lo, hi) for one n and coefficient in batches of [`BATCH`],
    /// column by column; `each(first c, batch)` reads every batch, in order.
    pub fn batches(&self, lo: u64, hi: u64, n: u64, coef: u64, mut each: impl FnMut(u64, &Batch)) {
        let mut cols = Columns::new(self, BATCH);
        let mut start = lo;
        while start < hi {
            let len = ((hi - start) as usize).min(BATCH);
            run::run(self, &mut cols, len, |port, i| {
                port.pick(start + i as u64, n, coef)
            });
            each(
                start,
                &Batch {
                    plan: self,
                    cols: &cols,
                    len,
                },
            );
            start += len as u64;
        }
    }

    /// Evaluates the codes c ∈ [lo, hi) for one n and coefficient; calls `each` with every c
    /// and its named signals, in order.
    pub fn run_codes(
        &self,
        lo: u64,
        hi: u64,
        n: u64,
        coef: u64,
        mut each: impl FnMut(u64, &Trace),
    ) {
        self.batches(lo, hi, n, coef, |start, batch| {
            for i in 0..batch.len() {
                each(start + i as u64, &batch.trace(i));
            }
        });
    }

    /// The output codes of c ∈ [lo, hi) for one n and coefficient, appended to `out`.
    pub fn output_codes(&self, lo: u64, hi: u64, n: u64, coef: u64, out: &mut Vec<u128>) {
        self.batches(lo, hi, n, coef, |_, batch| {
            out.extend((0..batch.len()).map(|i| batch.output(i)));
        });
    }

    /// Evaluates many inputs (c, n, coef) in batches; `each(first index, batch)` reads each.
    pub fn batches_of(&self, inputs: &[(u64, u64, u64)], mut each: impl FnMut(usize, &Batch)) {
        let mut cols = Columns::new(self, BATCH);
        for (k, chunk) in inputs.chunks(BATCH).enumerate() {
            run::run(self, &mut cols, chunk.len(), |port, i| {
                let (c, n, coef) = chunk[i];
                port.pick(c, n, coef)
            });
            each(
                k * BATCH,
                &Batch {
                    plan: self,
                    cols: &cols,
                    len: chunk.len(),
                },
            );
        }
    }

    /// The output codes of many inputs (c, n, coef).
    pub fn outputs(&self, inputs: &[(u64, u64, u64)]) -> Vec<u128> {
        let mut out = Vec::with_capacity(inputs.len());
        self.batches_of(inputs, |_, batch| {
            out.extend((0..batch.len()).map(|i| batch.output(i)));
        });
        out
    }

    /// One input, read through `read` (a batch of one).
    fn one<R>(&self, c: u64, n: u64, coef: u64, read: impl FnOnce(&Batch) -> R) -> R {
        thread_local! {
            static COLUMNS: std::cell::RefCell<Columns> = std::cell::RefCell::new(Columns::default());
        }
        COLUMNS.with(|cell| {
            let mut cols = cell.borrow_mut();
            if cols.fits(self, 1) {
                // Another plan of the same shape may have used these columns.
                cols.load_constants(self);
            } else {
                *cols = Columns::new(self, 1);
            }
            run::run(self, &mut cols, 1, |port, _| port.pick(c, n, coef));
            read(&Batch {
                plan: self,
                cols: &cols,
                len: 1,
            })
        })
    }

    /// The named signals, reading each slot's value through `value`.
    fn trace_with(&self, value: impl Fn(usize) -> u128) -> Trace {
        let mut trace = Trace::default();
        for &(signal, slot) in &self.tags {
            trace[signal] = value(slot);
        }
        if let Some((lz, max)) = self.exponent {
            trace[Signal::E] = u128::from(max) - value(lz);
        }
        trace.saturated = self.saturate.is_some_and(|(x, max)| value(x) > max);
        trace
    }
}

/// Evaluates a compiled plan on raw inputs.
#[inline]
pub fn evaluate_plan(plan: &Plan, c: u64, n: u64, coef: u64) -> Trace {
    plan.one(c, n, coef, |batch| batch.trace(0))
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
    plan.one(c, n, coef, |batch| batch.nodes(0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::datapath::{Config, Datapath, evaluate};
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
                assert_eq!(t.out(), out, "W={bits} c={c} n={n}");
                // The tiled graph (the RTL's) gives the same named signals.
                let tiled = evaluate_plan(&dp.plan, c, n, k);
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
        assert_eq!(t[Signal::U], 0);
        assert_eq!(t[Signal::A], 0);
        assert_eq!(dp.d.value(t[Signal::D]), 1.5625);
        assert!((dp.out.value(t.out()) - 0.64).abs() <= dp.out.value(1));
    }
}
