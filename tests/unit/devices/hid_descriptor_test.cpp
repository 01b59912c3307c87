// Report descriptor parsing against layouts worked out by hand from HID 1.11 and the kernel's
// hid-core.c rules, and against the DualShock 4 and DualSense descriptors' known report sizes.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include "devices/hid/descriptor_text.h"
#include "devices/hid/report_descriptor.h"
#include "devices/hid/report_fields.h"
#include "sims/devices/simulated_controller.h"
#include "tests/support/process.h"

namespace vergence::devices::hid {
namespace {

std::vector<std::uint8_t> file(const std::string& name) {
    std::ifstream in(test::source_dir() + "/tests/data/hid/" + name, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
}

Descriptor parse_ok(const std::vector<std::uint8_t>& b) {
    auto d = parse_report_descriptor(b);
    EXPECT_TRUE(d) << (d ? "" : d.error().message);
    return d ? std::move(*d) : Descriptor{};
}

std::string parse_error(const std::vector<std::uint8_t>& b) {
    auto d = parse_report_descriptor(b);
    return d ? std::string("(parsed)") : d.error().message;
}

TEST(ReportDescriptor, TheSimulatedGamepad) {
    const Descriptor d = parse_ok(sims::controller_descriptor());
    EXPECT_FALSE(d.numbered);
    EXPECT_EQ(d.application(), 0x00010005u);  // Generic Desktop / Gamepad
    ASSERT_EQ(d.reports.size(), 1u);
    const Report& r = d.reports[0];
    EXPECT_EQ(r.size_bits, 4 * 16 + 4 + 4 + 16u);  // 88 bits, 11 bytes
    ASSERT_EQ(r.fields.size(), 4u);
    const Field& axes = r.fields[0];
    EXPECT_EQ(axes.start_bit, 0u);
    EXPECT_EQ(axes.size, 16u);
    EXPECT_EQ(axes.count, 4u);
    EXPECT_EQ(axes.logical_min, -32767);
    EXPECT_EQ(axes.logical_max, 32767);
    EXPECT_EQ(axes.usages, (std::vector<std::uint32_t>{0x10030, 0x10031, 0x10032, 0x10035}));
    const Field& hat = r.fields[1];
    EXPECT_EQ(hat.start_bit, 64u);
    EXPECT_EQ(hat.physical_max, 315);
    EXPECT_EQ(hat.unit, 0x14u);
    EXPECT_TRUE(hat.flags & kNullState);
    EXPECT_TRUE(r.fields[2].constant());
    const Field& buttons = r.fields[3];
    EXPECT_EQ(buttons.start_bit, 72u);
    EXPECT_EQ(buttons.usage_min, 0x90001u);
    EXPECT_EQ(buttons.usage_max, 0x90010u);
    EXPECT_EQ(buttons.usages.size(), 16u);
    ASSERT_EQ(d.collections.size(), 1u);
    EXPECT_EQ(buttons.collection, 0);
    EXPECT_EQ(d.collections[0].usage, 0x00010005u);
    EXPECT_EQ(d.collections[0].parent, -1);
}

TEST(ReportDescriptor, SonyControllersKnownReportSizes) {
    // DualShock 4 USB: input report 0x01 is 64 bytes, feature 0x02 (calibration) 37 bytes
    // (drivers/hid/hid-playstation.c: DS4_INPUT_REPORT_USB_SIZE 64, DS4_FEATURE_REPORT_
    // CALIBRATION_SIZE 37); over Bluetooth input 0x11 is 78 bytes (DS4_INPUT_REPORT_BT_SIZE).
    const Descriptor usb = parse_ok(file("PS4ControllerUSB.rdesc.bin"));
    ASSERT_NE(usb.find(ReportType::input, 0x01), nullptr);
    EXPECT_EQ(usb.find(ReportType::input, 0x01)->size_bits, 64 * 8u);
    EXPECT_EQ(usb.find(ReportType::feature, 0x02)->size_bits, 37 * 8u);
    EXPECT_TRUE(usb.numbered);
    EXPECT_EQ(usb.application(), 0x00010005u);
    const Descriptor bt = parse_ok(file("PS4ControllerBluetooth.rdesc.bin"));
    EXPECT_EQ(bt.find(ReportType::input, 0x11)->size_bits, 78 * 8u);
    // DualSense USB: input 0x01 is 64 bytes (DS_INPUT_REPORT_USB_SIZE).
    const Descriptor ds = parse_ok(file("PS5ControllerUSB.rdesc.bin"));
    EXPECT_EQ(ds.find(ReportType::input, 0x01)->size_bits, 64 * 8u);
    // In the DS4's report 1 the ID byte is bits 0..7, so the first field (X) starts at 8.
    EXPECT_EQ(usb.find(ReportType::input, 0x01)->fields[0].start_bit, 8u);
    EXPECT_EQ(usb.find(ReportType::input, 0x01)->fields[0].usages.front(), 0x10030u);
}

TEST(ReportDescriptor, KernelRangeRules) {
    // 15 00 25 ff: minimum 0, so the maximum's ff reads unsigned: 255.
    // 15 81 25 7f: minimum -127, maximum 127 (signed). 15 ff 25 ff: -1..-1.
    const std::vector<std::uint8_t> b = {
        0x05, 0x01, 0x09, 0x04, 0xa1, 0x01, 0x09, 0x30, 0x15, 0x00, 0x25, 0xff, 0x75, 0x08, 0x95, 0x01, 0x81, 0x02,
        0x09, 0x31, 0x15, 0x81, 0x25, 0x7f, 0x81, 0x02, 0x09, 0x32, 0x15, 0xff, 0x25, 0xff, 0x81, 0x02,
        // Unit Exponent 0x0e: the nibble -2; 0x55 0xfd: the byte -3.
        0x09, 0x33, 0x15, 0x00, 0x26, 0xff, 0x00, 0x55, 0x0e, 0x81, 0x02, 0x09, 0x34, 0x55, 0xfd, 0x81, 0x02, 0xc0};
    const Descriptor d = parse_ok(b);
    const auto& f = d.reports[0].fields;
    ASSERT_EQ(f.size(), 5u);
    EXPECT_EQ(f[0].logical_max, 255);
    EXPECT_EQ(f[1].logical_min, -127);
    EXPECT_EQ(f[1].logical_max, 127);
    EXPECT_EQ(f[2].logical_min, -1);
    EXPECT_EQ(f[2].logical_max, -1);
    EXPECT_EQ(f[3].unit_exponent, -2);
    EXPECT_EQ(f[4].unit_exponent, -3);
}

TEST(ReportDescriptor, PushPopExtendedUsagesAndRepeatingLastUsage) {
    const std::vector<std::uint8_t> b = {
        0x05, 0x01, 0x09, 0x05, 0xa1, 0x01, 0x75, 0x04, 0x15, 0x00, 0x25, 0x0f,
        0xa4,  // Push (size 4, 0..15)
        0x75, 0x0c, 0x26, 0xff, 0x0f,  //   size 12, 0..4095
        0x95, 0x03, 0x0b, 0x30, 0x00, 0x01, 0x00,  //   Usage (0x0001:0030), 32-bit: extended
        0x09, 0x31,  //   Usage (Y) with the current page
        0x81, 0x02,  //   3 elements, 2 usages: the last repeats
        0xb4,  // Pop: back to 4 bits, 0..15
        0x95, 0x01, 0x09, 0x32, 0x81, 0x02, 0xc0};
    const Descriptor d = parse_ok(b);
    const auto& f = d.reports[0].fields;
    ASSERT_EQ(f.size(), 2u);
    EXPECT_EQ(f[0].size, 12u);
    EXPECT_EQ(f[0].logical_max, 4095);
    EXPECT_EQ(f[0].usages, (std::vector<std::uint32_t>{0x10030, 0x10031, 0x10031}));
    EXPECT_EQ(f[1].size, 4u);
    EXPECT_EQ(f[1].logical_max, 15);
    EXPECT_EQ(f[1].start_bit, 36u);  // three 12-bit elements before it
}

TEST(ReportDescriptor, UsagePageDeclaredLastAppliesAtTheMainItem) {
    // Usage 0x01 declared under Generic Desktop, then Usage Page (Button) before the Input:
    // HID 1.11 6.2.2.8 (and the kernel) concatenate the page declared last: 0x00090001.
    const std::vector<std::uint8_t> b = {0x05, 0x01, 0x09, 0x05, 0xa1, 0x01, 0x09, 0x01, 0x05, 0x09,
                                         0x75, 0x01, 0x95, 0x01, 0x25, 0x01, 0x81, 0x02, 0xc0};
    EXPECT_EQ(parse_ok(b).reports[0].fields[0].usages.front(), 0x00090001u);
}

TEST(ReportDescriptor, ReportIdsAndLongItemsAndTrailingZeros) {
    const std::vector<std::uint8_t> b = {
        0x05, 0x01, 0x09, 0x04, 0xa1, 0x01, 0x85, 0x02, 0x09, 0x30, 0x75, 0x08, 0x95,
        0x01, 0x26, 0xff, 0x00, 0x81, 0x02, 0xfe, 0x02, 0x10, 0xaa, 0xbb,  // a long item (no tags are defined: skipped)
        0x85, 0x05, 0x09, 0x31, 0x95, 0x02, 0x81, 0x02, 0xc0, 0x00, 0x00};  // trailing zero bytes: main items with an unknown tag, tolerated
    const Descriptor d = parse_ok(b);
    EXPECT_TRUE(d.numbered);
    ASSERT_EQ(d.reports.size(), 2u);
    EXPECT_EQ(d.reports[0].id, 2);
    EXPECT_EQ(d.reports[0].size_bits, 16u);  // ID byte + 8 bits
    EXPECT_EQ(d.reports[1].size_bits, 24u);
    EXPECT_EQ(d.reports[1].fields[0].start_bit, 8u);
    bool saw_long = false;
    for (const Item& it : d.items) saw_long |= it.type == ItemType::long_item && it.long_data.size() == 2;
    EXPECT_TRUE(saw_long);
}

TEST(ReportDescriptor, MalformedOnesSayWhatAndWhere) {
    auto err = [](std::vector<std::uint8_t> b) { return parse_error(b); };
    EXPECT_NE(err({0x05, 0x01, 0x26, 0xff}).find("truncated item at byte 2"), std::string::npos);
    EXPECT_NE(err({0xb4}).find("Pop at byte 0 without a Push"), std::string::npos);
    EXPECT_NE(err({0xa1, 0x01, 0xa1, 0x00, 0xc0}).find("unbalanced collections: 1 still open"), std::string::npos);
    EXPECT_NE(err({0xc0}).find("End Collection at byte 0"), std::string::npos);
    EXPECT_NE(err({0x76, 0x01, 0x01}).find("Report Size 257 at byte 0"), std::string::npos);
    // 64 KiB in one field: 8 bits x 65536 elements would be one report, but Report Count
    // stops at 12288; 256 bits x 600 = 19200 bytes passes the count and fails the size.
    EXPECT_NE(err({0x76, 0x00, 0x01, 0x96, 0x58, 0x02, 0x09, 0x30, 0x81, 0x02}).find("grows past 16383 bytes"),
              std::string::npos);
    EXPECT_NE(err({}).find("the descriptor is empty"), std::string::npos);  // hid_open_report fails on 0 bytes
    EXPECT_NE(err({0x85, 0x00}).find("Report ID 0 at byte 0"), std::string::npos);
    EXPECT_NE(err({0xa4, 0xa4, 0xa4, 0xa4, 0xa4}).find("more than 4 pushes"), std::string::npos);
    EXPECT_NE(err({0xf4}).find("unknown global item tag 15 at byte 0"), std::string::npos);
    EXPECT_NE(err({0xfe, 0x05, 0x01, 0x00}).find("truncated long item at byte 0"), std::string::npos);
    EXPECT_NE(err({0x15, 0x05, 0x25, 0x01, 0x75, 0x08, 0x95, 0x01, 0x81, 0x02}).find("Logical Maximum 1 is below"),
              std::string::npos);
}

// hid-core.c's hid_parser_global limits Report Size to 256 and nothing more, and
// hid_add_field adds size * count bits: a field of size 0 starts where the report is and
// takes no bits (a Saitek pad, 06a3:ff0d, and some mice declare one).
TEST(ReportDescriptor, ReportSizeZeroIsAFieldOfNoBits) {
    const std::vector<std::uint8_t> b = {0x05, 0x01, 0x09, 0x05, 0xa1, 0x01, 0x09, 0x30, 0x15, 0x00,
                                         0x26, 0xff, 0x00, 0x75, 0x08, 0x95, 0x01, 0x81, 0x02,  // X: bits 0-7
                                         0x09, 0x31, 0x75, 0x00, 0x95, 0x02, 0x81, 0x02,  // Y: size 0, 2 elements
                                         0x09, 0x32, 0x75, 0x08, 0x95, 0x01, 0x81, 0x02, 0xc0};  // Z: bits 8-15
    const Descriptor d = parse_ok(b);
    const Report& r = d.reports.at(0);
    EXPECT_EQ(r.size_bits, 16u);
    ASSERT_EQ(r.fields.size(), 3u);
    EXPECT_EQ(r.fields[1].size, 0u);
    EXPECT_EQ(r.fields[1].count, 2u);
    EXPECT_EQ(r.fields[1].start_bit, 8u);
    EXPECT_EQ(r.fields[1].usages, (std::vector<std::uint32_t>{0x10031, 0x10031}));
    EXPECT_EQ(r.fields[2].start_bit, 8u);
    EXPECT_EQ(logical_value(r.fields[1], std::vector<std::uint8_t>{0xff, 0xff}, 1), 0);
    ASSERT_EQ(d.warnings.size(), 1u);
    EXPECT_NE(d.warnings[0].find("Report Size 0 for the input field of 2 elements at byte 25"), std::string::npos)
        << d.warnings[0];
    // Report Count 0 is accepted too: a field of no elements.
    const Descriptor none = parse_ok({0x09, 0x30, 0x75, 0x08, 0x95, 0x00, 0x81, 0x02});
    EXPECT_EQ(none.reports.at(0).fields.at(0).count, 0u);
    EXPECT_EQ(none.reports.at(0).size_bits, 0u);
}

// hid_parser_local's Usage Maximum: count = max - min and count + index are unsigned 32-bit;
// at 12288 or more the maximum becomes 12288 - index + min - 1 ("ignoring exceeding usage
// max"), which is an error when it comes to 0; then n runs from min while n <= max.
TEST(ReportDescriptor, UsageRangesInTheKernelsUnsignedArithmetic) {
    auto usages_of = [](std::vector<std::uint8_t> locals) {
        std::vector<std::uint8_t> b = {0x05, 0x09};
        b.insert(b.end(), locals.begin(), locals.end());
        for (std::uint8_t x : {0x75, 0x01, 0x95, 0x01, 0x25, 0x01, 0x81, 0x00}) b.push_back(x);
        auto d = parse_report_descriptor(b);
        EXPECT_TRUE(d) << (d ? "" : d.error().message);
        return d ? std::make_pair(d->reports.at(0).fields.at(0), d->warnings)
                 : std::make_pair(Field{}, std::vector<std::string>{});
    };
    // 16..1: the count 1 - 16 wraps to 0xfffffff1, so max = 12288 - 0 + 16 - 1 = 12303:
    // 12288 usages 0x0010..0x300f of the Button page.
    auto [wrapped, w1] = usages_of({0x19, 0x10, 0x29, 0x01});
    ASSERT_EQ(wrapped.usages.size(), 12288u);
    EXPECT_EQ(wrapped.usages.front(), 0x00090010u);
    EXPECT_EQ(wrapped.usages.back(), 0x0009300fu);
    EXPECT_EQ(wrapped.usage_min, 0x00090010u);
    EXPECT_EQ(wrapped.usage_max, 0x0009300fu);
    ASSERT_EQ(w1.size(), 1u);
    EXPECT_NE(w1[0].find("usage range 16..1 at byte 4 read as 16..12303"), std::string::npos) << w1[0];
    // Two usages first, then 5..3: count 0xfffffffe + 2 wraps to 0, below 12288, so no cut,
    // and the loop from 5 while n <= 3 adds nothing.
    auto [none, w2] = usages_of({0x09, 0x01, 0x09, 0x02, 0x19, 0x05, 0x29, 0x03});
    EXPECT_EQ(none.usages, (std::vector<std::uint32_t>{0x00090001, 0x00090002}));
    EXPECT_TRUE(w2.empty());
    // A full table (1..12288), then 5..6: max = 12288 - 12288 + 5 - 1 = 4 < 5: nothing more.
    auto [full, w3] = usages_of({0x1a, 0x01, 0x00, 0x2a, 0x00, 0x30, 0x19, 0x05, 0x29, 0x06});
    EXPECT_EQ(full.usages.size(), 12288u);
    EXPECT_EQ(full.usages.back(), 0x00093000u);
    ASSERT_EQ(w3.size(), 1u);
    EXPECT_NE(w3[0].find("usage range 5..6 at byte 10 adds no usage"), std::string::npos) << w3[0];
    // The refusals: the cut comes to 0 (a full table and a minimum of 1); a maximum of
    // 0xffffffff, which ends the kernel's loop only by filling the table.
    EXPECT_NE(parse_error({0x1a, 0x01, 0x00, 0x2a, 0x00, 0x30, 0x19, 0x01, 0x29, 0x02}).find("no usage left"),
              std::string::npos);
    EXPECT_NE(parse_error({0x1b, 0xff, 0xff, 0xff, 0xff, 0x2b, 0xff, 0xff, 0xff, 0xff}).find("more than 12288 usages"),
              std::string::npos);
}

// The kernel grows its collection stack without a fixed limit (open_collection reallocates
// it); Vergence reads 64 open collections and refuses the 65th with its offset. Each field
// knows its innermost collection, and the parents lead outwards.
TEST(ReportDescriptor, CollectionsNestAtMost64Deep) {
    auto nested = [](int depth) {
        std::vector<std::uint8_t> b = {0x75, 0x01, 0x95, 0x01, 0x25, 0x01};  // one-bit fields
        for (int i = 0; i < depth; ++i) b.insert(b.end(), {0xa1, 0x02, 0x09, 0x30, 0x81, 0x02});
        b.insert(b.end(), static_cast<std::size_t>(depth), 0xc0);
        return b;
    };
    const Descriptor d = parse_ok(nested(64));
    ASSERT_EQ(d.collections.size(), 64u);
    const auto& fields = d.reports.at(0).fields;
    ASSERT_EQ(fields.size(), 64u);
    EXPECT_EQ(fields.front().collection, 0);
    EXPECT_EQ(fields.back().collection, 63);
    EXPECT_EQ(d.collections.back().parent, 62);
    EXPECT_EQ(d.reports[0].size_bits, 64u);
    // The 65th Collection item is at 6 + 64 * 6 = 390.
    EXPECT_NE(parse_error(nested(65)).find("Collection at byte 390 nests deeper than 64 levels"), std::string::npos);
}

// hid-decode's item dump: past 16 levels the level is written out in place of more indent,
// and a description as wide as its column or wider keeps a space before its byte offset. The
// Usage inside the 17th collection is at 6 + 16 * 6 + 2 = 104 (it ran into the text:
// "...0x30)104").
TEST(DescriptorText, TheOffsetStandsApartFromADescriptionOfAnyWidth) {
    std::vector<std::uint8_t> b = {0x75, 0x01, 0x95, 0x01, 0x25, 0x01};
    for (int i = 0; i < 18; ++i) b.insert(b.end(), {0xa1, 0x02, 0x09, 0x30, 0x81, 0x02});
    b.insert(b.end(), 18, 0xc0);
    const std::string dump = dump_items(parse_ok(b));
    EXPECT_NE(dump.find("[level 17] Usage (Usage Page 0x0000 0x30) 104\n"), std::string::npos) << dump;
    std::size_t lines = 0;
    for (std::size_t at = 0, end; (end = dump.find('\n', at)) != std::string::npos; at = end + 1, ++lines) {
        const std::string line = dump.substr(at, end - at);
        const std::size_t digits = line.find_last_not_of("0123456789");
        ASSERT_NE(digits, std::string::npos) << line;
        EXPECT_EQ(line[digits], ' ') << line;
    }
    EXPECT_EQ(lines, 3u + 18u * 4u);
}

TEST(ReportFields, BitsAcrossByteBoundariesAndSigns) {
    std::vector<std::uint8_t> r(4, 0);
    write_bits(r, 6, 12, 0xABC);  // bits 6..17
    EXPECT_EQ(read_bits(r, 6, 12), 0xABCu);
    // 0xABC << 6 = 0x2AF00: bytes 00 af 02.
    EXPECT_EQ(r[0], 0x00);
    EXPECT_EQ(r[1], 0xAF);
    EXPECT_EQ(r[2], 0x02);
    EXPECT_EQ(sign_extend(0xABC, 12), 0xABC - 4096);
    EXPECT_EQ(sign_extend(0x7FF, 12), 0x7FF);
    EXPECT_EQ(read_bits(r, 30, 8), 0u);  // past the end reads zeros
}

TEST(ReportFields, PhysicalValues) {
    Field f;
    f.logical_min = 0;
    f.logical_max = 255;
    f.physical_min = -1000;
    f.physical_max = 1000;
    f.unit_exponent = -3;
    // 255 -> 1000 -> 1000 * 10^-3 = 1.0; 0 -> -1.0
    EXPECT_DOUBLE_EQ(physical_value(f, 255), 1.0);
    EXPECT_DOUBLE_EQ(physical_value(f, 0), -1.0);
    f.physical_min = f.physical_max = 0;  // physical = logical
    EXPECT_DOUBLE_EQ(physical_value(f, 100), 0.1);
}

}  // namespace
}  // namespace vergence::devices::hid
