#include "devices/hid/report_descriptor.h"

#include <algorithm>
#include <array>
#include <limits>

namespace vergence::devices::hid {
namespace {

// Item tags (HID 1.11, 6.2.2.4 - 6.2.2.8).
enum MainTag : std::uint8_t { kInput = 8, kOutput = 9, kCollection = 10, kFeature = 11, kEndCollection = 12 };
enum GlobalTag : std::uint8_t {
    kUsagePage = 0,
    kLogicalMin = 1,
    kLogicalMax = 2,
    kPhysicalMin = 3,
    kPhysicalMax = 4,
    kUnitExponent = 5,
    kUnit = 6,
    kReportSize = 7,
    kReportId = 8,
    kReportCount = 9,
    kPush = 10,
    kPop = 11,
};
enum LocalTag : std::uint8_t { kUsage = 0, kUsageMin = 1, kUsageMax = 2, kDelimiter = 10 };

constexpr std::size_t kGlobalStackSize = 4;  // HID_GLOBAL_STACK_SIZE

std::string at(std::size_t offset) { return " at byte " + std::to_string(offset); }

struct Globals {
    std::uint32_t usage_page = 0;
    std::int64_t logical_min = 0, logical_max = 0, physical_min = 0, physical_max = 0;
    std::int32_t unit_exponent = 0;
    std::uint32_t unit = 0, report_size = 0, report_count = 0;
    std::uint8_t report_id = 0;
};

struct Locals {
    std::vector<std::uint32_t> usages;
    std::vector<std::uint8_t> usage_sizes;  // item size each usage came from
    std::optional<std::uint32_t> usage_min;
    std::optional<std::size_t> range_first, range_last;  // the last complete range, indices into usages
    int delimiter_depth = 0, delimiter_branch = 0;
};

// The kernel's complete_usage / hid_concatenate_last_usage_page: usages of 16 bits or less
// take the usage page current when they were declared, and again, at the main item, the
// page declared last (HID 1.11, 6.2.2.8).
std::uint32_t complete(std::uint32_t usage, std::uint32_t page) { return (usage & 0xFFFF) | (page & 0xFFFF) << 16; }

void concatenate_last_page(Locals& l, std::uint32_t page) {
    for (std::size_t i = l.usages.size(); i-- > 0;) {
        if (l.usage_sizes[i] > 2) continue;
        if ((l.usages[i] >> 16) == (page & 0xFFFF)) break;
        l.usages[i] = complete(l.usages[i], page);
    }
}

class Parser {
public:
    Result<Descriptor> run(std::span<const std::uint8_t> bytes) {
        if (bytes.empty()) return Error{"the descriptor is empty (0 bytes); a device has at least one item"};
        auto items = parse_items(bytes);
        if (!items) return items.error();
        d_.items = std::move(*items);
        for (const Item& it : d_.items) {
            Status s;
            switch (it.type) {
                case ItemType::main: s = main_item(it); break;
                case ItemType::global: s = global_item(it); break;
                case ItemType::local: s = local_item(it); break;
                case ItemType::reserved:  // the kernel skips reserved items
                    d_.warnings.push_back("reserved item type" + at(it.offset) + " skipped");
                    break;
                case ItemType::long_item:  // no long item tags are defined (HID 1.11, 6.2.2.3)
                    d_.warnings.push_back("long item" + at(it.offset) + " skipped");
                    break;
            }
            if (!s) return s.error();
        }
        if (!open_.empty())
            return Error{"unbalanced collections: " + std::to_string(open_.size()) +
                         " still open at the end of the descriptor (byte " + std::to_string(bytes.size()) + ")"};
        if (l_.delimiter_depth)
            return Error{"unbalanced delimiter at the end of the descriptor (byte " + std::to_string(bytes.size()) +
                         ")"};
        return std::move(d_);
    }

private:
    Status global_item(const Item& it) {
        switch (it.tag) {
            case kUsagePage: g_.usage_page = it.data; break;
            case kLogicalMin: g_.logical_min = it.sdata; break;
            case kLogicalMax:
                g_.logical_max = g_.logical_min < 0 ? std::int64_t{it.sdata} : std::int64_t{it.data};
                break;
            case kPhysicalMin: g_.physical_min = it.sdata; break;
            case kPhysicalMax:
                g_.physical_max = g_.physical_min < 0 ? std::int64_t{it.sdata} : std::int64_t{it.data};
                break;
            case kUnitExponent:
                // Often a two's complement nibble (a common reading of HID 1.11, 6.2.2.7).
                g_.unit_exponent = (it.sdata & ~0xF) == 0 ? ((it.sdata & 0x8) ? it.sdata - 16 : it.sdata) : it.sdata;
                break;
            case kUnit: g_.unit = it.data; break;
            case kReportSize:
                if (it.data > kMaxFieldBits)
                    return Error{"Report Size " + std::to_string(it.data) + at(it.offset) + " is above " +
                                 std::to_string(kMaxFieldBits) + " bits"};
                g_.report_size = it.data;
                break;
            case kReportId:
                if (it.data == 0 || it.data > 255)
                    return Error{"Report ID " + std::to_string(it.data) + at(it.offset) + " is outside 1..255"};
                g_.report_id = static_cast<std::uint8_t>(it.data);
                d_.numbered = true;
                break;
            case kReportCount:
                if (it.data > kMaxUsages)
                    return Error{"Report Count " + std::to_string(it.data) + at(it.offset) + " is above " +
                                 std::to_string(kMaxUsages)};
                g_.report_count = it.data;
                break;
            case kPush:
                if (stack_.size() == kGlobalStackSize)
                    return Error{"Push" + at(it.offset) + ": more than " + std::to_string(kGlobalStackSize) +
                                 " pushes are nested"};
                stack_.push_back(g_);
                break;
            case kPop:
                if (stack_.empty()) return Error{"Pop" + at(it.offset) + " without a Push"};
                g_ = stack_.back();
                stack_.pop_back();
                break;
            default: return Error{"unknown global item tag " + std::to_string(it.tag) + at(it.offset)};
        }
        return {};
    }

