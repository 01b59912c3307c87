#include "devices/hid/report_decoder.h"

#include <algorithm>
#include <cstring>

#include "devices/hid/report_fields.h"

namespace vergence::devices::hid {
namespace {

constexpr std::uint32_t kFastMaxBits = 57;  // with a shift of up to 7, fits one 64-bit load
constexpr std::uint32_t kStackReportBytes = 1024;  // reports up to this size decode from the stack

}  // namespace

ReportDecoder::ReportDecoder(const Descriptor& desc, ReportType type) : numbered_(desc.numbered) {
    by_id_.fill(-1);
    for (const Report& r : desc.reports) {
        if (r.type != type) continue;
        Compiled c;
        c.info.report = &r;
        c.info.bytes = (r.size_bits + 7) / 8;
        std::uint32_t out = 0;
        for (const Field& f : r.fields) {
            c.info.fields.push_back({&f, out});
            for (std::uint32_t i = 0; i < f.count; ++i, ++out) {
                const std::uint32_t start = f.start_bit + i * f.size;
                if (f.size == 0) {
                    c.zero_width.push_back(out);
                    continue;
                }
                if (f.size <= kFastMaxBits) {
                    Fast e;
                    e.byte = start / 8;
                    e.left = static_cast<std::uint8_t>(64 - start % 8 - f.size);
                    e.right = static_cast<std::uint8_t>(64 - f.size);
                    e.out = out;
                    (f.is_signed() ? c.signed_fast : c.unsigned_fast).push_back(e);
                } else {
                    c.slow.push_back({start, f.size, out, f.is_signed()});
                }
            }
        }
        c.info.value_count = out;
        max_values_ = std::max(max_values_, out);
        by_id_[r.id] = static_cast<std::int16_t>(reports_.size());
        reports_.push_back(std::move(c));
    }
}

const ReportDecoder::CompiledReport* ReportDecoder::decode(std::span<const std::uint8_t> data,
                                                           std::span<std::int64_t> values) const {
    const std::int16_t index = numbered_ ? (data.empty() ? std::int16_t{-1} : by_id_[data[0]]) : by_id_[0];
    if (index < 0) return nullptr;
    const Compiled& c = reports_[static_cast<std::size_t>(index)];
    if (values.size() < c.info.value_count) return nullptr;

    // Every fast element may load 8 bytes from its first byte: decode from a zero-padded copy
    // unless the buffer already reaches 8 bytes past the layout's end.
    const std::uint8_t* p = data.data();
    std::array<std::uint8_t, kStackReportBytes + 8> stack;
    std::vector<std::uint8_t> heap;
    if (data.size() < c.info.bytes + 8) {
        std::uint8_t* buf = stack.data();
        if (c.info.bytes > kStackReportBytes) {
            heap.assign(c.info.bytes + 8, 0);
            buf = heap.data();
        }
        const std::size_t n = std::min<std::size_t>(data.size(), c.info.bytes);
        if (n) std::memcpy(buf, data.data(), n);
        std::memset(buf + n, 0, c.info.bytes + 8 - n);
        p = buf;
    }
    std::int64_t* out = values.data();
    for (const Fast& e : c.unsigned_fast) {
        std::uint64_t w;
        std::memcpy(&w, p + e.byte, 8);
        out[e.out] = static_cast<std::int64_t>((w << e.left) >> e.right);
    }
    for (const Fast& e : c.signed_fast) {
        std::uint64_t w;
        std::memcpy(&w, p + e.byte, 8);
        out[e.out] = static_cast<std::int64_t>(w << e.left) >> e.right;
    }
    for (const std::uint32_t o : c.zero_width) out[o] = 0;
    const std::span<const std::uint8_t> padded(p, c.info.bytes);
    for (const Slow& e : c.slow) {
        const std::uint64_t raw = read_bits(padded, e.start_bit, e.size);
        out[e.out] = e.is_signed ? sign_extend(raw, e.size) : static_cast<std::int64_t>(raw);
    }
    return &c.info;
}

std::vector<std::uint8_t> ReportDecoder::wide_bytes(const Field& f, std::span<const std::uint8_t> data,
                                                    std::uint32_t i) {
    std::vector<std::uint8_t> out((f.size + 7) / 8, 0);
    const std::uint32_t start = f.start_bit + i * f.size;
    for (std::uint32_t k = 0; k < f.size; k += 8) {
        const std::uint32_t n = std::min<std::uint32_t>(8, f.size - k);
        out[k / 8] = static_cast<std::uint8_t>(read_bits(data, start + k, n));
    }
    return out;
}

}  // namespace vergence::devices::hid
