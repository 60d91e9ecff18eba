// Verilator co-simulation testbench of schlick-rtl (issue 3).
//
// Streams the vectors of a schlick-rtl vectors file into the generated pipeline at one per
// clock, with random bubbles (in_valid low) and clock-enable stalls (ce low), and compares
// every registered stage at the cycle its vector sits in it, the valid beside it, and the
// output port at the pipeline's latency. Stops at the first mismatch (unless --keep-going)
// with the vector index, its inputs, and expected/actual per stage; with --trace FILE (a
// trace-enabled build: VCD, or FST when built with TB_TRACE=2) it replays the run and dumps the
// window of cycles before the mismatch, or with --trace-all the whole run on one thread. The
// last line is always `N passed, M failed`.
//
// The vectors file is parsed once into memory; only the simulation loop is timed.
//
// usage: cosim_tb VECTORS [--seed S] [--bubbles P] [--stalls P] [--jobs J|0=auto] [--keep-going]
//                         [--outputs FILE] [--trace FILE [--trace-all]] [--window CYCLES]
// exit: 0 all passed, 1 a mismatch, 2 bad usage or a malformed vectors file.

#include "tb_config.h"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#if TB_TRACE == 2
#include "verilated_fst_c.h"
using TraceFile = VerilatedFstC;
#elif TB_TRACE
#include "verilated_vcd_c.h"
using TraceFile = VerilatedVcdC;
#endif