    Status add_usage(std::uint32_t usage, std::uint8_t size, std::size_t offset) {
        if (l_.usages.size() >= kMaxUsages)
            return Error{"more than " + std::to_string(kMaxUsages) + " usages" + at(offset)};
        l_.usages.push_back(size <= 2 ? complete(usage, g_.usage_page) : usage);
        l_.usage_sizes.push_back(size);
        return {};
    }

    // hid_parser_local's Usage Maximum in its unsigned 32-bit arithmetic: a range that would
    // pass 12288 usages is cut to fill the table ("ignoring exceeding usage max"), so a
    // maximum below the minimum, whose count wraps to a huge number, adds usages from the
    // minimum up; a cut that comes to 0 fails; a maximum of 0xFFFFFFFF never ends the
    // kernel's loop, which fails once the table is full; a range that ends below its
    // minimum adds nothing.
    Status usage_range(std::uint32_t lo, const Item& it) {
        const std::string range = std::to_string(lo) + ".." + std::to_string(it.data) + at(it.offset);
        const auto index = static_cast<std::uint32_t>(l_.usages.size());
        std::uint32_t hi = it.data;
        if (static_cast<std::uint32_t>(hi - lo + index) >= kMaxUsages) {
            hi = kMaxUsages - index + lo - 1;
            if (hi == 0)
                return Error{"usage range " + range + ": no usage left of the " + std::to_string(kMaxUsages) +
                             " allowed (the kernel refuses it too)"};
            const std::string why =
                it.data < lo ? ": its maximum is below its minimum, so the kernel's unsigned count wraps" : "";
            d_.warnings.push_back(
                "usage range " + range +
                (hi < lo ? " adds no usage" : " read as " + std::to_string(lo) + ".." + std::to_string(hi)) + why +
                ": more than " + std::to_string(kMaxUsages) + " usages, the rest ignored as the kernel does");
        }
        if (hi < lo) return {};
        const std::uint64_t n = hi == std::numeric_limits<std::uint32_t>::max()
                                    ? std::numeric_limits<std::uint64_t>::max()
                                    : std::uint64_t{hi} - lo + 1;
        if (n > kMaxUsages - index)
            return Error{"usage range " + range + ": more than " + std::to_string(kMaxUsages) +
                         " usages (the kernel refuses it too)"};
        const std::size_t first = l_.usages.size();
        for (std::uint32_t u = lo;; ++u) {
            if (auto s = add_usage(u, it.size, it.offset); !s) return s;
            if (u == hi) break;
        }
        l_.range_first = first;
        l_.range_last = l_.usages.size() - 1;
        return {};
    }

