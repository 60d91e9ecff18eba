//! The narrow Newton update (y·(1 − 2^(j−p)) + y·o) relies on the range analysis' bound on
//! |1 − q|: |2^p − Q| < 2^(j−1), so the offset o = 2^p + 2^j − Q fits its `newton_offset_bits`
//! and the RTL can read it off the low bits of q. This runs the Newton chain independently of
//! the model on the m values where |1 − m·y| peaks (both ends of every table interval and
//! their neighbours) and on random m, at every width and both forms.

use schlick_rtl::datapath::evaluate;
use schlick_rtl::datapath::{Config, Datapath, MAX_BITS, MIN_BITS};
use schlick_rtl::math::reference::Form;

/// The raw q_k of every step for a raw m (UQ1.p), with the model's truncations.
fn chain(dp: &Datapath, m: u128) -> Vec<u128> {
    let p = dp.q.frac_bits;
    let t = dp.table_bits;
    let index = ((m >> (p - t)) as usize) & (dp.table.len() - 1);
    let mut y = dp.table[index] as u128;
    let mut y_frac = dp.y0.frac_bits;
    let mut qs = Vec::new();
    for _ in 0..dp.newton_steps {
        let q = (m * y) >> y_frac;
        y = (y * ((2u128 << p) - q)) >> y_frac;
        y_frac = p;
        qs.push(q);
    }
    qs
}

fn splitmix(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// m codes to try: both ends of each table interval, three codes either side, and randoms.
fn m_codes(dp: &Datapath, seed: u64) -> Vec<u128> {
    let p = dp.q.frac_bits;
    let t = dp.table_bits;
    let one = 1u128 << p;
    let step = 1u128 << (p - t);
    let mut codes = Vec::new();
    for i in 0..(1u128 << t) {
        let lo = one + i * step;
        let hi = lo + step - 1;
        for k in 0..4u128 {
            codes.push((lo + k).min(2 * one - 1));
            codes.push(hi.saturating_sub(k).max(one));
        }
    }
    let mut state = seed;
    for _ in 0..20_000 {
        codes.push(one + (splitmix(&mut state) as u128 % one));
    }
    codes
}

#[test]
fn every_newton_offset_fits_its_width_at_every_width_and_form() {
    let (mut narrowed, mut steps) = (0, 0);
    for form in [Form::Integral, Form::Printed] {
        for w in MIN_BITS..=MAX_BITS {
            let dp = Datapath::new(&Config::new(w, form).unwrap()).unwrap();
            assert_eq!(dp.newton_offset_bits.len(), dp.newton_steps as usize);
            let p = dp.q.frac_bits;
            for m in m_codes(&dp, w as u64) {
                for (k, q) in chain(&dp, m).into_iter().enumerate() {
                    let Some(bits) = dp.newton_offset_bits[k] else {
                        continue;
                    };
                    // The RTL needs |2^p − Q| < 2^(j−1): then o = 2^p + 2^j − Q lies in
                    // (2^(j−1), 3·2^(j−1)) and follows from the low j + 1 bits of Q alone.
                    let j = bits - 1;
                    assert!(
                        (1u128 << p).abs_diff(q) < (1u128 << (j - 1)),
                        "W={w} {form:?} step {} m={m:#x}: q={q:#x} is outside the {bits}-bit offset's range",
                        k + 1
                    );
                }
            }
            narrowed += dp.newton_offset_bits.iter().flatten().count();
            steps += dp.newton_steps as usize;
        }
    }
    // The narrow form is the rule, not an exception: every default step uses it.
    assert_eq!(narrowed, steps);
}

/// Asserts the narrow form's preconditions for one datapath: j < p, and |2^p − Q| < 2^(j−1) on
/// every m code tried.
fn assert_offsets_hold(dp: &Datapath, what: &str) {
    let p = dp.q.frac_bits;
    for (k, bits) in dp.newton_offset_bits.iter().enumerate() {
        if let Some(bits) = bits {
            assert!(
                bits - 1 < p,
                "{what} step {}: j = {} ≥ p = {p}",
                k + 1,
                bits - 1
            );
        }
    }
    for m in m_codes(dp, 7) {
        for (k, q) in chain(dp, m).into_iter().enumerate() {
            if let Some(bits) = dp.newton_offset_bits[k] {
                let j = bits - 1;
                assert!(
                    (1u128 << p).abs_diff(q) < (1u128 << (j - 1)),
                    "{what} step {} m={m:#x}: q={q:#x} is outside the {bits}-bit offset's range",
                    k + 1
                );
            }
        }
    }
}

#[test]
fn overrides_outside_the_budget_fall_back_to_the_full_update() {
    // Coarse tables and few working bits make |1 − q| large: the bound must then either still
    // hold or leave the step in the full form (a j = p offset once produced y off by y·2^p).
    let mut narrow = 0;
    let mut full = 0;
    for w in [8, 16] {
        for table_bits in [1u32, 2, 3, 6] {
            for entry in [1u32, 2, 3, 5, 8] {
                for steps in [1u32, 2, 3] {
                    for newton_frac in [None, Some(table_bits + 2), Some(12)] {
                        let mut config = Config::new(w, Form::Integral).unwrap();
                        let mut set = vec![
                            format!("table_bits={table_bits}"),
                            format!("table_entry_frac={entry}"),
                            format!("newton_steps={steps}"),
                        ];
                        if let Some(f) = newton_frac {
                            set.push(format!("newton_frac={f}"));
                        }
                        for spec in &set {
                            config.overrides.set(spec).unwrap();
                        }
                        let Ok(dp) = Datapath::new(&config) else {
                            continue;
                        };
                        assert_offsets_hold(&dp, &format!("W={w} {set:?}"));
                        narrow += dp.newton_offset_bits.iter().flatten().count();
                        full += dp.newton_offset_bits.iter().filter(|b| b.is_none()).count();
                    }
                }
            }
        }
    }
    assert!(narrow > 0 && full > 0, "narrow {narrow}, full {full}");
}

#[test]
fn the_independent_chain_matches_the_model() {
    // Guards the test above: its Newton chain is the model's, checked on real inputs.
    for w in [8, 16, 24] {
        let dp = Datapath::new(&Config::new(w, Form::Integral).unwrap()).unwrap();
        for (c, n) in [(0u64, 1u64), (1 << w, 1023), (3 << (w - 2), 100), (5, 7)] {
            let t = evaluate(&dp, c, n, 1 << dp.coef.frac_bits);
            let m = t.get(schlick_rtl::datapath::Signal::M);
            let qs = chain(&dp, m);
            for (k, q) in qs.iter().enumerate() {
                assert_eq!(
                    *q,
                    t.get(schlick_rtl::datapath::Signal::Q(k as u8 + 1)),
                    "W={w} c={c} n={n} step {}",
                    k + 1
                );
            }
        }
    }
}
