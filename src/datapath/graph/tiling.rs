//! Products and sums: a product cut into tiles when one multiplier would be slower than a
//! stage (or wider than a DSP block), thin tiles built from LUTs, and the adder trees that sum
//! partial products.

use super::builder::Builder;
use super::ir::{NodeId, Op};
use crate::datapath::format::Format;

/// Widest operand piece a tile product is built from LUTs for ([`Builder`]'s `thin_in_luts`).
pub const THIN_TILE_BITS: u32 = 7;

impl Builder<'_> {
    /// The exact product a·b in `format` (raw code = raw a × raw b), split into tiles when the
    /// delay model says one multiplier of this shape is slower than a stage may be; the tiles'
    /// partial products are summed by a tree of adders that the scheduler pipelines.
    pub(super) fn mul(
        &mut self,
        name: &str,
        a: NodeId,
        b: NodeId,
        format: Format,
        note: &str,
    ) -> NodeId {
        let (wa, wb) = (self.format(a).width(), self.format(b).width());
        let (ta, tb) = self.model.tile(wa, wb, self.budget);
        if !self.tiles || (ta >= wa && tb >= wb) {
            return self.push(name, Op::Mul(a, b), format, note);
        }
        let a_pieces = self.pieces(name, a, wa, ta, "a");
        let b_pieces = self.pieces(name, b, wb, tb, "b");
        let mut terms = Vec::new();
        for &(pa, la) in &a_pieces {
            for &(pb, lb) in &b_pieces {
                let w = self.format(pa).width() + self.format(pb).width();
                let tile = format!("{}_t", self.nodes[pa].name);
                let tile_name = format!(
                    "{tile}{}",
                    self.nodes[pb].name.rsplit('_').next().unwrap_or("")
                );
                let narrow = self.format(pa).width().min(self.format(pb).width());
                let id = if self.thin_in_luts && narrow <= THIN_TILE_BITS {
                    self.lut_product(&tile_name, pa, pb)
                } else {
                    self.push(
                        &tile_name,
                        Op::Mul(pa, pb),
                        Format::new(w, 0),
                        "partial product (one tile)",
                    )
                };
                terms.push((id, la + lb));
            }
        }
        let sum = self.sum_at_offsets(name, terms, format.width());
        // The sum is the product's raw code: it takes the product's format.
        self.push(name, Op::Slice(sum, 0), format, note)
    }

    /// The operand x (`width` bits) cut into pieces for tiles `tile` bits wide, each with its
    /// lowest bit's offset: equal pieces (the last one no wider than the others), or whole
    /// tiles and a thin remainder when thin strips go to LUTs.
    fn pieces(
        &mut self,
        name: &str,
        x: NodeId,
        width: u32,
        tile: u32,
        tag: &str,
    ) -> Vec<(NodeId, u32)> {
        let count = width.div_ceil(tile);
        let size = if self.thin_in_luts && width - (count - 1) * tile <= THIN_TILE_BITS {
            tile
        } else {
            width.div_ceil(count)
        };
        (0..count)
            .map(|i| {
                let lo = i * size;
                let w = size.min(width - lo);
                let piece = format!("{name}_{tag}{i}");
                let id = self.push(
                    &piece,
                    Op::Slice(x, lo),
                    Format::new(w, 0),
                    &format!("bits {}..{} of {}", lo + w - 1, lo, self.nodes[x].name),
                );
                (id, lo)
            })
            .collect()
    }

    /// Σ term·2^offset over the partial products, summed pairwise, lowest offsets first;
    /// each partial sum is held in at most the product's width `full` (the full product fits
    /// it). Adders are named `<name>_sum<level>`.
    fn sum_at_offsets(&mut self, name: &str, terms: Vec<(NodeId, u32)>, full: u32) -> NodeId {
        let mut level = terms;
        let mut round = 0;
        while level.len() > 1 {
            let mut next = Vec::new();
            for pair in level.chunks(2) {
                if let [(x, ox), (y, oy)] = *pair {
                    // Align to the lower offset; the shift is wires.
                    let base = ox.min(oy);
                    let xs = self.shl(x, ox - base);
                    let ys = self.shl(y, oy - base);
                    let wx = self.format(xs).width();
                    let wy = self.format(ys).width();
                    let w = (wx.max(wy) + 1).min(full - base);
                    let id = self.add(
                        &format!("{name}_sum{round}"),
                        xs,
                        ys,
                        Format::new(w, 0),
                        "sum of partial products",
                    );
                    next.push((id, base));
                } else {
                    next.push(pair[0]);
                }
            }
            level = next;
            round += 1;
        }
        let (sum, offset) = level[0];
        debug_assert_eq!(offset, 0, "the lowest tile sits at bit 0");
        sum
    }

    /// a·b of raw integer codes from LUTs: the wider operand selected by each bit of the
    /// narrower one, shifted, and summed by a tree of adders (no multiplier cell, so the
    /// synthesis keeps it out of the hard multipliers).
    fn lut_product(&mut self, name: &str, a: NodeId, b: NodeId) -> NodeId {
        let (wide, thin) = if self.format(a).width() >= self.format(b).width() {
            (a, b)
        } else {
            (b, a)
        };
        let (ww, tw) = (self.format(wide).width(), self.format(thin).width());
        let zero = self.konst(&format!("{name}_zero"), 0, Format::new(ww, 0));
        let level: Vec<NodeId> = (0..tw)
            .map(|i| {
                let bit = self.push(
                    &format!("{name}_bit{i}"),
                    Op::Slice(thin, i),
                    Format::new(1, 0),
                    &format!("bit {i} of {}", self.nodes[thin].name),
                );
                let row = self.push(
                    &format!("{name}_row{i}"),
                    Op::Select {
                        sel: bit,
                        yes: wide,
                        no: zero,
                    },
                    Format::new(ww, 0),
                    "one row of the LUT product",
                );
                if i == 0 {
                    row
                } else {
                    self.push(
                        &format!("{name}_row{i}_sh"),
                        Op::Shl(row, i),
                        Format::new(ww + i, 0),
                        "the row at its weight",
                    )
                }
            })
            .collect();
        let full = ww + tw;
        let sum = self.sum_tree(&format!("{name}_rows"), level, full, "sum of rows");
        self.push(
            name,
            Op::Slice(sum, 0),
            Format::new(full, 0),
            "partial product from LUTs (a thin tile)",
        )
    }

    /// Σ terms (integral raw codes) by a balanced tree of adders, pairs in order; each sum is
    /// one bit wider than its wider operand, at most `width`. Adders are named `<prefix><level>`.
    pub(super) fn sum_tree(
        &mut self,
        prefix: &str,
        mut level: Vec<NodeId>,
        width: u32,
        note: &str,
    ) -> NodeId {
        let mut round = 0;
        while level.len() > 1 {
            level = level
                .chunks(2)
                .map(|pair| match *pair {
                    [x, y] => {
                        let w = (self.format(x).width().max(self.format(y).width()) + 1).min(width);
                        self.add(&format!("{prefix}{round}"), x, y, Format::new(w, 0), note)
                    }
                    [x] => x,
                    _ => unreachable!(),
                })
                .collect();
            round += 1;
        }
        level[0]
    }
}
