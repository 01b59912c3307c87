#include "devices/hid/descriptor_text.h"

#include <algorithm>
#include <array>
#include <cstdio>
#include <vector>

#include "devices/hid/report_fields.h"
#include "devices/hid/usages.h"

namespace vergence::devices::hid {
namespace {

constexpr int kMaxIndentLevels = 16;  // collections deeper than this are not indented further

std::string format(const char* f, auto... args) {
    char buf[256];
    std::snprintf(buf, sizeof buf, f, args...);
    return buf;
}

std::string pad(std::string s, std::size_t width) {
    if (s.size() < width) s.append(width - s.size(), ' ');
    return s;
}

// The bytes an item was written as (its prefix, then the data little-endian).
std::vector<std::uint8_t> item_bytes(const Item& it) {
    if (it.type == ItemType::long_item) {
        std::vector<std::uint8_t> b = {0xFE, it.size, it.tag};
        b.insert(b.end(), it.long_data.begin(), it.long_data.end());
        return b;
    }
    static constexpr std::array<std::uint8_t, 5> kSizeCode = {0, 1, 2, 0, 3};
    std::vector<std::uint8_t> b = {
        static_cast<std::uint8_t>(it.tag << 4 | static_cast<unsigned>(it.type) << 2 | kSizeCode[it.size])};
    for (std::uint8_t k = 0; k < it.size; ++k) b.push_back(static_cast<std::uint8_t>(it.data >> (8 * k)));
    return b;
}

std::string collection_type_text(std::uint32_t t) {
    static constexpr const char* kNames[] = {"Physical",    "Application",  "Logical",       "Report",
                                             "Named Array", "Usage Switch", "Usage Modifier"};
    if (t < 7) return kNames[t];
    if (t >= 0x80) return format("Vendor 0x%02x", t);
    return format("Reserved 0x%02x", t);
}

// The global state the dump needs to name usages and read ranges as the parser does.
struct DumpState {
    std::uint32_t page = 0;
    std::int64_t logical_min = 0, physical_min = 0;
};

std::string describe_item(const Item& it, DumpState& st, std::vector<DumpState>& stack, int& depth) {
    const std::uint32_t u = it.data;
    const std::int32_t s = it.sdata;
    auto local_usage = [&] { return usage_name(it.size == 4 ? u : (st.page << 16 | (u & 0xFFFF))); };
    switch (it.type) {
        case ItemType::main:
            switch (it.tag) {
                case 8: return "Input (" + flags_text(u, ReportType::input) + ")";
                case 9: return "Output (" + flags_text(u, ReportType::output) + ")";
                case 11: return "Feature (" + flags_text(u, ReportType::feature) + ")";
                case 10: ++depth; return "Collection (" + collection_type_text(u & 0xFF) + ")";
                case 12: return "End Collection";
                default: return format("Main item, unknown tag %u (0x%x)", it.tag, u);
            }
        case ItemType::global:
            switch (it.tag) {
                case 0: st.page = u & 0xFFFF; return "Usage Page (" + page_name(static_cast<std::uint16_t>(u)) + ")";
                case 1: st.logical_min = s; return format("Logical Minimum (%d)", s);
                case 2:
                    return st.logical_min < 0 ? format("Logical Maximum (%d)", s) : format("Logical Maximum (%u)", u);
                case 3: st.physical_min = s; return format("Physical Minimum (%d)", s);
                case 4:
                    return st.physical_min < 0 ? format("Physical Maximum (%d)", s)
                                               : format("Physical Maximum (%u)", u);
                case 5: {
                    const int e = (s & ~0xF) == 0 ? ((s & 0x8) ? s - 16 : s) : s;
                    return format("Unit Exponent (%d)", e);
                }
                case 6: return "Unit (" + unit_text(u) + ")";
                case 7: return format("Report Size (%u)", u);
                case 8: return format("Report ID (%u)", u);
                case 9: return format("Report Count (%u)", u);
                case 10: stack.push_back(st); return "Push";
                case 11:
                    if (!stack.empty()) {
                        st = stack.back();
                        stack.pop_back();
                    }
                    return "Pop";
                default: return format("Global item, unknown tag %u (0x%x)", it.tag, u);
            }
        case ItemType::local:
            switch (it.tag) {
                case 0: return "Usage (" + local_usage() + ")";
                case 1: return "Usage Minimum (" + local_usage() + ")";
                case 2: return "Usage Maximum (" + local_usage() + ")";
                case 3: return format("Designator Index (%u)", u);
                case 4: return format("Designator Minimum (%u)", u);
                case 5: return format("Designator Maximum (%u)", u);
                case 7: return format("String Index (%u)", u);
                case 8: return format("String Minimum (%u)", u);
                case 9: return format("String Maximum (%u)", u);
                case 10: return u ? "Delimiter (Open)" : "Delimiter (Close)";
                default: return format("Local item, unknown tag %u (0x%x)", it.tag, u);
            }
        case ItemType::reserved: return format("Reserved item, tag %u (0x%x)", it.tag, u);
        case ItemType::long_item: return format("Long Item (tag 0x%02x, %u data bytes)", it.tag, it.size);
    }
    return "?";
}

std::string usages_text(const Field& f) {
    if (f.usages.empty()) return f.constant() ? "padding" : "no usage";
    if (f.usage_min && f.usage_max && f.usages.size() > 2)
        return usage_name(*f.usage_min) + " .. " + usage_name(*f.usage_max);
    // Runs of one repeated usage (the last one repeating, HID 1.11 6.2.2.8) print once.
    std::string out;
    for (std::size_t i = 0; i < f.usages.size(); ++i) {
        std::size_t j = i;
        while (j + 1 < f.usages.size() && f.usages[j + 1] == f.usages[i]) ++j;
        if (!out.empty()) out += ", ";
        out += usage_name(f.usages[i]);
        if (j > i) out += format(" x%zu", j - i + 1);
        i = j;
    }
    return out;
}

}  // namespace

std::string flags_text(std::uint32_t flags, ReportType type) {
    std::string s = flags & kConstant ? "Cnst" : "Data";
    s += flags & kVariable ? ",Var" : ",Arr";
    s += flags & kRelative ? ",Rel" : ",Abs";
    if (flags & kWrap) s += ",Wrap";
    if (flags & kNonLinear) s += ",NonLin";
    if (flags & kNoPreferred) s += ",NoPref";
    if (flags & kNullState) s += ",Null";
    if ((flags & kVolatile) && type != ReportType::input) s += ",Vol";
    if (flags & kBufferedBytes) s += ",Buff";
    return s;
}

std::string unit_text(std::uint32_t unit) {
    if (unit == 0) return "None";
    static constexpr const char* kSystems[] = {"None", "SI Linear", "SI Rotation", "English Linear",
                                               "English Rotation"};
    const unsigned system = unit & 0xF;
    if (system > 4) return format("0x%x, vendor or reserved system", unit);
    // Base units by system for length, mass, time, temperature, current, luminous intensity.
    static constexpr const char* kBase[6][4] = {{"cm", "rad", "in", "deg"}, {"g", "g", "slug", "slug"},
                                                {"s", "s", "s", "s"},       {"K", "K", "F", "F"},
                                                {"A", "A", "A", "A"},       {"cd", "cd", "cd", "cd"}};
    std::string out = std::string(kSystems[system]) + ":";
    bool any = false;
    for (int k = 0; k < 6; ++k) {
        int e = static_cast<int>((unit >> (4 * (k + 1))) & 0xF);
        if (e == 0) continue;
        if (e >= 8) e -= 16;
        out += std::string(" ") + (system ? kBase[k][system - 1] : "?");
        if (e != 1) out += format("^%d", e);
        any = true;
    }
    if (!any) out += " (no dimension)";
    return out;
}

std::string dump_items(const Descriptor& d) {
    std::string out;
    DumpState st;
    std::vector<DumpState> stack;
    int depth = 0;
    for (const Item& it : d.items) {
        std::string bytes = "# ";
        for (std::uint8_t b : item_bytes(it)) bytes += format("0x%02x, ", b);
        if (it.type == ItemType::main && it.tag == 12 && depth > 0) --depth;
        const int level = depth;
        std::string what = describe_item(it, st, stack, depth);
        // Past kMaxIndentLevels the level is written out instead: indenting every item by
        // its full depth makes the dump grow with the square of the nesting.
        if (level > kMaxIndentLevels) what = "[level " + std::to_string(level) + "] " + what;
        const auto indent = static_cast<std::size_t>(std::min(level, kMaxIndentLevels));
        // A description as wide as its column or wider still keeps a space before the offset.
        std::string described = pad(std::string(2 * indent, ' ') + what, 44);
        if (described.back() != ' ') described += ' ';
        out += pad(bytes, 34) + "// " + described + std::to_string(it.offset) + "\n";
    }
    return out;
}

std::string dump_layout(const Descriptor& d) {
    std::string out;
    for (ReportType type : {ReportType::input, ReportType::output, ReportType::feature}) {
        for (const Report& r : d.reports) {
            if (r.type != type) continue;
            out += format("# %s report %u: %u bits (%u bytes)%s\n", std::string(report_type_name(type)).c_str(),
                          unsigned{r.id}, r.size_bits, (r.size_bits + 7) / 8, r.id ? ", the ID in bits 0-7" : "");
            for (const Field& f : r.fields) {
                const std::uint32_t bits = f.size * f.count;
                // A field of Report Size 0 (or Report Count 0) occupies no bits: it is at a bit.
                std::string line = bits ? format("#   bits %4u-%-4u", f.start_bit, f.start_bit + bits - 1)
                                        : format("#   none at %-6u", f.start_bit);
                line += format(" %3ux%-3u %-16s ", f.size, f.count, flags_text(f.flags, type).c_str());
                line += usages_text(f);
                if (!f.usages.empty())
                    line += format("  logical %lld..%lld", static_cast<long long>(f.logical_min),
                                   static_cast<long long>(f.logical_max));
                if (f.physical_min || f.physical_max)
                    line += format("  physical %lld..%lld", static_cast<long long>(f.physical_min),
                                   static_cast<long long>(f.physical_max));
                if (f.unit) line += "  unit " + unit_text(f.unit);
                if (f.unit_exponent) line += format("  exponent %d", f.unit_exponent);
                out += line + "\n";
            }
        }
    }
    for (const std::string& w : d.warnings) out += "# warning: " + w + "\n";
    return out;
}

std::string describe_report(const ReportDecoder& decoder, std::span<const std::uint8_t> data) {
    std::vector<std::int64_t> values(decoder.max_values());
    const ReportDecoder::CompiledReport* r = decoder.decode(data, values);
    if (!r) return data.empty() ? "empty report" : format("ReportID: %u / not in the descriptor", unsigned{data[0]});
    std::string out = format("ReportID: %u /", unsigned{r->report->id});
    bool first = true;
    for (const ReportDecoder::FieldSlot& slot : r->fields) {
        const Field& f = *slot.field;
        if (f.constant() || f.usages.empty()) continue;
        std::string part;
        if (f.variable()) {
            for (std::uint32_t i = 0; i < f.count; ++i) {
                if (i > 0 && f.usages[i] == f.usages[i - 1]) {
                    part += format(", %lld", static_cast<long long>(values[slot.first + i]));
                    continue;
                }
                if (!part.empty()) part += " | ";
                part += usage_name(f.usages[i]) + format(": %lld", static_cast<long long>(values[slot.first + i]));
            }
        } else {
            part = usage_name(f.usages.front()) + " .. : [";
            bool any = false;
            for (std::uint32_t i = 0; i < f.count; ++i) {
                if (const std::uint32_t u = array_usage(f, values[slot.first + i])) {
                    part += (any ? ", " : "") + usage_name(u);
                    any = true;
                }
            }
            part += "]";
        }
        out += (first ? " " : " | ") + part;
        first = false;
    }
    return out;
}

}  // namespace vergence::devices::hid