    Status local_item(const Item& it) {
        switch (it.tag) {
            case kDelimiter:
                if (it.data) {
                    if (l_.delimiter_depth) return Error{"nested Delimiter" + at(it.offset)};
                    ++l_.delimiter_depth;
                    ++l_.delimiter_branch;
                } else {
                    if (l_.delimiter_depth < 1) return Error{"Delimiter close" + at(it.offset) + " without an open"};
                    --l_.delimiter_depth;
                }
                return {};
            case kUsage:
                if (l_.delimiter_branch > 1) return {};  // alternative usages are ignored, as the kernel does
                return add_usage(it.data, it.size, it.offset);
            case kUsageMin:
                if (l_.delimiter_branch > 1) return {};
                l_.usage_min = it.data;
                return {};
            case kUsageMax: {
                if (l_.delimiter_branch > 1) return {};
                return usage_range(l_.usage_min.value_or(0), it);
            }
            case 3:
            case 4:
            case 5:
            case 7:
            case 8:
            case 9: return {};  // designators and strings: no bearing on the layout
            default:
                d_.warnings.push_back("unknown local item tag " + std::to_string(it.tag) + at(it.offset) + " ignored");
                return {};
        }
    }

    Status main_item(const Item& it) {
        concatenate_last_page(l_, g_.usage_page);
        Status s;
        switch (it.tag) {
            case kCollection: {
                if (open_.size() >= kMaxCollectionDepth) {
                    s = Error{"Collection" + at(it.offset) + " nests deeper than " +
                              std::to_string(kMaxCollectionDepth) +
                              " levels; Vergence reads at most that many (no device nests more than a few)"};
                    break;
                }
                Collection c;
                c.type = static_cast<std::uint8_t>(it.data & 0xFF);
                c.usage = l_.usages.empty() ? 0 : l_.usages.front();
                c.parent = open_.empty() ? -1 : open_.back();
                d_.collections.push_back(c);
                open_.push_back(static_cast<int>(d_.collections.size() - 1));
                break;
            }
            case kEndCollection:
                if (open_.empty()) {
                    s = Error{"End Collection" + at(it.offset) + " without an open Collection"};
                    break;
                }
                open_.pop_back();
                break;
            case kInput: s = add_field(it, ReportType::input); break;
            case kOutput: s = add_field(it, ReportType::output); break;
            case kFeature: s = add_field(it, ReportType::feature); break;
            default:  // the kernel warns and goes on
                d_.warnings.push_back("unknown main item tag " + std::to_string(it.tag) + at(it.offset) + " ignored");
                break;
        }
        l_ = Locals{};
        return s;
    }

    Report& report(ReportType type, std::uint8_t id) {
        for (Report& r : d_.reports)
            if (r.type == type && r.id == id) return r;
        d_.reports.push_back(Report{type, id, id ? 8u : 0u, {}});
        return d_.reports.back();
    }

