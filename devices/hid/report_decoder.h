// The compiled form of a report layout: every element of every field of one report type
// flattened into a table of (byte, shift, width, sign) once, so that decoding a report is one
// tight loop of unaligned 64-bit loads, shifts and sign extensions with no per-field
// branching. Elements that straddle more than eight bytes or are wider than 57 bits take a
// slower bit-by-bit path; fields wider than 64 bits yield their low 64 bits here and their
// bytes through wide_bytes(); elements of Report Size 0 occupy no bits and read as 0.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "devices/hid/report_descriptor.h"

namespace vergence::devices::hid {

class ReportDecoder {
public:
    // Where one field's values are in the output: values[first .. first + count).
    struct FieldSlot {
        const Field* field = nullptr;
        std::uint32_t first = 0;
    };
    struct CompiledReport {
        const Report* report = nullptr;
        std::uint32_t bytes = 0;  // the report's size, ID byte included
        std::uint32_t value_count = 0;  // elements over all its fields
        std::vector<FieldSlot> fields;
    };

    ReportDecoder() = default;
    // `desc` must outlive the decoder (it points into the descriptor's reports and fields).
    ReportDecoder(const Descriptor& desc, ReportType type);

    // The compiled report for an ID (0 for descriptors without IDs), or nullptr.
    const CompiledReport* find(std::uint8_t id) const {
        const std::int16_t i = by_id_[id];
        return i < 0 ? nullptr : &reports_[static_cast<std::size_t>(i)].info;
    }
    // The report a buffer holds (its first byte when the descriptor is numbered).
    const CompiledReport* report_for(std::span<const std::uint8_t> data) const {
        if (!numbered_) return find(0);
        return data.empty() ? nullptr : find(data[0]);
    }
    // The most values any report decodes to: the size `values` needs.
    std::uint32_t max_values() const { return max_values_; }

    // Decodes a report into one logical value per element, in field order. A report shorter
    // than its layout reads as if padded with zeros (as the kernel pads one); extra bytes
    // are ignored. Returns the report decoded, or nullptr when its ID is unknown.
    const CompiledReport* decode(std::span<const std::uint8_t> data, std::span<std::int64_t> values) const;

    // The bytes of element i of a field wider than 64 bits (little-endian, the first byte
    // holding its lowest bits), for drivers that want them whole.
    static std::vector<std::uint8_t> wide_bytes(const Field& f, std::span<const std::uint8_t> data, std::uint32_t i);

private:
    // An element read as: load 8 bytes at `byte`, shift left by `left`, then right by
    // `right` (arithmetic when signed): its bits end up in the low bits, sign-extended.
    struct Fast {
        std::uint32_t byte = 0;
        std::uint8_t left = 0, right = 0;
        std::uint32_t out = 0;
    };
    struct Slow {
        std::uint32_t start_bit = 0, size = 0, out = 0;
        bool is_signed = false;
    };
    struct Compiled {
        CompiledReport info;
        std::vector<Fast> unsigned_fast, signed_fast;
        std::vector<Slow> slow;
        std::vector<std::uint32_t> zero_width;  // outputs of Report Size 0 elements: always 0
    };

    bool numbered_ = false;
    std::vector<Compiled> reports_;
    std::array<std::int16_t, 256> by_id_{};
    std::uint32_t max_values_ = 0;
};

}  // namespace vergence::devices::hid
