// Reading and writing report fields: little-endian bit fields (HID 1.11, 8.4: bit 0 is the
// least significant bit of byte 0), sign-extended when the field's logical minimum is
// negative, and physical values with their unit exponent (6.2.2.7).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "devices/hid/report_descriptor.h"

namespace vergence::devices::hid {

// `size` bits from bit `start`, at most 64; bits past the end of the report read as 0.
std::uint64_t read_bits(std::span<const std::uint8_t> report, std::uint32_t start, std::uint32_t size);
void write_bits(std::span<std::uint8_t> report, std::uint32_t start, std::uint32_t size, std::uint64_t value);
std::int64_t sign_extend(std::uint64_t value, std::uint32_t size);

// Element i of a field as a logical value (fields wider than 64 bits: the low 64 bits).
std::int64_t logical_value(const Field& f, std::span<const std::uint8_t> report, std::uint32_t i);
// The physical value of a logical one: Physical Minimum/Maximum scale it (when both are 0
// they equal the logical ones, HID 1.11 6.2.2.7), then 10^exponent.
double physical_value(const Field& f, std::int64_t logical);
// The usage an array element's logical value selects (HID 1.11, 6.2.2.5: the value indexes
// the field's usages from Logical Minimum), or 0 for an empty slot or a value out of range.
std::uint32_t array_usage(const Field& f, std::int64_t value);
// The usages an array field's elements select, in element order (out-of-range indices, the
// null value, are skipped).
std::vector<std::uint32_t> active_usages(const Field& f, std::span<const std::uint8_t> report);

// The bytes of a report with all fields zero, the report ID in byte 0 when it has one.
std::vector<std::uint8_t> blank_report(const Report& r);

}  // namespace vergence::devices::hid
