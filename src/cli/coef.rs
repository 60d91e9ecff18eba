//! `schlick-rtl coef`: the normalization, exact and fitted, continuous and as built.

use super::common::{ConfigArgs, parse_n_list, print_json};
use super::values::int_in;
use super::{Failure, Output};
use crate::datapath::Datapath;
use crate::datapath::{MAX_BITS, MIN_BITS};
use crate::math::reference::{self, Form};
use crate::verify::energy::{self, LoadedCoef, UnitCoefficient};
use serde::Serialize;
use std::f64::consts::PI;

/// Incidence angles (degrees) at which the directional albedo is reported.
const ALBEDO_ANGLES: [f64; 8] = [0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 85.0, 89.0];

/// Arguments of `coef`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Exponents: a list `2,10,100`, a range `1..1023` (inclusive), or both.
    #[arg(long, default_value = "1,2,10,100,1000")]
    n: String,
    /// Also report the quantized unit at this width (its coefficient and ρ_q).
    #[arg(long, value_name = "W", value_parser = int_in(MIN_BITS, MAX_BITS))]
    bits: Option<u32>,
    #[command(flatten)]
    config: ConfigArgs,
}

#[derive(Serialize, schemars::JsonSchema)]
struct Unit {
    bits: u32,
    config_hash: String,
    unit: LoadedCoef,
    continuous: LoadedCoef,
    fit: LoadedCoef,
    fit_clamped: bool,
}

#[derive(Serialize, schemars::JsonSchema)]
struct Row {
    n: f64,
    int_closed: f64,
    int_quadrature: f64,
    int_rel_diff: f64,
    coef: f64,
    coef_quadrature: f64,
    coef_fit: f64,
    rho: f64,
    rho_fit: f64,
    albedo_theta_deg: Vec<f64>,
    albedo: Vec<f64>,
    albedo_max: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    quantized: Option<Unit>,
}

#[derive(Serialize, schemars::JsonSchema)]
struct Summary {
    max_int_rel_diff: f64,
    fit_max_abs_error: f64,
    fit_max_abs_error_at_n: f64,
    fit_rho_max: f64,
    fit_rho_max_at_n: f64,
    fit_gains_energy_count: usize,
    albedo_max: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    unit_rho_q_min: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    unit_rho_q_max: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    continuous_rho_q_max: Option<f64>,
}

/// What `coef --json` prints: the coefficient and energy of each n.
#[derive(Serialize, schemars::JsonSchema)]
pub struct Report {
    form: &'static str,
    rows: Vec<Row>,
    summary: Summary,
}

impl crate::formats::PublicFormat for Report {
    const NAME: &'static str = "coef";
    const VERSION: u32 = 1;
}

/// Runs `coef`.
pub fn run(args: Args, print: Output) -> Result<i32, Failure> {
    let dp = Datapath::new(&args.config.config(args.bits.unwrap_or(16))?)?;
    let ns = parse_n_list(&args.n, &dp)?;
    let form = dp.config.form;
    let rows: Vec<Row> = ns
        .iter()
        .map(|&n_raw| {
            let n = dp.n.value(n_raw as u128);
            let int_closed = reference::int_closed(form, n);
            let int_quadrature = reference::int_quadrature(form, n);
            let coef = 1.0 / (2.0 * PI * int_closed);
            let coef_fit = reference::coef_fit(n);
            let albedo: Vec<f64> = ALBEDO_ANGLES
                .iter()
                .map(|deg| reference::directional_albedo(form, n, coef, deg.to_radians()))
                .collect();
            let quantized = args.bits.map(|_| {
                let uc: UnitCoefficient = energy::unit_coefficient(&dp, n_raw);
                let fit_raw = energy::coef_code(&dp, coef_fit);
                Unit {
                    bits: dp.config.bits,
                    config_hash: dp.hash.clone(),
                    unit: uc.unit,
                    continuous: uc.continuous,
                    fit: LoadedCoef {
                        raw: fit_raw,
                        value: dp.coef.value(fit_raw as u128),
                        rho_q: energy::rho_q(&dp, n_raw, fit_raw),
                    },
                    fit_clamped: fit_raw as u128 == dp.coef.max_raw(),
                }
            });
            Row {
                n,
                int_closed,
                int_quadrature,
                int_rel_diff: ((int_closed - int_quadrature) / int_closed).abs(),
                coef,
                coef_quadrature: 1.0 / (2.0 * PI * int_quadrature),
                coef_fit,
                rho: reference::reflectance(form, n, coef),
                rho_fit: reference::reflectance(form, n, coef_fit),
                albedo_max: albedo.iter().copied().fold(0.0, f64::max),
                albedo_theta_deg: ALBEDO_ANGLES.to_vec(),
                albedo,
                quantized,
            }
        })
        .collect();
    let summary = summarize(&rows);
    if print.json {
        print_json(&Report {
            form: form.name(),
            rows,
            summary,
        })?;
    } else {
        print_text(form, &rows, &summary)?;
    }
    Ok(0)
}

