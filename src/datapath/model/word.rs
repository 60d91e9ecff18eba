//! The machine words the model holds values in, and the one definition of every operation's
//! meaning on raw codes. Each evaluation path (one input, a batch, a trace) calls these
//! functions, in u64 where every bit of the value fits and in u128 where one does not.

use std::ops::{BitAnd, BitOr, BitXor};

/// An unsigned machine word holding raw codes.
pub trait Word:
    Copy
    + Default
    + Ord
    + Send
    + Sync
    + 'static
    + BitAnd<Output = Self>
    + BitOr<Output = Self>
    + BitXor<Output = Self>
{
    /// Bits in the word.
    const BITS: u32;
    /// Zero.
    const ZERO: Self;
    /// One.
    const ONE: Self;
    /// The low bits of a u128.
    fn from_u128(v: u128) -> Self;
    /// Zero-extended to u128.
    fn to_u128(self) -> u128;
    /// A u64 zero-extended.
    fn from_u64(v: u64) -> Self;
    /// The low 64 bits.
    fn low_u64(self) -> u64;
    /// a + b, modulo the word.
    fn add(self, other: Self) -> Self;
    /// a − b, modulo the word.
    fn sub(self, other: Self) -> Self;
    /// a·b, modulo the word (the low bits of the exact product).
    fn mul(self, other: Self) -> Self;
    /// x·2^k modulo the word: 0 once k reaches the word's width.
    fn shl(self, k: u32) -> Self;
    /// floor(x / 2^k): 0 once k reaches the word's width.
    fn shr(self, k: u32) -> Self;
    /// x·2^k for k below the word's width (the plan proves it).
    fn shl_lt(self, k: u32) -> Self;
    /// floor(x / 2^k) for k below the word's width.
    fn shr_lt(self, k: u32) -> Self;
    /// Leading zeros within the word.
    fn lz(self) -> u32;
}

macro_rules! word {
    ($t:ty) => {
        impl Word for $t {
            const BITS: u32 = <$t>::BITS;
            const ZERO: Self = 0;
            const ONE: Self = 1;
            #[inline(always)]
            fn from_u128(v: u128) -> Self {
                v as $t
            }
            #[inline(always)]
            fn to_u128(self) -> u128 {
                self as u128
            }
            #[inline(always)]
            fn from_u64(v: u64) -> Self {
                v as $t
            }
            #[inline(always)]
            fn low_u64(self) -> u64 {
                self as u64
            }
            #[inline(always)]
            fn add(self, other: Self) -> Self {
                self.wrapping_add(other)
            }
            #[inline(always)]
            fn sub(self, other: Self) -> Self {
                self.wrapping_sub(other)
            }
            #[inline(always)]
            fn mul(self, other: Self) -> Self {
                self.wrapping_mul(other)
            }
            #[inline(always)]
            fn shl(self, k: u32) -> Self {
                if k >= Self::BITS { 0 } else { self << k }
            }
            #[inline(always)]
            fn shr(self, k: u32) -> Self {
                if k >= Self::BITS { 0 } else { self >> k }
            }
            #[inline(always)]
            fn shl_lt(self, k: u32) -> Self {
                debug_assert!(k < Self::BITS);
                self << (k & (Self::BITS - 1))
            }
            #[inline(always)]
            fn shr_lt(self, k: u32) -> Self {
                debug_assert!(k < Self::BITS);
                self >> (k & (Self::BITS - 1))
            }
            #[inline(always)]
            fn lz(self) -> u32 {
                self.leading_zeros()
            }
        }
    };
}
word!(u64);
word!(u128);

/// What each operation computes, on raw codes held in a word `T`; `m` is the mask of the
/// bits the node holds (the hardware's truncation to the node's width).
pub mod op {
    use super::Word;

    /// The exact product's held bits.
    #[inline(always)]
    pub fn mul<T: Word>(a: T, b: T, m: T) -> T {
        a.mul(b) & m
    }
    /// a + b, held.
    #[inline(always)]
    pub fn add<T: Word>(a: T, b: T, m: T) -> T {
        a.add(b) & m
    }
    /// a − b, held.
    #[inline(always)]
    pub fn sub<T: Word>(a: T, b: T, m: T) -> T {
        a.sub(b) & m
    }
    /// (a·2^ka) + (b·2^kb): an addition whose operands are constant shifts (wires).
    #[inline(always)]
    pub fn add_shifted<T: Word>(a: T, ka: u32, b: T, kb: u32, m: T) -> T {
        a.shl_lt(ka).add(b.shl_lt(kb)) & m
    }
    /// (a·2^ka) − (b·2^kb).
    #[inline(always)]
    pub fn sub_shifted<T: Word>(a: T, ka: u32, b: T, kb: u32, m: T) -> T {
        a.shl_lt(ka).sub(b.shl_lt(kb)) & m
    }
    /// x·2^k, held.
    #[inline(always)]
    pub fn shl<T: Word>(x: T, k: u32, m: T) -> T {
        x.shl_lt(k) & m
    }
    /// x ^ v, held.
    #[inline(always)]
    pub fn xor<T: Word>(x: T, v: T, m: T) -> T {
        (x ^ v) & m
    }
    /// floor(x / 2^k), held (a slice or a truncation).
    #[inline(always)]
    pub fn shr<T: Word>(x: T, k: u32, m: T) -> T {
        x.shr_lt(k) & m
    }
    /// (x + half) / 2^k, half = 2^(k−1): round to nearest, ties up.
    #[inline(always)]
    pub fn round_nearest<T: Word>(x: T, k: u32, half: T, m: T) -> T {
        x.add(half).shr_lt(k) & m
    }
    /// min(x, max): saturation.
    #[inline(always)]
    pub fn saturate<T: Word>(x: T, max: T) -> T {
        x.min(max)
    }
    /// Leading zeros of x's integer part (x / 2^frac) within `int_bits`, at most
    /// int_bits − 1.
    #[inline(always)]
    pub fn leading_zeros<T: Word>(x: T, frac: u32, int_bits: u32) -> T {
        // int < 2^int_bits, so its leading zeros within the word are at least
        // BITS − int_bits (BITS of them for 0, giving int_bits).
        let int = x.shr(frac);
        let lz = int.lz() + int_bits - T::BITS;
        T::from_u64(u64::from(lz.min(int_bits.saturating_sub(1))))
    }

