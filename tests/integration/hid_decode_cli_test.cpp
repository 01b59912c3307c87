// `vergence hid-decode`: the layout JSON of every corpus descriptor equals the layout worked
// out independently (tests/data/hid/*.layout.json, from tests/reference/hid_layout.py and
// checked by hand), for binary, hex, standard input and hid-recorder sources; the text
// dump; recorded events decoded; bad input refused with the offset; sources that are not
// files refused; output that grows linearly with the descriptor however deep it nests.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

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
    // Exactly the fields of the contract, in every object.
    EXPECT_EQ(got.size(), 1u);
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
    const auto bin = run_process(
        {"/bin/sh", "-c", vergence_binary() + " hid-decode --json - < " + data("PS5ControllerUSB.rdesc.bin")});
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
    return "# a flight stick\n" + rline +
           "\nN: Test Flight Stick\nI: 3 1209 0002\n"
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

TEST(HidDecode, ReportSizeZeroIsDecodedAndShown) {
    // zero_width.hex: Z has Report Size 0 at bit 16, button 5 three elements of size 0 at 20.
    const auto r = run_process({vergence_binary(), "hid-decode", data("zero_width.hex")});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("#   none at 16       0x1   Data,Var,Abs     Z"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("#   none at 20       0x3   Data,Var,Abs     Button 5 x3"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("#   bits   16-19     1x4 "), std::string::npos) << r.out;
    EXPECT_NE(r.err.find("warning: Report Size 0 for the input field of 1 element at byte 27"), std::string::npos)
        << r.err;
    const auto j = run_process({vergence_binary(), "hid-decode", "--json", data("zero_width.hex")});
    ASSERT_EQ(j.exit_code, 0) << j.err;
    const auto got = nlohmann::json::parse(j.out);
    EXPECT_EQ(got["reports"][0]["fields"][1]["size"], 0);
    EXPECT_EQ(got["reports"][0]["fields"][1]["start_bit"], 16);
}

// hid-decode ARGS fails with exit status 2 and one line on stderr that contains `says`.
void refused(const std::vector<std::string>& args, const std::string& says) {
    std::vector<std::string> argv = {vergence_binary(), "hid-decode"};
    argv.insert(argv.end(), args.begin(), args.end());
    const auto r = run_process(argv);
    EXPECT_EQ(r.exit_code, 2) << args.back() << ": " << r.out;
    EXPECT_NE(r.err.find(says), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;  // one line
}

TEST(HidDecode, SourcesThatAreNotFilesAreErrors) {
    const std::string dir = scratch_dir("hid_decode_sources");
    refused({dir}, "it is a directory, not a regular file");
    ASSERT_EQ(::mkfifo((dir + "/fifo").c_str(), 0600), 0);
    refused({dir + "/fifo"}, "it is a FIFO, not a regular file");  // refused, not waited on
    refused({dir + "/missing.bin"}, "No such file or directory");
    refused({"/dev/null"}, "/dev/null: a character device of the mem class (1:3), not a hidraw node");
    // A tty is refused unopened (opened, it could become the controlling terminal; a serial
    // port would wait for its carrier).
    refused({"/dev/ptmx"}, "/dev/ptmx: a character device of the tty class (5:2), not a hidraw node");
    std::ofstream(dir + "/empty.bin").close();
    refused({dir + "/empty.bin"}, "the descriptor is empty (0 bytes)");
    refused({"--json", dir + "/empty.bin"}, "the descriptor is empty");
    const auto in = run_process({"/bin/sh", "-c", vergence_binary() + " hid-decode - < " + dir});
    EXPECT_EQ(in.exit_code, 2);
    EXPECT_NE(in.err.find("standard input is a directory"), std::string::npos) << in.err;
    // --device: numbered from 0, one of the recording's, and only for recordings.
    std::ofstream(dir + "/two.hid") << "D: 0\nR: 2 a1 01\nD: 3\nR: 1 c0\n";
    refused({"--device", "-1", dir + "/two.hid"},
            "--device -1: ");  // the option's range (0..) or hid-decode's own check
    refused({"--device", "5", dir + "/two.hid"}, "--device 5: " + dir + "/two.hid holds D: 0 and D: 3");
    refused({"--device", "1", data("flight_stick.hex")}, "is not a hid-recorder file");
    // A descriptor file is one device, D: 0 (the default): --device 0 names it.
    const auto zero = run_process({vergence_binary(), "hid-decode", "--device", "0", data("flight_stick.hex")});
    EXPECT_EQ(zero.exit_code, 0) << zero.err;
    EXPECT_EQ(zero.out, run_process({vergence_binary(), "hid-decode", data("flight_stick.hex")}).out);
}

TEST(HidDecode, AnUnreadableFileIsAnError) {
    const std::string dir = scratch_dir("hid_decode_unreadable");
    std::ofstream(dir + "/unreadable.bin") << "05 01\n";
    ASSERT_EQ(::chmod((dir + "/unreadable.bin").c_str(), 0), 0);
    std::vector<std::string> argv = {vergence_binary(), "hid-decode", dir + "/unreadable.bin"};
    if (::geteuid() == 0) {  // root reads a file of mode 000: run as nobody
        if (::access("/usr/bin/setpriv", X_OK) != 0) GTEST_SKIP() << "running as root without setpriv to drop it";
        argv.insert(argv.begin(), {"/usr/bin/setpriv", "--reuid=65534", "--regid=65534", "--clear-groups"});
    }
    const auto r = run_process(argv);
    EXPECT_EQ(r.exit_code, 2) << r.out;
    EXPECT_NE(r.err.find("cannot read " + dir + "/unreadable.bin: Permission denied"), std::string::npos) << r.err;
}

// `chains` times: `depth` nested logical collections with a one-bit field in each, then
// their End Collections (7 bytes per level).
std::string nested(int depth, int chains = 1) {
    std::string b = "\x75\x01\x95\x01\x25\x01";
    for (int k = 0; k < chains; ++k) {
        for (int i = 0; i < depth; ++i) b += std::string("\xa1\x02\x09\x30\x81\x02", 6);
        b.append(static_cast<std::size_t>(depth), '\xc0');
    }
    return b;
}

// hid-decode's output, per mode, for `chains` chains nested `depth` deep (and, for --events,
// a recording of it with 20 reports).
std::map<std::string, std::size_t> output_sizes(const std::string& dir, int depth, int chains) {
    const std::string name = dir + "/nested" + std::to_string(depth) + "x" + std::to_string(chains);
    const std::string bytes = nested(depth, chains);
    std::ofstream(name + ".bin", std::ios::binary) << bytes;
    {
        std::ofstream out(name + ".hid");
        out << "R: " << bytes.size();
        for (unsigned char c : bytes) out << ' ' << "0123456789abcdef"[c >> 4] << "0123456789abcdef"[c & 15];
        out << "\n";
        for (int i = 0; i < 20; ++i) out << "E: 000000." << 100000 + i << " 1 ff\n";
    }
    std::map<std::string, std::size_t> sizes;
    for (const auto& [mode, argv] : std::map<std::string, std::vector<std::string>>{
             {"text", {vergence_binary(), "hid-decode", name + ".bin"}},
             {"json", {vergence_binary(), "hid-decode", "--json", name + ".bin"}},
             {"events", {vergence_binary(), "hid-decode", "--events", name + ".hid"}},
             {"json events", {vergence_binary(), "hid-decode", "--json", "--events", name + ".hid"}}}) {
        const auto r = run_process(argv);
        EXPECT_EQ(r.exit_code, 0) << mode << ": " << r.err.substr(0, 300);
        sizes[mode] = r.out.size();
    }
    return sizes;
}

// Generic Desktop, one-bit fields; then `depth` levels, each a Logical collection of usage
// k (1, 2, ...) holding an X field: 8 bytes per level, then the End Collections.
std::string labelled_nesting(int depth) {
    std::string b = "\x05\x01\x75\x01\x95\x01\x25\x01";
    for (int k = 1; k <= depth; ++k) {
        b += "\x09";
        b += static_cast<char>(k);
        b += std::string("\xa1\x02\x09\x30\x81\x02", 6);
    }
    b.append(static_cast<std::size_t>(depth), '\xc0');
    return b;
}

TEST(HidDecode, CollectionsNestAtMost64Deep) {
    // The kernel grows its collection stack without a limit; Vergence stops at 64 open
    // collections, so that each field's collection path in --json stays bounded.
    const std::string dir = scratch_dir("hid_decode_depth");
    std::ofstream(dir + "/d64.bin", std::ios::binary) << labelled_nesting(64);
    std::ofstream(dir + "/d65.bin", std::ios::binary) << labelled_nesting(65);
    const auto ok = run_process({vergence_binary(), "hid-decode", "--json", dir + "/d64.bin"});
    ASSERT_EQ(ok.exit_code, 0) << ok.err;
    const auto fields = nlohmann::json::parse(ok.out)["reports"][0]["fields"];
    ASSERT_EQ(fields.size(), 64u);
    // Field k (from 1) sits in collections of usages 1..k on page 1, outermost first.
    for (int k : {1, 2, 64}) {
        nlohmann::json path = nlohmann::json::array();
        for (int u = 1; u <= k; ++u) path.push_back(0x00010000 + u);
        EXPECT_EQ(fields[static_cast<std::size_t>(k - 1)]["collections"], path) << "field " << k;
    }
    const auto deep = run_process({vergence_binary(), "hid-decode", dir + "/d65.bin"});
    EXPECT_EQ(deep.exit_code, 2);
    // The 65th Collection item follows 8 + 64 * 8 bytes and its Usage (2 bytes).
    EXPECT_NE(deep.err.find("Collection at byte 522 nests deeper than 64 levels"), std::string::npos) << deep.err;
}

TEST(HidDecode, OutputGrowsLinearlyWithTheDescriptor) {
    // At the deepest nesting Vergence reads, doubling the descriptor (twice the chains) at
    // most doubles the output of every mode, and each stays within a multiple of the input
    // worked out from its lines: a text line is at most 34 + 3 + 32 (indent) + about 60
    // characters for an item of 1 or 2 bytes; a JSON field about 400 characters plus 9 per
    // collection around it (64 here) for its 6 bytes.
    const std::string dir = scratch_dir("hid_decode_nested");
    const int chains = 8;
    const auto small = output_sizes(dir, 64, chains), large = output_sizes(dir, 64, 2 * chains);
    const double input = static_cast<double>(nested(64, chains).size());
    for (const auto& [mode, size] : large) {
        const std::size_t was = small.at(mode);
        ASSERT_GT(was, 0u) << mode;
        EXPECT_LT(static_cast<double>(size) / static_cast<double>(was), 2.1) << mode << ": " << was << " -> " << size;
    }
    EXPECT_LT(static_cast<double>(small.at("text")), 100 * input);
    EXPECT_LT(static_cast<double>(small.at("json")), (400 + 9 * 64) / 6.0 * input);
}

}  // namespace
}  // namespace vergence::test
