// HID 1.11 report descriptors (Device Class Definition for HID 1.11, section 6.2.2): the
// items, and the report layouts they describe. Parsing follows the Linux kernel's
// drivers/hid/hid-core.c (hid_open_report and the hid_parser_* functions it dispatches to),
// so that a descriptor the kernel binds parses here with the same layout: Logical Minimum is
// signed, Logical Maximum is sign-extended only when the minimum is negative, Unit Exponent
// may be a signed nibble, Report Size 0..256 bits (a field of size 0 occupies no bits and
// reads as 0), Report Count up to 12288, Report IDs 1..255, a report of at most 16383 bytes
// after its ID, four levels of Push, a usage range cut at 12288 usages with the kernel's
// unsigned arithmetic. Collections nest at most 64 deep (the kernel has no limit). What the kernel rejects is rejected
// with the byte offset and the reason; what it tolerates is tolerated with a warning. Where
// Vergence differs on purpose (long items, more than 256 fields in a report, the nesting
// limit), docs/DEVICES.md lists it with the kernel's rule.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "base/result.h"

namespace vergence::devices::hid {

enum class ItemType : std::uint8_t { main = 0, global = 1, local = 2, reserved = 3, long_item = 4 };

// One item as it appears in the descriptor.
struct Item {
    std::size_t offset = 0;  // byte offset of its prefix
    ItemType type = ItemType::main;
    std::uint8_t tag = 0;
    std::uint8_t size = 0;  // data bytes: 0, 1, 2, 4 (long items: 0..255)
    std::uint32_t data = 0;  // unsigned little-endian value (short items)
    std::int32_t sdata = 0;  // the same, sign-extended from its size
    std::vector<std::uint8_t> long_data;  // long items
};

enum class ReportType : std::uint8_t { input, output, feature };
std::string_view report_type_name(ReportType t);

// Main item data bits (HID 1.11, 6.2.2.5).
enum FieldFlags : std::uint32_t {
    kConstant = 1u << 0,
    kVariable = 1u << 1,
    kRelative = 1u << 2,
    kWrap = 1u << 3,
    kNonLinear = 1u << 4,
    kNoPreferred = 1u << 5,
    kNullState = 1u << 6,
    kVolatile = 1u << 7,
    kBufferedBytes = 1u << 8,
};

enum class CollectionType : std::uint8_t {
    physical = 0,
    application = 1,
    logical = 2,
    report = 3,
    named_array = 4,
    usage_switch = 5,
    usage_modifier = 6,  // 0x07..0x7F reserved, 0x80..0xFF vendor: kept as the raw byte below
};

struct Collection {
    std::uint8_t type = 0;  // the Collection item's data byte
    std::uint32_t usage = 0;  // page << 16 | id (0 when none was given)
    int parent = -1;  // index into HidDescriptor::collections
};

// One Input, Output or Feature item: `count` elements of `size` bits from `start_bit`.
struct Field {
    ReportType type = ReportType::input;
    std::uint8_t report_id = 0;
    std::uint32_t start_bit = 0;  // in the report as hidraw delivers it (the ID byte is bits 0..7)
    std::uint32_t size = 0;  // bits per element
    std::uint32_t count = 0;
    // Variable fields: one usage per element (the last repeats when fewer were given, HID
    // 1.11 6.2.2.8). Array fields: the usages the elements' indices select from.
    std::vector<std::uint32_t> usages;
    std::optional<std::uint32_t> usage_min, usage_max;  // when they were given as a range
    std::int64_t logical_min = 0, logical_max = 0;
    std::int64_t physical_min = 0, physical_max = 0;
    std::uint32_t unit = 0;
    std::int32_t unit_exponent = 0;
    std::uint32_t flags = 0;  // FieldFlags
    int collection = -1;  // the innermost collection around it (Descriptor::collections), -1 if none

    bool constant() const { return flags & kConstant; }
    bool variable() const { return flags & kVariable; }
    bool is_signed() const { return logical_min < 0; }
};

struct Report {
    ReportType type = ReportType::input;
    std::uint8_t id = 0;  // 0 when the descriptor has no report IDs
    std::uint32_t size_bits = 0;  // including the ID byte when there is one
    std::vector<Field> fields;
};

struct Descriptor {
    std::vector<Item> items;
    std::vector<Collection> collections;
    std::vector<Report> reports;  // in order of first appearance
    bool numbered = false;  // the descriptor uses report IDs
    // What the parser tolerated, as the kernel does with a warning: unknown main and local
    // tags, reserved item types, long items, Report Size 0, a usage range cut at 12288 usages.
    std::vector<std::string> warnings;
    // The usage of the first top-level application collection (page << 16 | id), or 0.
    std::uint32_t application() const;
    const Report* find(ReportType type, std::uint8_t id) const;
};

// Splits a descriptor into items; an error names the offset of a truncated item.
Result<std::vector<Item>> parse_items(std::span<const std::uint8_t> bytes);
// The items and the layout. An empty descriptor is an error, as in hid_open_report.
Result<Descriptor> parse_report_descriptor(std::span<const std::uint8_t> bytes);

inline constexpr std::uint32_t kMaxReportBytes = 16383;  // HID_MAX_BUFFER_SIZE - 1 (report ID)
inline constexpr std::uint32_t kMaxUsages = 12288;  // HID_MAX_USAGES
inline constexpr std::uint32_t kMaxFieldBits = 256;
// Collections open at once. The kernel grows its stack without a limit; a bound keeps each
// field's collection path (hid-decode --json lists it) and so the output linear in the input.
inline constexpr std::size_t kMaxCollectionDepth = 64;

}  // namespace vergence::devices::hid