    Status add_field(const Item& it, ReportType type) {
        const Globals& g = g_;
        const bool bad_range =
            g.logical_min < 0 ? g.logical_max < g.logical_min
                              : static_cast<std::uint32_t>(g.logical_max) < static_cast<std::uint32_t>(g.logical_min);
        if (bad_range)
            return Error{"Logical Maximum " + std::to_string(g.logical_max) + " is below Logical Minimum " +
                         std::to_string(g.logical_min) + " for the field" + at(it.offset)};
        if (g.report_size == 0 && g.report_count > 0)  // hid-core.c accepts it; real pads and mice declare one
            d_.warnings.push_back("Report Size 0 for the " + std::string(report_type_name(type)) + " field of " +
                                  std::to_string(g.report_count) + (g.report_count == 1 ? " element" : " elements") +
                                  at(it.offset) + ": they occupy no bits and read as 0");
        Report& r = report(type, g.report_id);
        const std::uint32_t bits = g.report_size * g.report_count;
        const std::uint32_t id_bits = r.id ? 8u : 0u;
        if (r.size_bits - id_bits + bits > kMaxReportBytes * 8)
            return Error{std::string(report_type_name(type)) + " report " + std::to_string(r.id) + " grows past " +
                         std::to_string(kMaxReportBytes) + " bytes with the field" + at(it.offset)};
        Field f;
        f.type = type;
        f.report_id = r.id;
        f.start_bit = r.size_bits;
        f.size = g.report_size;
        f.count = g.report_count;
        f.flags = it.data;
        f.logical_min = g.logical_min;
        f.logical_max = g.logical_max;
        f.physical_min = g.physical_min;
        f.physical_max = g.physical_max;
        f.unit = g.unit;
        f.unit_exponent = g.unit_exponent;
        f.collection = open_.empty() ? -1 : open_.back();
        if (l_.range_first) {
            f.usage_min = l_.usages[*l_.range_first];
            f.usage_max = l_.usages[*l_.range_last];
        }
        if (f.variable() && !l_.usages.empty()) {
            // One usage per element; the last one repeats for the rest.
            for (std::uint32_t i = 0; i < f.count; ++i)
                f.usages.push_back(l_.usages[std::min<std::size_t>(i, l_.usages.size() - 1)]);
        } else {
            f.usages = l_.usages;
        }
        r.size_bits += bits;
        r.fields.push_back(std::move(f));
        return {};
    }

    Descriptor d_;
    Globals g_;
    Locals l_;
    std::vector<Globals> stack_;
    std::vector<int> open_;
};

}  // namespace

std::string_view report_type_name(ReportType t) {
    switch (t) {
        case ReportType::input: return "input";
        case ReportType::output: return "output";
        case ReportType::feature: return "feature";
    }
    return "?";
}

std::uint32_t Descriptor::application() const {
    for (const Collection& c : collections)
        if (c.parent < 0 && c.type == static_cast<std::uint8_t>(CollectionType::application)) return c.usage;
    return 0;
}

const Report* Descriptor::find(ReportType type, std::uint8_t id) const {
    for (const Report& r : reports)
        if (r.type == type && r.id == id) return &r;
    return nullptr;
}

Result<std::vector<Item>> parse_items(std::span<const std::uint8_t> bytes) {
    std::vector<Item> items;
    std::size_t i = 0;
    while (i < bytes.size()) {
        Item it;
        it.offset = i;
        const std::uint8_t prefix = bytes[i];
        if (prefix == 0xFE) {  // long item: 0xFE, data size, tag, data
            if (i + 3 > bytes.size())
                return Error{"truncated long item" + at(i) + ": its size and tag bytes are missing"};
            it.type = ItemType::long_item;
            it.size = bytes[i + 1];
            it.tag = bytes[i + 2];
            if (i + 3 + it.size > bytes.size())
                return Error{"truncated long item" + at(i) + ": " + std::to_string(it.size) +
                             " data bytes announced, " + std::to_string(bytes.size() - i - 3) + " left"};
            it.long_data.assign(bytes.begin() + static_cast<long>(i + 3),
                                bytes.begin() + static_cast<long>(i + 3 + it.size));
            i += 3 + it.size;
            items.push_back(std::move(it));
            continue;
        }
        static constexpr std::array<std::uint8_t, 4> kSizes = {0, 1, 2, 4};
        it.size = kSizes[prefix & 3];
        it.type = static_cast<ItemType>((prefix >> 2) & 3);
        it.tag = prefix >> 4;
        if (i + 1 + it.size > bytes.size())
            return Error{"truncated item" + at(i) + ": " + std::to_string(it.size) + " data bytes announced, " +
                         std::to_string(bytes.size() - i - 1) + " left"};
        for (std::uint8_t k = 0; k < it.size; ++k) it.data |= std::uint32_t{bytes[i + 1 + k]} << (8 * k);
        switch (it.size) {
            case 1: it.sdata = static_cast<std::int8_t>(it.data); break;
            case 2: it.sdata = static_cast<std::int16_t>(it.data); break;
            case 4: it.sdata = static_cast<std::int32_t>(it.data); break;
            default: it.sdata = 0;
        }
        i += 1 + it.size;
        items.push_back(std::move(it));
    }
    return items;
}

Result<Descriptor> parse_report_descriptor(std::span<const std::uint8_t> bytes) { return Parser().run(bytes); }

}  // namespace vergence::devices::hid
