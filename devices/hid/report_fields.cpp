#include "devices/hid/report_fields.h"

#include <cmath>

namespace vergence::devices::hid {

std::uint64_t read_bits(std::span<const std::uint8_t> report, std::uint32_t start, std::uint32_t size) {
    std::uint64_t v = 0;
    const std::uint32_t n = size > 64 ? 64 : size;
    for (std::uint32_t k = 0; k < n; ++k) {
        const std::uint32_t bit = start + k, byte = bit >> 3;
        if (byte >= report.size()) break;
        v |= std::uint64_t{(report[byte] >> (bit & 7)) & 1u} << k;
    }
    return v;
}

void write_bits(std::span<std::uint8_t> report, std::uint32_t start, std::uint32_t size, std::uint64_t value) {
    const std::uint32_t n = size > 64 ? 64 : size;
    for (std::uint32_t k = 0; k < n; ++k) {
        const std::uint32_t bit = start + k, byte = bit >> 3;
        if (byte >= report.size()) break;
        const std::uint8_t mask = static_cast<std::uint8_t>(1u << (bit & 7));
        if ((value >> k) & 1) report[byte] |= mask;
        else report[byte] &= static_cast<std::uint8_t>(~mask);
    }
}

std::int64_t sign_extend(std::uint64_t value, std::uint32_t size) {
    if (size == 0 || size >= 64) return static_cast<std::int64_t>(value);
    const std::uint64_t sign = std::uint64_t{1} << (size - 1);
    return static_cast<std::int64_t>((value ^ sign) - sign);
}

std::int64_t logical_value(const Field& f, std::span<const std::uint8_t> report, std::uint32_t i) {
    const std::uint64_t raw = read_bits(report, f.start_bit + i * f.size, f.size);
    return f.is_signed() ? sign_extend(raw, f.size) : static_cast<std::int64_t>(raw);
}

double physical_value(const Field& f, std::int64_t logical) {
    double v = static_cast<double>(logical);
    if ((f.physical_min != 0 || f.physical_max != 0) && f.logical_max != f.logical_min)
        v = static_cast<double>(f.physical_min) + (v - static_cast<double>(f.logical_min)) *
                                                      static_cast<double>(f.physical_max - f.physical_min) /
                                                      static_cast<double>(f.logical_max - f.logical_min);
    return v * std::pow(10.0, f.unit_exponent);
}

std::uint32_t array_usage(const Field& f, std::int64_t value) {
    if (value < f.logical_min || value > f.logical_max) return 0;
    const auto index = static_cast<std::size_t>(value - f.logical_min);
    if (index >= f.usages.size()) return 0;
    // Usage ID 0 is "undefined" on every page: an array slot holding it is empty.
    const std::uint32_t u = f.usages[index];
    return (u & 0xFFFF) ? u : 0;
}

std::vector<std::uint32_t> active_usages(const Field& f, std::span<const std::uint8_t> report) {
    std::vector<std::uint32_t> out;
    for (std::uint32_t i = 0; i < f.count; ++i)
        if (const std::uint32_t u = array_usage(f, logical_value(f, report, i))) out.push_back(u);
    return out;
}

std::vector<std::uint8_t> blank_report(const Report& r) {
    std::vector<std::uint8_t> out((r.size_bits + 7) / 8, 0);
    if (r.id && !out.empty()) out[0] = r.id;
    return out;
}

}  // namespace vergence::devices::hid
