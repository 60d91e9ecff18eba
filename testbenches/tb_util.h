// Helpers of the Verilator co-simulation testbench: compare, read and drive signals of any
// width against 32-bit words (least significant word first), whatever C++ type Verilator
// chose for them (CData, SData, IData, QData, VlWide<N>).
#pragma once
#include "verilated.h"
#include <cstddef>
#include <cstdint>

static inline bool tb_eq(CData a, const uint32_t* e) { return a == e[0]; }
static inline bool tb_eq(SData a, const uint32_t* e) { return a == e[0]; }
static inline bool tb_eq(IData a, const uint32_t* e) { return a == e[0]; }
static inline bool tb_eq(QData a, const uint32_t* e) {
    return a == ((static_cast<uint64_t>(e[1]) << 32) | e[0]);
}
template <std::size_t N>
static inline bool tb_eq(const VlWide<N>& a, const uint32_t* e) {
    for (std::size_t i = 0; i < N; ++i) {
        if (a[i] != e[i]) return false;
    }
    return true;
}

static inline void tb_rd(CData a, uint32_t* o) { o[0] = a; }
static inline void tb_rd(SData a, uint32_t* o) { o[0] = a; }
static inline void tb_rd(IData a, uint32_t* o) { o[0] = a; }
static inline void tb_rd(QData a, uint32_t* o) {
    o[0] = static_cast<uint32_t>(a);
    o[1] = static_cast<uint32_t>(a >> 32);
}
template <std::size_t N>
static inline void tb_rd(const VlWide<N>& a, uint32_t* o) {
    for (std::size_t i = 0; i < N; ++i) o[i] = a[i];
}

static inline void tb_wr(CData& a, const uint32_t* v) { a = static_cast<CData>(v[0]); }
static inline void tb_wr(SData& a, const uint32_t* v) { a = static_cast<SData>(v[0]); }
static inline void tb_wr(IData& a, const uint32_t* v) { a = v[0]; }
static inline void tb_wr(QData& a, const uint32_t* v) {
    a = (static_cast<uint64_t>(v[1]) << 32) | v[0];
}
template <std::size_t N>
static inline void tb_wr(VlWide<N>& a, const uint32_t* v) {
    for (std::size_t i = 0; i < N; ++i) a[i] = v[i];
}
