//! The specular term evaluated three ways, and the sparse deduplicated sampling that makes
//! the model and the co-simulation cost what the scene calls for.
//!
//! The geometric pass ([`super::geometry::trace`]) lists every (pixel, light) sample that is
//! hit, front-facing, lit and has c > 0. Here each sample's c is rounded into UQ1.W; samples
//! whose code is 0 need no evaluation (the unit gives exactly 0 there: s = 0). The rest are
//! reduced to their distinct unit inputs (c code, n, coef) — at most one per distinct
//! (c code, material) pair — evaluated once, sorted, and scattered back by index.

use super::format::Scene;
use super::geometry::{Frame, Sample};
use crate::datapath::{Datapath, MAX_BITS, Signal};
use crate::datapath::{evaluate, model::round_nearest};
use crate::error::InputError;
use crate::math::reference;
use crate::verify::contract::Input;
use crate::verify::energy;
use rayon::prelude::*;
use serde::Serialize;
use std::collections::{BTreeSet, HashMap};

/// Widest W at which the unit's own coefficient is searched (it costs passes over 2^W codes);
/// above it the continuous coef(n), rounded toward zero, is loaded.
pub const UNIT_COEF_MAX_BITS: u32 = 20;

/// Which evaluation of the lobe.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum Evaluation {
    /// f64 with the continuous cosine and the exact coef(n): the ideal picture.
    Exact,
    /// The bit-accurate model on the quantized cosine.
    Model,
    /// The generated Verilog in a simulator, on the same vectors as the model.
    Rtl,
}

impl Evaluation {
    /// Lower-case name (file stem and summary key).
    pub fn name(self) -> &'static str {
        match self {
            Evaluation::Exact => "exact",
            Evaluation::Model => "model",
            Evaluation::Rtl => "rtl",
        }
    }
}

/// What the scene asks of the hardware: the design is specialized to it.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, schemars::JsonSchema)]
pub struct Specialization {
    /// Whether any material is normalized (otherwise no coefficient multiplier at all).
    pub normalize: bool,
    /// The one coefficient code every material loads, when they share one.
    pub constant_coef: Option<u64>,
    /// The one exponent code, when the scene has a single exponent.
    pub constant_n: Option<u64>,
}

/// The unit as the scene uses it at one width: the datapath and each material's inputs.
#[derive(Clone, Debug)]
pub struct UnitSetup {
    /// The datapath at this width.
    pub dp: Datapath,
    /// Raw exponent code per material.
    pub n_raw: Vec<u64>,
    /// Coefficient code per material (1.0 for unnormalized ones in a normalizing design).
    pub coef_raw: Vec<u64>,
    /// Whether each material is normalized.
    pub normalized: Vec<bool>,
    /// How the coefficient was chosen: `unit` (normalizes the quantized unit) or
    /// `continuous` (coef(n) rounded toward zero, above [`UNIT_COEF_MAX_BITS`]).
    pub coef_kind: &'static str,
    /// The design specialization.
    pub spec: Specialization,
    /// Materials some object uses, ascending.
    pub used_materials: Vec<usize>,
    /// Per material: `Some` for a lobe model other than `modified` — not through the unit,
    /// evaluated exactly in every image (see [`Bypass`]).
    pub bypass: Vec<Option<Bypass>>,
}

/// A material whose lobe model is not the unit's: its model and RTL images use the exact
/// f64 lobe, the same values as the exact image.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bypass {
    /// The lobe model.
    pub model: crate::compare::LobeModel,
    /// The exponent.
    pub n: f64,
    /// The coefficient: the model's own normalizer 1/(2π·Int), or 1 when unnormalized.
    pub coef: f64,
}

impl Bypass {
    /// The material's bypass, or `None` when its lobe goes through the unit.
    pub fn of(scene: &Scene, m: usize) -> Option<Bypass> {
        let mat = &scene.materials[m];
        let form = scene.unit.form;
        (mat.model != crate::compare::LobeModel::Modified).then(|| Bypass {
            model: mat.model,
            n: mat.n,
            coef: if scene.normalized(m) {
                mat.model.coef(form, mat.n)
            } else {
                1.0
            },
        })
    }

    /// The exact lobe value at cosine `c`.
    pub fn value(&self, form: reference::Form, c: f64) -> f64 {
        self.coef * self.model.at_cosine(form, c, self.n)
    }
}