fn summarize(rows: &[Row]) -> Summary {
    let argmax = |key: &dyn Fn(&Row) -> f64| {
        rows.iter()
            .map(|r| (key(r), r.n))
            .fold((f64::MIN, 0.0), |a, b| if b.0 > a.0 { b } else { a })
    };
    let (fit_err, fit_err_n) = argmax(&|r| (r.rho_fit - 1.0).abs());
    let (fit_rho, fit_rho_n) = argmax(&|r| r.rho_fit);
    let quant = |key: &dyn Fn(&Unit) -> f64, max: bool| {
        let vals = rows.iter().filter_map(|r| r.quantized.as_ref().map(key));
        if max {
            vals.reduce(f64::max)
        } else {
            vals.reduce(f64::min)
        }
    };
    Summary {
        max_int_rel_diff: argmax(&|r| r.int_rel_diff).0,
        fit_max_abs_error: fit_err,
        fit_max_abs_error_at_n: fit_err_n,
        fit_rho_max: fit_rho,
        fit_rho_max_at_n: fit_rho_n,
        fit_gains_energy_count: rows.iter().filter(|r| r.rho_fit > 1.0).count(),
        albedo_max: argmax(&|r| r.albedo_max).0,
        unit_rho_q_min: quant(&|u| u.unit.rho_q, false),
        unit_rho_q_max: quant(&|u| u.unit.rho_q, true),
        continuous_rho_q_max: quant(&|u| u.continuous.rho_q, true),
    }
}

fn print_text(form: Form, rows: &[Row], s: &Summary) -> Result<(), Failure> {
    outln!("form {}", form.name())?;
    outln!(
        "{:>8} {:>22} {:>10} {:>14} {:>12} {:>10} {:>10}",
        "n",
        "Int (closed form)",
        "|Δquad|",
        "coef",
        "coef_fit",
        "rho_fit",
        "albedo≤"
    )?;
    for r in rows {
        outln!(
            "{:>8} {:>22.15e} {:>10.1e} {:>14.9} {:>12.6} {:>10.6} {:>10.6}",
            r.n,
            r.int_closed,
            r.int_rel_diff,
            r.coef,
            r.coef_fit,
            r.rho_fit,
            r.albedo_max
        )?;
        if let Some(q) = &r.quantized {
            outln!(
                "{:>8} W={}: unit coef {:.9} rho_q {:.9} | coef(n) rounded {:.9} rho_q {:.9} | fit {:.6} rho_q {:.6}{}",
                "",
                q.bits,
                q.unit.value,
                q.unit.rho_q,
                q.continuous.value,
                q.continuous.rho_q,
                q.fit.value,
                q.fit.rho_q,
                if q.fit_clamped { " (clamped)" } else { "" }
            )?;
        }
    }
    outln!(
        "article's fit: max |rho_fit - 1| = {:.6} at n = {}; largest rho_fit = {:.6} at n = {}; gains energy (rho > 1) at {} of {} exponents",
        s.fit_max_abs_error,
        s.fit_max_abs_error_at_n,
        s.fit_rho_max,
        s.fit_rho_max_at_n,
        s.fit_gains_energy_count,
        rows.len()
    )?;
    outln!(
        "closed form vs quadrature: max relative difference {:.2e}; directional albedo max {:.6}",
        s.max_int_rel_diff,
        s.albedo_max
    )?;
    Ok(())
}