namespace {

struct Options {
    const char* vectors = nullptr;
    uint64_t seed = 1;
    double bubbles = 0.05;
    double stalls = 0.05;
    int jobs = 1;
    bool keep_going = false;
    const char* outputs = nullptr;
    const char* trace = nullptr;
    bool trace_all = false;
    long window = 0;
};

struct Rng {
    uint64_t s;
    explicit Rng(uint64_t seed) : s(seed * 0x9E3779B97F4A7C15ull + 0x2545F4914F6CDD1Dull) {
        if (s == 0) s = 1;
    }
    uint64_t next64() {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        return s * 0x2545F4914F6CDD1Dull;
    }
    uint32_t next() { return static_cast<uint32_t>(next64() >> 32); }
};

struct Mismatch {
    long vector = -1;
    long cycle = -1;
    int stage = -1;
    int column = -1;  // -1: a valid mismatch
    bool expected_valid = false;
    bool actual_valid = false;
    uint32_t actual[16] = {0};
};

struct Shard {
    long lo = 0, hi = 0;
    long passed = 0, failed = 0, cycles = 0;
    bool has_mismatch = false;
    Mismatch first;
};

std::vector<uint32_t> g_data;
long g_count = 0;
std::vector<uint32_t> g_outputs;
std::atomic<bool> g_stop{false};

[[noreturn]] void die(const char* what, const std::string& detail) {
    std::printf("error: %s%s\n", what, detail.c_str());
    std::printf("0 passed, 0 failed\n");
    std::exit(2);
}

int hexval(char ch) {
    if (ch >= '0' && ch <= '9') return ch - '0';
    if (ch >= 'a' && ch <= 'f') return ch - 'a' + 10;
    if (ch >= 'A' && ch <= 'F') return ch - 'A' + 10;
    return -1;
}

void load(const char* path) {
    FILE* f = std::fopen(path, "rb");
    if (!f) die("cannot open vectors file ", path);
    std::fseek(f, 0, SEEK_END);
    long size = std::ftell(f);
    std::fseek(f, 0, SEEK_SET);
    std::string text(static_cast<size_t>(size), '\0');
    if (size > 0 && std::fread(&text[0], 1, static_cast<size_t>(size), f) != static_cast<size_t>(size)) {
        die("cannot read ", path);
    }
    std::fclose(f);
    size_t eol = text.find('\n');
    if (eol == std::string::npos) die("vectors file has no header line: ", path);
    std::string header = text.substr(0, eol);
    // The Rust side has checked the file (its version among them) before the harness runs.
    if (header.rfind("# schlick-rtl-vectors v", 0) != 0) die("not a schlick-rtl vectors file: ", path);
    std::string want = std::string(" hash=") + TB_HASH + " ";
    if (header.find(want) == std::string::npos) {
        die("vectors are for another configuration; this build is hash=", TB_HASH);
    }
    size_t pos = header.find(" count=");
    long declared = pos == std::string::npos ? 0 : std::atol(header.c_str() + pos + 7);
    g_data.reserve(static_cast<size_t>(declared) * TB_WORDS);
    const char* p = text.c_str() + eol + 1;
    const char* end = text.c_str() + text.size();
    long line = 1;
    while (p < end) {
        ++line;
        if (*p == '\n') { ++p; continue; }
        size_t base = g_data.size();
        g_data.resize(base + TB_WORDS, 0);
        for (int col = 0; col < TB_COLUMNS; ++col) {
            while (p < end && *p == ' ') ++p;
            const char* start = p;
            while (p < end && *p != ' ' && *p != '\n') ++p;
            if (p == start) die("missing column ", std::string(TB_COLUMN[col].name) + " on line " + std::to_string(line));
            const TbColumn& c = TB_COLUMN[col];
            uint32_t* w = &g_data[base + c.offset];
            int nibble = 0;
            for (const char* q = p - 1; q >= start; --q, ++nibble) {
                int v = hexval(*q);
                if (v < 0) die("bad hex digit on line ", std::to_string(line));
                if (v == 0) continue;
                if (nibble / 8 >= c.words || nibble * 4 + (32 - __builtin_clz(static_cast<unsigned>(v))) > c.width) {
                    die("value wider than its column ", std::string(c.name) + " on line " + std::to_string(line));
                }
                w[nibble / 8] |= static_cast<uint32_t>(v) << (4 * (nibble % 8));
            }
        }
        while (p < end && *p == ' ') ++p;
        if (p < end && *p != '\n') die("too many columns on line ", std::to_string(line));
        ++p;
    }
    g_count = static_cast<long>(g_data.size() / TB_WORDS);
    if (declared != g_count) {
        die("header count does not match the lines: ", std::to_string(declared) + " vs " + std::to_string(g_count));
    }
}

// Runs vectors [lo, hi) through a fresh model. With a trace file, dumps cycles in
// [trace_from, trace_to] and stops after trace_to.
void run_shard(const Options& o, int index, Shard& sh, const char* trace_path, long trace_from, long trace_to) {
    auto ctx = std::make_unique<VerilatedContext>();
    ctx->randReset(0);
#if TB_TRACE
    if (trace_path) ctx->traceEverOn(true);
#endif
    auto t = std::make_unique<TbModel>(ctx.get(), "tb");
#if TB_TRACE
    std::unique_ptr<TraceFile> tfp;
    if (trace_path) {
        tfp = std::make_unique<TraceFile>();
        t->trace(tfp.get(), 99);
        tfp->open(trace_path);
    }
#else
    (void)trace_path;
    (void)trace_from;
    (void)trace_to;
#endif
    Rng rng(o.seed * 1000003ull + static_cast<uint64_t>(index));
    const uint32_t bubble_thr = static_cast<uint32_t>(o.bubbles * 4294967295.0);
    const uint32_t stall_thr = static_cast<uint32_t>(o.stalls * 4294967295.0);
    const uint32_t* data = g_data.data();
    const long lo = sh.lo, hi = sh.hi, n = hi - lo;
    long cycle = 0;
    auto tick = [&]() {
        t->clk = 0;
        t->eval();
#if TB_TRACE
        if (tfp && cycle >= trace_from && cycle <= trace_to) tfp->dump(static_cast<uint64_t>(2 * cycle));
#endif
        t->clk = 1;
        t->eval();
#if TB_TRACE
        if (tfp && cycle >= trace_from && cycle <= trace_to) tfp->dump(static_cast<uint64_t>(2 * cycle + 1));
#endif
        ++cycle;
    };
    // Synchronous reset: two cycles with ce high, then every valid must be low.
    t->rst = 1;
    t->ce = 1;
    t->in_valid = 1;
    if (n > 0) tb_drive(t.get(), data + static_cast<size_t>(lo) * TB_WORDS);
    tick();
    tick();
    t->rst = 0;
    for (int k = 0; k < TB_LATENCY; ++k) {
        if (tb_stage_valid(t.get(), k)) {
            sh.has_mismatch = true;
            sh.first.stage = k;
            sh.first.cycle = cycle;
            sh.first.expected_valid = false;
            sh.first.actual_valid = true;
            sh.failed = 1;
            return;
        }
    }
    long slot[TB_LATENCY];
    bool bad[TB_LATENCY];
    for (int k = 0; k < TB_LATENCY; ++k) { slot[k] = -1; bad[k] = false; }
    long next = lo, done = 0;
    while (done < n) {
        if (!o.keep_going && g_stop.load(std::memory_order_relaxed)) break;
        const uint64_t r = rng.next64();
        const bool ce = static_cast<uint32_t>(r) >= stall_thr;
        const bool valid = next < hi && static_cast<uint32_t>(r >> 32) >= bubble_thr;
        // On bubbles and stalls the inputs carry another (nearby, so cached) vector's values:
        // they must be ignored.
        long drive = next;
        if (!valid) {
            drive = next + static_cast<long>(rng.next() & 63u) - 32;
            if (drive < lo) drive = lo;
            if (drive >= hi) drive = hi - 1;
        }
        tb_drive(t.get(), data + static_cast<size_t>(drive) * TB_WORDS);
        __builtin_prefetch(data + static_cast<size_t>(next + 16) * TB_WORDS);
        t->in_valid = valid;
        t->ce = ce;
        tick();
        if (ce) {
            for (int k = TB_LATENCY - 1; k > 0; --k) { slot[k] = slot[k - 1]; bad[k] = bad[k - 1]; }
            slot[0] = valid ? next : -1;
            bad[0] = false;
            if (valid) ++next;
        }
        // Fast path: everything matches. Otherwise re-check stage by stage to find and report.
        const bool all_match = tb_check_all(t.get(), slot, data) == 0;
        for (int k = 0; k < TB_LATENCY && !all_match; ++k) {
            const bool want = slot[k] >= 0;
            const bool got = tb_stage_valid(t.get(), k);
            int col = -2;
            if (want != got) {
                col = -1;
            } else if (want) {
                col = tb_check_stage(t.get(), k, data + static_cast<size_t>(slot[k]) * TB_WORDS);
                if (col < 0) col = -2;
            }
            if (k == TB_LATENCY - 1 && col == -2) {
                // The output port mirrors the last stage.
                if (tb_out_valid(t.get()) != want) {
                    col = -1;
                } else if (want) {
                    const uint32_t* v = data + static_cast<size_t>(slot[k]) * TB_WORDS;
                    uint32_t out[16] = {0};
                    tb_read_out(t.get(), out);
                    const TbColumn& oc = TB_COLUMN[TB_OUT_COLUMN];
                    for (int i = 0; i < oc.words; ++i) {
                        if (out[i] != v[oc.offset + i]) col = TB_OUT_COLUMN;
                    }
                }
            }
            if (col != -2) {
                if (!sh.has_mismatch) {
                    sh.has_mismatch = true;
                    Mismatch& m = sh.first;
                    m.vector = slot[k];
                    m.cycle = cycle;
                    m.stage = k;
                    m.column = col;
                    m.expected_valid = want;
                    m.actual_valid = got;
                    if (col >= 0) tb_read(t.get(), col, m.actual);
                }
                if (!o.keep_going) {
                    sh.failed = 1;
                    sh.cycles = cycle;
                    g_stop.store(true);
                    return;
                }
                if (want) bad[k] = true;
                if (!want) {  // a spurious valid: count it once, it belongs to no vector
                    ++sh.failed;
                }
            }
        }
        if (ce && slot[TB_LATENCY - 1] >= 0) {
            const long v = slot[TB_LATENCY - 1];
            if (!g_outputs.empty()) {
                const TbColumn& oc = TB_COLUMN[TB_OUT_COLUMN];
                uint32_t out[16] = {0};
                tb_read_out(t.get(), out);
                for (int i = 0; i < oc.words; ++i) g_outputs[static_cast<size_t>(v) * oc.words + i] = out[i];
            }
            if (bad[TB_LATENCY - 1]) ++sh.failed; else ++sh.passed;
            ++done;  // retired: a vector reaches the last stage on exactly one enabled edge
        }
#if TB_TRACE
        if (tfp && cycle > trace_to) break;
#endif
        if (cycle > 64 * (n + TB_LATENCY) + 1000000) {
            // A pipeline that never retires its vectors (stuck valids) ends here.
            sh.has_mismatch = true;
            sh.first.cycle = cycle;
            sh.failed += n - done;
            break;
        }
    }
    sh.cycles = cycle;
#if TB_TRACE
    if (tfp) tfp->close();
#endif
}

void hex(const uint32_t* w, int words, char* buf) {
    int top = words - 1;
    while (top > 0 && w[top] == 0) --top;
    int len = std::sprintf(buf, "%x", w[top]);
    for (int i = top - 1; i >= 0; --i) len += std::sprintf(buf + len, "%08x", w[i]);
}

void report(const Mismatch& m) {
    char a[80], b[80];
    if (m.vector < 0) {
        std::printf("MISMATCH at cycle %ld: stage %d (%s) valid is %d, expected %d (no vector there)\n",
                    m.cycle, m.stage + 1, m.stage >= 0 ? TB_STAGE[m.stage] : "?", m.actual_valid, m.expected_valid);
        return;
    }
    const uint32_t* v = &g_data[static_cast<size_t>(m.vector) * TB_WORDS];
    std::printf("MISMATCH at vector %ld (cycle %ld): first differing stage %d of %d, %s\n", m.vector, m.cycle,
                m.stage + 1, TB_LATENCY, TB_STAGE[m.stage]);
    std::printf("  inputs:");
    for (int col = 0; col < TB_COLUMNS; ++col) {
        if (TB_COLUMN[col].stage >= 0) continue;
        hex(v + TB_COLUMN[col].offset, TB_COLUMN[col].words, a);
        std::printf(" %s=0x%s", TB_COLUMN[col].name, a);
    }
    std::printf("\n  %-3s %-16s %-22s %-10s %-36s %s\n", "#", "stage", "register", "format", "expected", "actual");
    for (int col = 0; col < TB_COLUMNS; ++col) {
        const TbColumn& c = TB_COLUMN[col];
        if (c.stage < 0 || c.stage > m.stage) continue;
        hex(v + c.offset, c.words, a);
        if (c.stage < m.stage) {
            std::printf("  %-3d %-16s %-22s %-10s 0x%-34s (equal at its cycle)\n", c.stage + 1, TB_STAGE[c.stage],
                        c.name, c.format, a);
        } else if (m.column < 0) {
            std::printf("  %-3d %-16s %-22s %-10s valid=%d%-28s valid=%d  <-- differs\n", c.stage + 1,
                        TB_STAGE[c.stage], c.name, c.format, m.expected_valid, "", m.actual_valid);
            break;
        } else if (col == m.column) {
            hex(m.actual, c.words, b);
            std::printf("  %-3d %-16s %-22s %-10s 0x%-34s 0x%s  <-- differs\n", c.stage + 1, TB_STAGE[c.stage], c.name,
                        c.format, a, b);
        } else if (col < m.column) {
            std::printf("  %-3d %-16s %-22s %-10s 0x%-34s (equal)\n", c.stage + 1, TB_STAGE[c.stage], c.name, c.format,
                        a);
        }
    }
    if (m.column == TB_OUT_COLUMN && m.stage == TB_LATENCY - 1) {
        std::printf("  (the output port `out` differs from the expected output)\n");
    }
}

}  // namespace

