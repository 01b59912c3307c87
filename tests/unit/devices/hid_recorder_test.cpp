// The hid-recorder writer against the exact text of hid-tools' format, written here by hand
// from hid-tools (hidtools/hidraw.py's HidrawDevice.dump and _dump_event: "R: <size> <bytes
// as %02x>", "N: <name>", "I: <bus as %x> <vendor as %04x> <product as %04x>", "E:
// <sec as %06d>.<usec as %06d> <size> <bytes>") and hid-replay's C hid-recorder (which adds
// "P: <phys>"); and the reader against the faults a file from outside can have.
#include <gtest/gtest.h>

#include "base/input_file.h"
#include "devices/record/hid_recorder.h"
#include "tests/support/process.h"

namespace vergence::devices::record {
namespace {

std::string slurp(const std::string& path) { return read_input_file(path).value(); }

TEST(HidRecorderWriter, WritesTheTextHidToolsWrites) {
    const std::string dir = test::scratch_dir("hid_recorder_literal");
    HidDeviceInfo info;
    info.name = "Vergence Test Pad";
    info.phys = "usb-0000:00:14.0-1/input0";
    info.bus = 0x03;
    info.vendor = 0x046d;
    info.product = 0xc216;
    const std::vector<std::uint8_t> desc = {0x05, 0x01, 0x09, 0x05, 0xa1, 0x01, 0xc0};
    {
        auto w = HidRecorderWriter::create(dir + "/pad.hid", info, desc);
        ASSERT_TRUE(w) << w.error().message;
        ASSERT_TRUE(w->feature(std::vector<std::uint8_t>{0x02, 0x10, 0x20}));
        ASSERT_TRUE(w->event(0, std::vector<std::uint8_t>{0x01, 0x02, 0x03}));
        ASSERT_TRUE(w->event(1'234'567'891, std::vector<std::uint8_t>{0xff}));  // microseconds, rounded down
        ASSERT_TRUE(w->event(12'000'250'000, std::vector<std::uint8_t>{0x00, 0x80}));
    }
    EXPECT_EQ(slurp(dir + "/pad.hid"),
              "# Vergence Test Pad\n"
              "# recorded by vergence\n"
              "R: 7 05 01 09 05 a1 01 c0\n"
              "N: Vergence Test Pad\n"
              "P: usb-0000:00:14.0-1/input0\n"
              "I: 3 046d c216\n"
              "# vergence feature: 3 02 10 20\n"
              "E: 000000.000000 3 01 02 03\n"
              "E: 000001.234567 1 ff\n"
              "E: 000012.000250 2 00 80\n");
    // The bus in hex without padding (BUS_I2C is 0x18), vendor and product in four digits; a
    // line end in a device's name stays out of the format.
    info.bus = 0x18;
    info.vendor = 0x04f3;
    info.product = 0x0a;
    info.name = "two\nlines";
    ASSERT_TRUE(HidRecorderWriter::create(dir + "/i2c.hid", info, desc));
    EXPECT_EQ(slurp(dir + "/i2c.hid"),
              "# two lines\n# recorded by vergence\nR: 7 05 01 09 05 a1 01 c0\nN: two lines\n"
              "P: usb-0000:00:14.0-1/input0\nI: 18 04f3 000a\n");
}

TEST(HidRecorderReader, HidReplaysUnpaddedSecondsRead) {
    // hid-replay's C recorder prints seconds with "%lu": no zero padding.
    auto r = parse_hid_recording("R: 2 05 01\nE: 3.000100 1 07\n", "c.hid");
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_EQ(r->devices[0].events.at(0).t, 3'000'100'000);
}

std::string error_of(const std::string& text) {
    auto r = parse_hid_recording(text, "bad.hid");
    return r ? std::string("(parsed)") : r.error().message;
}

TEST(HidRecorderReader, NumbersOutOfRangeAreErrorsWithTheValue) {
    const std::string head = "R: 2 05 01\n";
    // 2^63 ns is 9223372036.85 s: a time past what the clock holds is refused, not wrapped.
    EXPECT_NE(error_of(head + "E: 9223372036.000000 1 00\n").find("bad.hid:2: the time '9223372036.000000' is past"),
              std::string::npos);
    EXPECT_NE(error_of(head + "E: 000001.-00001 1 00\n").find("is not <seconds>.<6 digits>"), std::string::npos);
    EXPECT_NE(error_of(head + "E: -00001.000000 1 00\n").find("is not <seconds>.<6 digits>"), std::string::npos);
    EXPECT_NE(error_of(head + "I: 10000 046d c216\n").find("bad.hid:2: expected 'I: <bus> <vendor> <product>'"),
              std::string::npos);
    EXPECT_NE(error_of(head + "D: 99999999999\n").find("bad.hid:2: expected 'D: <device number>'"), std::string::npos);
    EXPECT_NE(error_of(head + "D: -1\n").find("'D: -1'"), std::string::npos);
    // Huge byte counts are compared with what follows before anything is allocated.
    EXPECT_NE(error_of("R: 99999999999999999999999 05\n").find("expected a byte count, got '99999999999999999999999'"),
              std::string::npos);
    EXPECT_NE(error_of("R: 4294967296 05\n").find("the count says 4294967296 bytes but 1 follow"), std::string::npos);
}

TEST(HidRecorderReader, ALastLineWithoutALineEndIsKeptWithAWarning) {
    // A kill between the write of "N: Vergence Te" and the rest of the name leaves a line
    // that parses: it is kept, and the warning says it may be cut.
    auto r = parse_hid_recording("R: 2 05 01\nI: 3 046d c216\nN: Vergence Te", "cut.hid");
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_EQ(r->devices[0].info.name, "Vergence Te");
    ASSERT_EQ(r->warnings.size(), 1u);
    EXPECT_NE(r->warnings[0].find("cut.hid:3: the last line has no line end"), std::string::npos) << r->warnings[0];
    // A complete file ending in a line end has none.
    auto ok = parse_hid_recording("R: 2 05 01\nN: Vergence Test Pad\n", "ok.hid");
    ASSERT_TRUE(ok);
    EXPECT_TRUE(ok->warnings.empty());
}

TEST(HidRecorderReader, AMalformedFeatureCommentIsSkippedWithAWarning) {
    auto r = parse_hid_recording("R: 2 05 01\n# vergence feature: 3 02 10\n", "f.hid");
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_TRUE(r->devices[0].features.empty());
    ASSERT_EQ(r->warnings.size(), 1u);
    EXPECT_NE(r->warnings[0].find("f.hid:2: the count says 3 bytes but 2 follow; skipped"), std::string::npos)
        << r->warnings[0];
}

TEST(HidRecorderReader, ManyDevicesKeepTheirOwnLines) {
    std::string text;
    for (int i = 0; i < 3000; ++i) text += "D: " + std::to_string(i) + "\nR: 1 c0\n";
    for (int i = 2999; i >= 0; --i)
        text += "D: " + std::to_string(i) + "\nE: 000000.000000 1 " + (i % 2 ? "01" : "02") + "\n";
    auto r = parse_hid_recording(text, "many.hid");
    ASSERT_TRUE(r) << r.error().message;
    ASSERT_EQ(r->devices.size(), 3000u);
    EXPECT_EQ(r->devices[7].index, 7);
    EXPECT_EQ(r->devices[7].events.at(0).data, (std::vector<std::uint8_t>{0x01}));
    EXPECT_EQ(r->find(2998)->events.at(0).data, (std::vector<std::uint8_t>{0x02}));
}

}  // namespace
}  // namespace vergence::devices::record