impl UnitSetup {
    /// Builds the datapath at width `bits` and each material's codes.
    pub fn new(scene: &Scene, bits: u32) -> Result<Self, InputError> {
        if !(crate::datapath::MIN_BITS..=MAX_BITS).contains(&bits) {
            return Err(InputError::new(
                "--bits",
                bits,
                format!("{}..={MAX_BITS}", crate::datapath::MIN_BITS),
            ));
        }
        let dp = Datapath::new(&scene.unit.config(bits)?)?;
        let used: BTreeSet<usize> = scene.object_material.iter().copied().collect();
        let used_materials: Vec<usize> = used.into_iter().collect();
        let bypass: Vec<Option<Bypass>> = (0..scene.materials.len())
            .map(|m| Bypass::of(scene, m))
            .collect();
        // The materials whose lobe goes through the unit: the design is specialized to them.
        let unit_materials: Vec<usize> = used_materials
            .iter()
            .copied()
            .filter(|&m| bypass[m].is_none())
            .collect();
        let normalized: Vec<bool> = (0..scene.materials.len())
            .map(|m| scene.normalized(m))
            .collect();
        let normalize = unit_materials.iter().any(|&m| normalized[m]);
        let one = 1u128 << dp.coef.frac_bits;
        if normalize && unit_materials.iter().any(|&m| !normalized[m]) && one > dp.coef.max_raw() {
            return Err(InputError::new(
                "unit.n_max",
                dp.config.n_max,
                "a range whose coefficient format holds 1.0 (needed by unnormalized materials)",
            ));
        }
        let n_raw: Vec<u64> = scene
            .materials
            .iter()
            .map(|m| (m.n * (dp.config.n_frac as f64).exp2()) as u64)
            .collect();
        let coef_kind = if bits <= UNIT_COEF_MAX_BITS {
            "unit"
        } else {
            "continuous"
        };
        // One coefficient search per distinct normalized exponent.
        let mut by_n: HashMap<u64, u64> = HashMap::new();
        let coef_raw: Vec<u64> = (0..scene.materials.len())
            .map(|m| {
                if !normalized[m] || !normalize || bypass[m].is_some() {
                    return one as u64;
                }
                *by_n.entry(n_raw[m]).or_insert_with(|| {
                    if bits <= UNIT_COEF_MAX_BITS {
                        energy::unit_coefficient(&dp, n_raw[m]).unit.raw
                    } else {
                        let n = dp.n.value(n_raw[m] as u128);
                        energy::coef_code(&dp, reference::coef_exact(dp.config.form, n))
                    }
                })
            })
            .collect();
        let distinct = |v: &[u64]| {
            let set: BTreeSet<u64> = unit_materials.iter().map(|&m| v[m]).collect();
            (set.len() == 1).then(|| *set.iter().next().expect("one element"))
        };
        let spec = Specialization {
            normalize,
            constant_coef: if normalize { distinct(&coef_raw) } else { None },
            constant_n: distinct(&n_raw),
        };
        Ok(UnitSetup {
            dp,
            n_raw,
            coef_raw,
            normalized,
            coef_kind,
            spec,
            used_materials,
            bypass,
        })
    }

    /// The same unit without specialization: the general design (coefficient and n as
    /// inputs, the multiplier kept), with unnormalized materials loading 1.0.
    pub fn general(mut self) -> Result<Self, InputError> {
        if (1u128 << self.dp.coef.frac_bits) > self.dp.coef.max_raw() {
            return Err(InputError::new(
                "unit.n_max",
                self.dp.config.n_max,
                "a range whose coefficient format holds 1.0 (needed by the general design)",
            ));
        }
        self.spec = Specialization {
            normalize: true,
            constant_coef: None,
            constant_n: None,
        };
        Ok(self)
    }

    /// The UQ1.W code of a cosine, rounded to nearest.
    pub fn c_code(&self, c: f64) -> u64 {
        let one = 1u64 << self.dp.config.bits;
        ((c.clamp(0.0, 1.0) * one as f64).round() as u64).min(one)
    }

    /// The unit input of a sample, or `None` when its code is 0 (output exactly 0) or its
    /// material's lobe does not go through the unit.
    pub fn input(&self, sample: &Sample) -> Option<Input> {
        let c = self.c_code(sample.c);
        let m = sample.material as usize;
        (c > 0 && self.bypass[m].is_none()).then(|| Input {
            c,
            n: self.n_raw[m],
            coef: self.coef_raw[m],
        })
    }

    /// The model's output code for one input, as the specialized design computes it.
    pub fn model_out(&self, input: Input) -> u128 {
        let dp = &self.dp;
        if self.spec.normalize {
            evaluate(dp, input.c, input.n, input.coef).out()
        } else if dp.float.is_some() {
            // A float's normalization gives coef = 1.0 exactly the coefficient-free output.
            evaluate(dp, input.c, input.n, 1u64 << dp.coef.frac_bits).out()
        } else {
            // No coefficient multiplier: f rounded straight into the output format.
            let f = evaluate(dp, input.c, input.n, 0)[Signal::F];
            round_nearest(f, dp.f.frac_bits, dp.out.frac_bits).min(dp.out.max_raw())
        }
    }

    /// The value of an output code.
    pub fn out_value(&self, out: u128) -> f64 {
        self.dp.encoding.decode(out)
    }