int main(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        auto value = [&](const char* name) -> const char* {
            if (i + 1 >= argc) die("missing value of ", name);
            return argv[++i];
        };
        if (a == "--seed") o.seed = std::strtoull(value("--seed"), nullptr, 10);
        else if (a == "--bubbles") o.bubbles = std::atof(value("--bubbles"));
        else if (a == "--stalls") o.stalls = std::atof(value("--stalls"));
        else if (a == "--jobs") o.jobs = std::atoi(value("--jobs"));
        else if (a == "--keep-going") o.keep_going = true;
        else if (a == "--outputs") o.outputs = value("--outputs");
        else if (a == "--trace") o.trace = value("--trace");
        else if (a == "--trace-all") o.trace_all = true;
        else if (a == "--window") o.window = std::atol(value("--window"));
        else if (!a.empty() && a[0] == '-') die("unknown option ", a);
        else o.vectors = argv[i];
    }
    if (!o.vectors) die("usage: cosim_tb VECTORS [options]", "");
    if (o.bubbles < 0 || o.bubbles >= 1 || o.stalls < 0 || o.stalls >= 1) die("--bubbles/--stalls must be in [0, 1)", "");
    // --jobs 0: automatic, one thread per million vectors up to the number of cores (threads
    // only pay off on long runs).
    const bool auto_jobs = o.jobs < 1;
