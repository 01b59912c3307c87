// `vergence hid-decode`: the layout JSON of every corpus descriptor equals the layout worked
// out independently (tests/data/hid/*.layout.json, from tests/reference/hid_layout.py and
// checked by hand), for binary, hex, standard input and hid-recorder sources; the text
// dump; recorded events decoded; bad input refused with the offset.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "tests/support/process.h"

namespace vergence::test {
namespace {

namespace fs = std::filesystem;

std::string data(const std::string& name) { return source_dir() + "/tests/data/hid/" + name; }

nlohmann::json read_json(const std::string& path) {
    std::ifstream in(path);
    return nlohmann::json::parse(in);
}

std::vector<std::string> corpus() {
    std::vector<std::string> files;
    for (const auto& e : fs::directory_iterator(source_dir() + "/tests/data/hid")) {
        const std::string ext = e.path().extension();
        if (ext == ".bin" || ext == ".hex") files.push_back(e.path().filename());
    }
    std::sort(files.begin(), files.end());
    return files;
}

class Corpus : public ::testing::TestWithParam<std::string> {};

TEST_P(Corpus, JsonLayoutMatchesTheIndependentReading) {
    const std::string file = data(GetParam());
    const auto r = run_process({vergence_binary(), "hid-decode", "--json", file});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto got = nlohmann::json::parse(r.out);
    const auto want = read_json(fs::path(file).replace_extension(".layout.json"));
    EXPECT_EQ(got, want) << "first report differs: " << got["reports"][0].dump();
    // Exactly the fields of the contract, in every field object.
    for (const auto& rep : got["reports"]) {
        EXPECT_EQ(rep.size(), 4u);
        for (const auto& f : rep["fields"]) EXPECT_EQ(f.size(), 17u) << f.dump();
    }
}

INSTANTIATE_TEST_SUITE_P(HidDecode, Corpus, ::testing::ValuesIn(corpus()),
                         [](const ::testing::TestParamInfo<std::string>& p) {
                             std::string n = p.param;
                             for (char& c : n)
                                 if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                             return n;
                         });

TEST(HidDecode, TextDumpIndentsByCollectionAndListsTheLayout) {
    const auto r = run_process({vergence_binary(), "hid-decode", data("PS4ControllerUSB.rdesc.bin")});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto out = lines(r.out);
    ASSERT_GT(out.size(), 100u);
    // 05 01 at offset 0; Report ID inside the application collection, indented.
    EXPECT_EQ(out[0].rfind("# 0x05, 0x01,", 0), 0u) << out[0];
    EXPECT_NE(out[0].find("// Usage Page (Generic Desktop)"), std::string::npos);
    EXPECT_NE(out[3].find("//   Report ID (1)"), std::string::npos) << out[3];
    bool r_line = false, layout = false;
    for (const auto& l : out) {
        r_line |= l.rfind("R: 507 05 01 09 05 a1 01", 0) == 0;
        layout |= l == "# input report 1: 512 bits (64 bytes), the ID in bits 0-7";
    }
    EXPECT_TRUE(r_line);
    EXPECT_TRUE(layout);
}

TEST(HidDecode, StandardInputAndHexText) {
    const auto bin = run_process({"/bin/sh", "-c", vergence_binary() + " hid-decode --json - < " + data("PS5ControllerUSB.rdesc.bin")});
    ASSERT_EQ(bin.exit_code, 0) << bin.err;
    EXPECT_EQ(nlohmann::json::parse(bin.out), read_json(data("PS5ControllerUSB.rdesc.layout.json")));
    // hid-decode's own item dump is hex text with comments: it reads back.
    const auto dump = run_process({vergence_binary(), "hid-decode", data("3dmouse_separate.hex")});
    ASSERT_EQ(dump.exit_code, 0);
    std::string items;
    for (const auto& l : lines(dump.out))
        if (l.rfind("# 0x", 0) == 0) items += l.substr(2) + "\n";  // drop the leading "# "
    const std::string dir = scratch_dir("hid_decode_hex");
    std::ofstream(dir + "/items.txt") << items;
    const auto back = run_process({vergence_binary(), "hid-decode", "--json", dir + "/items.txt"});
    ASSERT_EQ(back.exit_code, 0) << back.err;
    EXPECT_EQ(nlohmann::json::parse(back.out), read_json(data("3dmouse_separate.layout.json")));
}

// A hid-recorder file (hid-tools' format) of a flight stick with two input reports.
std::string flight_stick_recording() {
    // flight_stick.hex as bytes, for the R: line.
    const auto r = run_process({vergence_binary(), "hid-decode", data("flight_stick.hex")});
    std::string rline;
    for (const auto& l : lines(r.out))
        if (l.rfind("R: ", 0) == 0) rline = l;
    // Report 1: X = 1023 (bits 0-9), Y = 0, rudder 0x80, throttle 0x40, hat 8 (null),
    // button 1. Bytes: ff 03 00 08 84 01 00. Report 2: all zero (hat 0, north).
    return "# a flight stick\n" + rline + "\nN: Test Flight Stick\nI: 3 1209 0002\n"
           "E: 000000.100000 7 ff 03 00 08 84 01 00\n"
           "E: 000000.200000 7 00 00 00 00 00 00 00\n";
}

TEST(HidDecode, RecordingEventsAsJsonAndText) {
    const std::string dir = scratch_dir("hid_decode_events");
    std::ofstream(dir + "/stick.hid") << flight_stick_recording();
    const auto j = run_process({vergence_binary(), "hid-decode", "--json", "--events", dir + "/stick.hid"});
    ASSERT_EQ(j.exit_code, 0) << j.err;
    const auto got = nlohmann::json::parse(j.out);
    EXPECT_EQ(got["reports"], read_json(data("flight_stick.layout.json"))["reports"]);
    ASSERT_EQ(got["events"].size(), 2u);
    const auto& e0 = got["events"][0];
    EXPECT_DOUBLE_EQ(e0["time"].get<double>(), 0.1);
    EXPECT_EQ(e0["id"], 0);
    // By hand from the bytes: X 0x3ff = 1023, Y 0; rudder: bits 20-27 = 0x80; throttle bits
    // 28-35 = 0x40; hat bits 36-39 = 8; buttons bits 40-47 = 0x01.
    EXPECT_EQ(e0["fields"][0]["values"], (std::vector<int>{1023, 0}));
    EXPECT_EQ(e0["fields"][1]["values"], (std::vector<int>{0x80, 0x40}));
    EXPECT_EQ(e0["fields"][2]["values"], (std::vector<int>{8}));
    EXPECT_EQ(e0["fields"][3]["values"], (std::vector<int>{1, 0, 0, 0, 0, 0, 0, 0}));
    const auto t = run_process({vergence_binary(), "hid-decode", "--events", dir + "/stick.hid"});
    ASSERT_EQ(t.exit_code, 0) << t.err;
    EXPECT_NE(t.out.find("# ReportID: 0 / X: 1023 | Y: 0 | Rudder: 128 | Throttle: 64 | Hat Switch: 8"),
              std::string::npos)
        << t.out;
    EXPECT_NE(t.out.find("\nE: 000000.200000 7 00 00 00 00 00 00 00\n"), std::string::npos);
    EXPECT_NE(t.out.find("# Test Flight Stick"), std::string::npos);
}

TEST(HidDecode, MalformedDescriptorsNameTheOffset) {
    const std::string dir = scratch_dir("hid_decode_bad");
    // Pop without Push at byte 6, after two good items.
    std::ofstream(dir + "/pop.hex") << "05 01 09 04 a1 01 b4 c0\n";
    auto r = run_process({vergence_binary(), "hid-decode", dir + "/pop.hex"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("Pop at byte 6 without a Push"), std::string::npos) << r.err;
    EXPECT_NE(r.out.find("Usage (Joystick)"), std::string::npos);  // the items up to there still print
    // A truncated item: 26 needs two data bytes.
    std::ofstream(dir + "/cut.bin", std::ios::binary) << std::string("\x05\x01\x26\xff", 4);
    r = run_process({vergence_binary(), "hid-decode", "--json", dir + "/cut.bin"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("truncated item at byte 2"), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty());
    // Hex that goes wrong halfway names the line.
    std::ofstream(dir + "/typo.hex") << "05 01\n09 0g\n";
    r = run_process({vergence_binary(), "hid-decode", dir + "/typo.hex"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("typo.hex:2: '0g' is not a hex byte"), std::string::npos) << r.err;
    // --events needs events.
    r = run_process({vergence_binary(), "hid-decode", "--events", data("flight_stick.hex")});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("--events needs a hid-recorder file"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace vergence::test
