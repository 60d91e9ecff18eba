//! A plan specialized for a fixed exponent: the steps that do not depend on the coefficient
//! run once over a range of c codes and the values the other steps read are kept, so each
//! further coefficient costs only the coefficient's own steps (the energy search loads a
//! dozen coefficients per n). The results are the same bits as a full evaluation.

use super::plan::{Lane, Plan};
use super::run::{self, BATCH, Columns};
use super::{Batch, Signal};
use crate::datapath::graph::Port;

/// The codes c ∈ [lo, hi) of one n, evaluated up to the coefficient.
pub struct Frozen {
    /// The plan's steps that read the coefficient, directly or not.
    tail: Plan,
    lo: u64,
    hi: u64,
    n: u64,
    /// Each kept node's u64 column over the whole range (none is wider at any W the energy
    /// search runs; wider ones are kept in u128).
    kept_narrow: Vec<(usize, Vec<u64>)>,
    kept_wide: Vec<(usize, Vec<u128>)>,
}

impl Plan {
    /// Evaluates everything that does not depend on the coefficient for c ∈ [lo, hi) and
    /// exponent `n`, keeping what the coefficient's steps read and the signals in `keep`.
    pub fn freeze(&self, lo: u64, hi: u64, n: u64, keep: &[Signal]) -> Frozen {
        let slots = self.slots();
        let mut depends = vec![false; slots];
        for &(slot, port) in &self.inputs {
            depends[slot] = port == Port::Coef;
        }
        for step in &self.steps {
            depends[step.dst] = step.args[..step.arity].iter().any(|&a| depends[a]);
        }
        let mut wanted = vec![false; slots];
        for step in self.steps.iter().filter(|s| depends[s.dst]) {
            for &a in &step.args[..step.arity] {
                wanted[a] |= !depends[a];
            }
        }
        for &(signal, slot) in &self.tags {
            wanted[slot] |= keep.contains(&signal) && !depends[slot];
        }
        let is_input = |slot: usize| self.inputs.iter().any(|&(s, _)| s == slot);
        let kept: Vec<usize> = (0..slots)
            .filter(|&s| wanted[s] && !is_input(s) && self.lanes[s] != Lane::None)
            .collect();
        let tail = Plan {
            steps: self
                .steps
                .iter()
                .filter(|s| depends[s.dst])
                .cloned()
                .collect(),
            ..self.clone()
        };
        let len = (hi - lo) as usize;
        let mut kept_narrow: Vec<(usize, Vec<u64>)> = Vec::new();
        let mut kept_wide: Vec<(usize, Vec<u128>)> = Vec::new();
        for &slot in &kept {
            match self.lanes[slot] {
                Lane::Wide(_) => kept_wide.push((slot, Vec::with_capacity(len))),
                _ => kept_narrow.push((slot, Vec::with_capacity(len))),
            }
        }
        let head = Plan {
            steps: self
                .steps
                .iter()
                .filter(|s| !depends[s.dst])
                .cloned()
                .collect(),
            ..self.clone()
        };
        head.batches(lo, hi, n, 0, |_, batch| {
            for (slot, col) in kept_narrow.iter_mut() {
                col.extend((0..batch.len()).map(|i| batch.value(*slot, i) as u64));
            }
            for (slot, col) in kept_wide.iter_mut() {
                col.extend((0..batch.len()).map(|i| batch.value(*slot, i)));
            }
        });
        Frozen {
            tail,
            lo,
            hi,
            n,
            kept_narrow,
            kept_wide,
        }
    }
}

impl Frozen {
    /// Evaluates the range with coefficient code `coef`; `each(first c, batch)` reads every
    /// batch in order. The batch holds the output, the saturation and the kept signals.
    pub fn batches(&self, coef: u64, mut each: impl FnMut(u64, &Batch)) {
        let mut cols = Columns::new(&self.tail, BATCH);
        let mut start = self.lo;
        while start < self.hi {
            let len = ((self.hi - start) as usize).min(BATCH);
            let at = (start - self.lo) as usize;
            for (slot, col) in &self.kept_narrow {
                cols.load_narrow(&self.tail, *slot, &col[at..at + len]);
            }
            for (slot, col) in &self.kept_wide {
                cols.load_wide(&self.tail, *slot, &col[at..at + len]);
            }
            let n = self.n;
            run::run(&self.tail, &mut cols, len, |port, i| {
                port.pick(start + i as u64, n, coef)
            });
            each(start, &Batch::new(&self.tail, &cols, len));
            start += len as u64;
        }
    }
}