#if !TB_TRACE
    if (o.trace) die("--trace needs a trace-enabled build", "");
#endif
    if (o.window <= 0) o.window = 4 * TB_LATENCY;
    load(o.vectors);
    if (o.outputs) g_outputs.assign(static_cast<size_t>(g_count) * TB_COLUMN[TB_OUT_COLUMN].words, 0);
    int jobs = o.jobs;
    if (o.trace && o.trace_all) jobs = 1;  // one model traced from the first cycle to the last
    else if (auto_jobs) {
        jobs = static_cast<int>(g_count / 1000000);
        const int cores = static_cast<int>(std::thread::hardware_concurrency());
        if (jobs > cores) jobs = cores;
    }
    if (jobs > g_count / 1024) jobs = static_cast<int>(g_count / 1024);
    if (jobs < 1) jobs = 1;
    std::vector<Shard> shards(static_cast<size_t>(jobs));
    for (int j = 0; j < jobs; ++j) {
        shards[j].lo = g_count * j / jobs;
        shards[j].hi = g_count * (j + 1) / jobs;
    }
    std::printf("loaded %ld vectors (%d columns, latency %d) for configuration %s\n", g_count, TB_COLUMNS, TB_LATENCY,
                TB_HASH);
    std::fflush(stdout);
    auto start = std::chrono::steady_clock::now();
    if (o.trace && o.trace_all) {
        run_shard(o, 0, shards[0], o.trace, 0, std::numeric_limits<long>::max() - 1);
        std::printf("trace of the whole run written to %s\n", o.trace);
    } else if (jobs == 1) {
        run_shard(o, 0, shards[0], nullptr, 0, -1);
    } else {
        std::vector<std::thread> threads;
        for (int j = 0; j < jobs; ++j) {
            threads.emplace_back([&o, &shards, j]() { run_shard(o, j, shards[j], nullptr, 0, -1); });
        }
        for (auto& th : threads) th.join();
    }
    double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    long passed = 0, failed = 0, cycles = 0;
    const Shard* bad = nullptr;
    int bad_index = 0;
    for (int j = 0; j < jobs; ++j) {
        passed += shards[j].passed;
        failed += shards[j].failed;
        cycles += shards[j].cycles;
        if (shards[j].has_mismatch && !bad) { bad = &shards[j]; bad_index = j; }
    }
    std::printf("stats vectors=%ld cycles=%ld seconds=%.6f vectors_per_second=%.0f jobs=%d bubbles=%g stalls=%g seed=%llu\n",
                passed + failed, cycles, seconds, static_cast<double>(passed + failed) / (seconds > 0 ? seconds : 1e-9),
                jobs, o.bubbles, o.stalls, static_cast<unsigned long long>(o.seed));
    if (bad) {
        report(bad->first);
        if (!o.keep_going && passed + failed < g_count) {
            std::printf("stopped at the first mismatch: %ld vectors not run\n", g_count - passed - failed);
        }
#if TB_TRACE
        if (o.trace && !o.trace_all) {
            Shard replay;
            replay.lo = bad->lo;
            replay.hi = bad->hi;
            long from = bad->first.cycle - o.window;
            if (from < 0) from = 0;
            g_stop.store(false);
            Options ro = o;
            ro.keep_going = true;
            run_shard(ro, bad_index, replay, o.trace, from, bad->first.cycle + 1);
            std::printf("trace of cycles %ld..%ld written to %s\n", from, bad->first.cycle + 1, o.trace);
        }
#else
        (void)bad_index;
#endif
    }
    if (o.outputs) {
        FILE* f = std::fopen(o.outputs, "w");
        if (!f) die("cannot write ", o.outputs);
        const TbColumn& oc = TB_COLUMN[TB_OUT_COLUMN];
        char buf[80];
        for (long v = 0; v < g_count; ++v) {
            hex(&g_outputs[static_cast<size_t>(v) * oc.words], oc.words, buf);
            std::fprintf(f, "%s\n", buf);
        }
        std::fclose(f);
    }
    std::printf("%ld passed, %ld failed\n", passed, failed);
    return failed == 0 && !bad ? 0 : 1;
}