    /// |model − exact| in output ulps on quantized inputs (the contract's measure).
    pub fn error_ulps(&self, input: Input, out: u128) -> f64 {
        let dp = &self.dp;
        let c = dp.c.value(input.c as u128);
        let n = dp.n.value(input.n as u128);
        let coef = if self.spec.normalize {
            dp.coef.value(input.coef as u128)
        } else {
            1.0
        };
        let exact = coef * reference::lobe(dp.config.form, c, n);
        dp.encoding.error_units(out, exact)
    }
}

/// The distinct vectors a scene needs at one width, and how samples map onto them.
#[derive(Clone, Debug, PartialEq)]
pub struct Vectors {
    /// Distinct unit inputs, sorted (deterministic order for files and simulators).
    pub inputs: Vec<Input>,
    /// Per sample of the frame: index into `inputs`, or `u32::MAX` when c rounds to 0.
    pub index: Vec<u32>,
    /// Samples with a non-zero c code (evaluations a per-sample unit would make).
    pub samples: u64,
    /// Distinct (c code, material) pairs among them.
    pub pairs: u64,
}

/// Deduplicates the frame's samples into unit inputs.
pub fn collect(frame: &Frame, setup: &UnitSetup) -> Vectors {
    let keyed: Vec<Option<Input>> = frame.samples.par_iter().map(|s| setup.input(s)).collect();
    let pairs: BTreeSet<(u64, u32)> = frame
        .samples
        .iter()
        .zip(&keyed)
        .filter_map(|(s, k)| k.map(|input| (input.c, s.material)))
        .collect();
    let distinct: BTreeSet<Input> = keyed.iter().flatten().copied().collect();
    let inputs: Vec<Input> = distinct.into_iter().collect();
    let position: HashMap<Input, u32> = inputs
        .iter()
        .enumerate()
        .map(|(i, &input)| (input, i as u32))
        .collect();
    let index = keyed
        .iter()
        .map(|k| k.map_or(u32::MAX, |input| position[&input]))
        .collect();
    Vectors {
        samples: keyed.iter().flatten().count() as u64,
        pairs: pairs.len() as u64,
        inputs,
        index,
    }
}

/// The model's outputs for the distinct inputs.
pub fn model_outputs(setup: &UnitSetup, inputs: &[Input]) -> Vec<u128> {
    inputs.par_iter().map(|&i| setup.model_out(i)).collect()
}

/// Adds `value(sample) · weight` to the base radiance of each sample's pixel, in sample order
/// (the same order for every evaluation, so equal lobe values give equal bytes).
fn compose(frame: &Frame, value: impl Fn(usize, &Sample) -> f64) -> Vec<[f64; 3]> {
    let mut image = frame.base.clone();
    for (i, s) in frame.samples.iter().enumerate() {
        let f = value(i, s);
        if f != 0.0 {
            let px = &mut image[s.pixel as usize];
            for (p, w) in px.iter_mut().zip(s.weight) {
                *p += w * f;
            }
        }
    }
    image
}

/// Scatters outputs of the distinct vectors back into a radiance image.
pub fn scatter(
    frame: &Frame,
    setup: &UnitSetup,
    vectors: &Vectors,
    outputs: &[u128],
) -> Vec<[f64; 3]> {
    let form = setup.dp.config.form;
    compose(frame, |i, s| {
        match (&setup.bypass[s.material as usize], vectors.index[i]) {
            (Some(b), _) => b.value(form, s.c),
            (None, u32::MAX) => 0.0,
            (None, k) => setup.out_value(outputs[k as usize]),
        }
    })
}

/// The model evaluated at every sample, without deduplication (the reference the sparse path
/// must equal).
pub fn model_every_sample(frame: &Frame, setup: &UnitSetup) -> Vec<[f64; 3]> {
    let values: Vec<f64> = frame
        .samples
        .par_iter()
        .map(|s| match &setup.bypass[s.material as usize] {
            Some(b) => b.value(setup.dp.config.form, s.c),
            None => setup
                .input(s)
                .map_or(0.0, |i| setup.out_value(setup.model_out(i))),
        })
        .collect();
    compose(frame, |i, _| values[i])
}

/// The exact radiance image: continuous c, each material's lobe model with its exact
/// coefficient (coef(n) for `modified`; none when unnormalized).
pub fn exact_image(scene: &Scene, frame: &Frame) -> Vec<[f64; 3]> {
    let form = scene.unit.form;
    let coefs: Vec<f64> = (0..scene.materials.len())
        .map(|m| {
            if scene.normalized(m) {
                scene.materials[m].model.coef(form, scene.materials[m].n)
            } else {
                1.0
            }
        })
        .collect();
    compose(frame, |_, s| {
        let m = s.material as usize;
        let mat = &scene.materials[m];
        coefs[m] * mat.model.at_cosine(form, s.c, mat.n)
    })
}