    /// [`leading_zeros`] for an integer part below 2^52, in u64: read from the exponent of
    /// the exact double `2^52 + int` minus 2^52, which vectorizes where a count of leading
    /// zeros does not.
    #[inline(always)]
    pub fn leading_zeros_small(x: u64, frac: u32, int_bits: u32) -> u64 {
        const TWO52: u64 = 0x4330_0000_0000_0000;
        let int = x >> frac;
        // 2^52 + int is exact; subtracting 2^52 leaves int as a double (0.0 for 0).
        let v = f64::from_bits(TWO52 | int) - f64::from_bits(TWO52);
        let field = v.to_bits() >> 52;
        // floor(log2 int) + 1 = field − 1022 for int ≥ 1, and 0 for int = 0.
        let bits = field.saturating_sub(1022);
        let lz = u64::from(int_bits) - bits;
        lz.min(u64::from(int_bits.saturating_sub(1)))
    }
    /// x·2^amount, held (a barrel shifter).
    #[inline(always)]
    pub fn shl_by<T: Word>(x: T, amount: T, m: T) -> T {
        x.shl(amount.low_u64().min(255) as u32) & m
    }
    /// floor(x / 2^amount), held.
    #[inline(always)]
    pub fn shr_by<T: Word>(x: T, amount: T, m: T) -> T {
        x.shr(amount.low_u64().min(255) as u32) & m
    }
    /// 1 when a ≥ b.
    #[inline(always)]
    pub fn ge<T: Word>(a: T, b: T) -> T {
        if a >= b { T::ONE } else { T::ZERO }
    }
    /// 1 when x ≠ 0.
    #[inline(always)]
    pub fn non_zero<T: Word>(x: T) -> T {
        if x != T::ZERO { T::ONE } else { T::ZERO }
    }
    /// `yes` when sel ≠ 0, else `no`, held.
    #[inline(always)]
    pub fn select<T: Word>(sel: T, yes: T, no: T, m: T) -> T {
        (if sel != T::ZERO { yes } else { no }) & m
    }
    /// hi·2^k | lo, held (k is lo's width).
    #[inline(always)]
    pub fn concat<T: Word>(hi: T, lo: T, k: u32, m: T) -> T {
        (hi.shl(k) | lo) & m
    }
    /// entries[index].
    #[inline(always)]
    pub fn table<T: Word>(entries: &[u64], index: T) -> T {
        T::from_u64(entries[index.low_u64() as usize])
    }
    /// [`mul`] of two operands below 2^32: the product exactly, one 32 × 32 → 64 multiply
    /// (the same result as `mul`; the narrowing only tells the compiler the operands' width).
    #[inline(always)]
    pub fn mul32(a: u64, b: u64, m: u64) -> u64 {
        mul(u64::from(a as u32), u64::from(b as u32), m)
    }
    /// [`mul`] where a < 2^32: two 32 × 32 → 64 multiplies of b's halves (the low 64 bits
    /// of a·b, as `mul` gives them).
    #[inline(always)]
    pub fn mul_narrow(a: u64, b: u64, m: u64) -> u64 {
        let (b0, b1) = (b & 0xffff_ffff, b >> 32);
        let a = a & 0xffff_ffff;
        (a * b0).wrapping_add((a * b1) << 32) & m
    }

    /// [`mul_shr`] for operands below 2^63 with p + half below 2^96, 32 ≤ k < 96 and half's
    /// low 32 bits zero (k ≥ 33 when rounding): the product's 32-bit limbs summed at 2^32,
    /// all in 64-bit words (the plan checks these conditions before it picks this form). p >> 32 = (a0·b0 >> 32) + a0·b1 + a1·b0 + a1·b1·2^32
    /// exactly, since the other terms are multiples of 2^32.
    #[inline(always)]
    pub fn mul_shr_split(a: u64, b: u64, k: u32, half_hi: u64, m: u64) -> u64 {
        let (a0, a1) = (a & 0xffff_ffff, a >> 32);
        let (b0, b1) = (b & 0xffff_ffff, b >> 32);
        let p_hi = ((a0 * b0) >> 32) + a0 * b1 + a1 * b0 + ((a1 * b1) << 32);
        (p_hi + half_hi) >> (k - 32) & m
    }

    /// A product wider than 64 bits whose held bits are then moved right by k (rounded to
    /// nearest when `half` ≠ 0): formed in 128 bits from 64-bit operands, the result held in
    /// 64 bits. The same [`mul`] and [`round_nearest`] as the unfused pair.
    #[inline(always)]
    pub fn mul_shr(a: u64, b: u64, pm: u128, k: u32, half: u128, m: u64) -> u64 {
        let p = mul(u128::from(a), u128::from(b), pm);
        round_nearest(p, k, half, u128::from(m)) as u64
    }
}
