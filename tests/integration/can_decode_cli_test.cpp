// `vergence can-decode`: candump logs decoded through the shared DBC examples and the
// project's own, as text (cantools' single-line form) and as JSON with exactly the fields
// of docs/FORMATS.md; every expected value worked out by hand or from the log's generator.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>

#include "tests/support/process.h"

namespace vergence::test {
namespace {

std::string dbc(const std::string& name) { return source_dir() + "/tests/data/can/" + name; }

std::string write_log(const std::string& name, const std::string& text) {
    const std::string path = scratch_dir("can_decode_" + name) + "/" + name + ".log";
    std::ofstream(path) << text;
    return path;
}

ProcessResult can_decode(std::vector<std::string> args) {
    args.insert(args.begin(), {vergence_binary(), "can-decode"});
    return run_process(args);
}

TEST(CanDecode, MotohawkAsText) {
    const std::string log = write_log("motohawk",
                                      "(1436509052.249713) vcan0 1F0#C006E00000000000\n"
                                      "(1436509052.250000) vcan0 0F0#01\n");
    const auto r = can_decode({"--dbc", dbc("motohawk.dbc"), "--log", log});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto l = lines(r.out);
    ASSERT_EQ(l.size(), 2u);
    // Temperature: raw 55 * 0.01 + 250; AverageRadius 32 * 0.1; Enable 1 = "Enabled".
    EXPECT_EQ(l[0],
              "(1436509052.249713) vcan0 1F0#C006E00000000000 :: ExampleMessage(Temperature: 250.55 degK, "
              "AverageRadius: 3.2 m, Enable: 'Enabled' -)");
    EXPECT_EQ(l[1], "(1436509052.250000) vcan0 0F0#01");  // not in the DBC: the frame only
}

TEST(CanDecode, JsonHasExactlyTheDocumentedFields) {
    const std::string log = write_log("json",
                                      "(1436509052.249713) vcan0 1F0#C006E00000000000\n"
                                      "(1436509053.000000) can1 18FF1234#0000484107000000\n"
                                      "(1436509053.500000) can1 123#R4\n"
                                      "(1436509054.000000) can1 20000040#0000000000000000\n"
                                      "(1436509055.000000) can1 400##3" +
                                          std::string(124, '0') + "B0A9\n");
    const auto r = can_decode({"--dbc", dbc("hard_cases.dbc"), "--log", log, "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto l = lines(r.out);
    ASSERT_EQ(l.size(), 5u);
    const std::vector<std::string> keys{"t",   "iface", "id",  "extended", "rtr",     "fd",      "brs",
                                        "esi", "error", "len", "data",     "message", "signals", "labels"};
    std::vector<nlohmann::json> j;
    for (const auto& line : l) {
        const auto ordered = nlohmann::ordered_json::parse(line);
        j.push_back(nlohmann::json::parse(line));
        std::vector<std::string> got;
        for (const auto& [k, v] : ordered.items()) got.push_back(k);
        EXPECT_EQ(got, keys) << line;
    }
    // 0x1F0 is not in hard_cases.dbc.
    EXPECT_TRUE(j[0]["message"].is_null());
    EXPECT_EQ(j[0]["id"], 496);
    EXPECT_EQ(j[0]["len"], 8);
    EXPECT_EQ(j[0]["data"], "c006e00000000000");
    EXPECT_DOUBLE_EQ(j[0]["t"].get<double>(), 1436509052.249713);
    EXPECT_TRUE(j[0]["signals"].empty());
    // The 29-bit message with a float: 00 00 48 41 = 12.5f.
    EXPECT_EQ(j[1]["message"], "Extended");
    EXPECT_EQ(j[1]["id"], 0x18FF1234);
    EXPECT_EQ(j[1]["extended"], true);
    EXPECT_EQ(j[1]["iface"], "can1");
    EXPECT_EQ(j[1]["signals"]["Speed"], 12.5);
    EXPECT_EQ(j[1]["signals"]["Flags"], 7);
    EXPECT_EQ(j[2]["rtr"], true);
    EXPECT_EQ(j[2]["len"], 4);
    EXPECT_EQ(j[2]["data"], "");
    EXPECT_EQ(j[3]["error"], true);
    EXPECT_EQ(j[3]["id"], 0x40);
    EXPECT_TRUE(j[3]["message"].is_null());
    // A 64-byte FD frame (##3: BRS and ESI): Far = 0xA9B = 2715 from bytes 62 and 63.
    EXPECT_EQ(j[4]["fd"], true);
    EXPECT_EQ(j[4]["brs"], true);
    EXPECT_EQ(j[4]["esi"], true);
    EXPECT_EQ(j[4]["len"], 64);
    EXPECT_EQ(j[4]["message"], "FdBig");
    EXPECT_EQ(j[4]["signals"]["Far"], 2715);
    EXPECT_EQ(j[4]["signals"]["Gear"], 0);
    EXPECT_EQ(j[4]["labels"]["Gear"], "Neutral");
}

TEST(CanDecode, SocialledgeMultiplexedAndSigned) {
    // SENSOR_SONARS mux 0: err_count 1, left 0x064 = 100 * 0.1; MOTOR_CMD 0x3A: steer -6 - 5.
    const std::string log = write_log("sonars",
                                      "(0000000001.000000) vcan0 0C8#1000640000000000\n"
                                      "(0000000001.010000) vcan0 065#3A\n");
    const auto r = can_decode({"--dbc", dbc("socialledge.dbc"), "--log", log, "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto l = lines(r.out);
    ASSERT_EQ(l.size(), 2u);
    const auto a = nlohmann::json::parse(l[0]), b = nlohmann::json::parse(l[1]);
    EXPECT_EQ(a["message"], "SENSOR_SONARS");
    EXPECT_EQ(a["signals"]["SENSOR_SONARS_mux"], 0);
    EXPECT_EQ(a["signals"]["SENSOR_SONARS_err_count"], 1);
    EXPECT_NEAR(a["signals"]["SENSOR_SONARS_left"].get<double>(), 10.0, 1e-12);
    EXPECT_FALSE(a["signals"].contains("SENSOR_SONARS_no_filt_left"));
    EXPECT_EQ(b["signals"]["MOTOR_CMD_steer"], -11);
    EXPECT_EQ(b["signals"]["MOTOR_CMD_drive"], 3);
}

TEST(CanDecode, TheExampleDriveLogFromStandardInput) {
    const std::string ex = source_dir() + "/examples/can/";
    const auto r = run_process(
        {"/bin/sh", "-c", vergence_binary() + " can-decode --dbc " + ex + "wheel.dbc --json < " + ex + "drive.log"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto l = lines(r.out);
    ASSERT_EQ(l.size(), 1600u);
    // Frame 2k is WheelState k of make_drive_log.py: 90 sin(2 pi t / 8) degrees at t = k / 100,
    // in steps of 0.1 degree; frame 2k + 1 the pedals, throttle min(60, 30 t) % until 6 s.
    for (int k : {0, 123, 400, 650, 799}) {
        const double t = k / 100.0;
        const auto w = nlohmann::json::parse(l[static_cast<std::size_t>(2 * k)]);
        EXPECT_EQ(w["message"], "WheelState");
        EXPECT_NEAR(w["signals"]["SteeringAngle"].get<double>(),
                    std::round(90 * std::sin(2 * M_PI * t / 8) / 0.1) * 0.1, 1e-9);
        EXPECT_EQ(w["signals"]["Counter"], k % 16);
        EXPECT_EQ(w["labels"]["Mode"], "Sport");
        const auto p = nlohmann::json::parse(l[static_cast<std::size_t>(2 * k + 1)]);
        EXPECT_EQ(p["message"], "Pedals");
        EXPECT_NEAR(p["signals"]["Throttle"].get<double>(),
                    t < 6 ? std::round(std::min(60.0, 30 * t) / 0.1) * 0.1 : 0.0, 1e-9);
        EXPECT_NEAR(p["signals"]["Brake"].get<double>(), t >= 6.5 ? 80.0 : 0.0, 1e-9);
    }
}

TEST(CanDecode, WithoutADbcTheFramesOnly) {
    const std::string log = write_log("plain", "(1436509052.249713) vcan0 1F0#C006E00000000000\n");
    const auto r = can_decode({"--log", log});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, "(1436509052.249713) vcan0 1F0#C006E00000000000\n");
}

TEST(CanDecode, BadInputIsOneClearLine) {
    const std::string bad = scratch_dir("can_decode_bad") + "/bad.dbc";
    std::ofstream(bad) << "VERSION \"\"\nBO_ 5 Foo 8 X\n";
    const std::string log = write_log("ok", "(1.000000) vcan0 123#00\n");
    auto r = can_decode({"--dbc", bad, "--log", log});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.err, "vergence: error: " + bad + ":2:11: expected ':', found '8'\n");
    const std::string badlog = write_log("badlog", "(1.000000) vcan0 123#00\n(2.000000) vcan0 12#00\n");
    r = can_decode({"--log", badlog});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find(badlog + ":2:"), std::string::npos) << r.err;
    r = can_decode({"--log", log, "--iface", "vcan0"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("excludes"), std::string::npos) << r.err;
    r = can_decode({"--dbc", "/nonexistent.dbc", "--log", log});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("/nonexistent.dbc"), std::string::npos) << r.err;
}

std::string write_dbc(const std::string& name, const std::string& text) {
    const std::string path = scratch_dir("can_decode_dbc_" + name) + "/" + name + ".dbc";
    std::ofstream(path) << text;
    return path;
}

// The case: an unsigned 64-bit raw value at or above 2^63, which decoded as
// -9223372036854775808, is the exact integer in text and JSON, as cantools prints it; the
// expected numbers are Python's (0xDEADBEEFDEADBEEF, minus 2^64, 2 v - 5).
TEST(CanDecode, SixtyFourBitValuesAreExactInTextAndJson) {
    const std::string dbc_path = write_dbc("wide",
                                           "BO_ 100 Big: 8 X\n SG_ U64 : 0|64@1+ (1,0) [0|0] \"\" X\n"
                                           "BO_ 101 BigSigned: 8 X\n SG_ S64 : 0|64@1- (1,0) [0|0] \"\" X\n"
                                           "BO_ 102 Scaled: 8 X\n SG_ U64x : 0|64@1+ (2,-5) [0|0] \"u\" X\n");
    const std::string log = write_log("wide",
                                      "(1.000000) vcan0 064#EFBEADDEEFBEADDE\n"
                                      "(1.000001) vcan0 065#EFBEADDEEFBEADDE\n"
                                      "(1.000002) vcan0 066#EFBEADDEEFBEADDE\n");
    auto r = can_decode({"--dbc", dbc_path, "--log", log});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto l = lines(r.out);
    ASSERT_EQ(l.size(), 3u);
    EXPECT_EQ(l[0], "(1.000000) vcan0 064#EFBEADDEEFBEADDE :: Big(U64: 16045690984833335023)");
    EXPECT_EQ(l[1], "(1.000001) vcan0 065#EFBEADDEEFBEADDE :: BigSigned(S64: -2401053088876216593)");
    EXPECT_EQ(l[2], "(1.000002) vcan0 066#EFBEADDEEFBEADDE :: Scaled(U64x: 32091381969666670041 u)");
    r = can_decode({"--dbc", dbc_path, "--log", log, "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    l = lines(r.out);
    ASSERT_EQ(l.size(), 3u);
    EXPECT_NE(l[0].find("\"signals\":{\"U64\":16045690984833335023},\"labels\":{}}"), std::string::npos) << l[0];
    EXPECT_NE(l[1].find("\"signals\":{\"S64\":-2401053088876216593}"), std::string::npos) << l[1];
    EXPECT_NE(l[2].find("\"signals\":{\"U64x\":32091381969666670041}"), std::string::npos) << l[2];
    for (const auto& line : l) EXPECT_TRUE(nlohmann::json::accept(line)) << line;
    EXPECT_EQ(nlohmann::json::parse(l[0])["signals"]["U64"].get<std::uint64_t>(), 16045690984833335023ull);
}

// Frames in every form can-utils writes come back as can-utils writes them (lib.c's
// sprint_canframe: FD flags with FDF, the raw DLC after '_').
TEST(CanDecode, CandumpFormsAreWrittenBackAsCanUtilsWritesThem) {
    const std::string log = write_log("forms",
                                      "(1.000000) vcan0 7FF#R8_9\n(1.000001) vcan0 123#1122334455667788_a\n"
                                      "(1.000002) vcan0 123##1.11.22\n(1.000003) vcan0 80000123#r3\n");
    const auto r = can_decode({"--log", log});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out,
              "(1.000000) vcan0 7FF#R8_9\n(1.000001) vcan0 123#1122334455667788_A\n"
              "(1.000002) vcan0 123##51122\n(1.000003) vcan0 00000123#R3\n");
    // What parse_canframe reads by reading past a part is read so (R9: a remote frame of
    // length 0; _5: no raw DLC; FFF: its low 11 bits), written back as can-utils writes it,
    // with one warning naming the first line.
    const auto past = can_decode({"--log", write_log("past",
                                                     "(1.000000) vcan0 7FF#R9\n(1.000001) vcan0 "
                                                     "123#1122334455667788_5\n(1.000002) vcan0 FFF#11\n")});
    ASSERT_EQ(past.exit_code, 0) << past.err;
    EXPECT_EQ(past.out, "(1.000000) vcan0 7FF#R\n(1.000001) vcan0 123#1122334455667788\n(1.000002) vcan0 7FF#11\n");
    EXPECT_NE(past.err.find("past.log:1: 7FF#R9: '9' after 'R' (a remote frame is R, R and a length 0..8, or R8_ and "
                            "a raw DLC 9..F), as can-utils' parse_canframe reads it (and 2 more lines so)"),
              std::string::npos)
        << past.err;
    // What it refuses is an error, exit 2.
    const auto bad = can_decode({"--log", write_log("raw_dlc", "(1.000000) vcan0 123#11_9\n")});
    EXPECT_EQ(bad.exit_code, 2);
    EXPECT_NE(bad.err.find("raw_dlc.log:1: unexpected '_9' after 1 data byte"), std::string::npos) << bad.err;
}

// A path that names no regular file is one line and exit 2, for --dbc and --log alike:
// a directory, a FIFO (never waited on), a missing file, an empty name; --log - still reads
// standard input.
TEST(CanDecode, PathsThatAreNotFilesAreClearErrors) {
    const std::string dir = scratch_dir("can_decode_not_files");
    const std::string fifo = dir + "/fifo";
    ::unlink(fifo.c_str());
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    const std::string log = write_log("paths", "(1.000000) vcan0 1F0#C006E00000000000\n");
    struct Case {
        std::vector<std::string> args;
        std::string message;
    };
    const std::vector<Case> cases{
        {{"--dbc", dir, "--log", log}, dir + ": it is a directory"},
        {{"--dbc", fifo, "--log", log}, fifo + ": it is a FIFO"},
        {{"--dbc", dir + "/missing.dbc", "--log", log}, dir + "/missing.dbc"},
        {{"--log", dir}, dir + ": it is a directory"},
        {{"--log", fifo}, fifo + ": it is a FIFO"},
        {{"--log", dir + "/missing.log"}, dir + "/missing.log"},
        {{"--dbc", "", "--log", log}, "--dbc names no file"},
        {{"--log", ""}, "--log names no file"},
    };
    for (const Case& c : cases) {
        const auto r = can_decode(c.args);
        EXPECT_EQ(r.exit_code, 2) << c.message << ": " << r.out;
        EXPECT_EQ(lines(r.err).size(), 1u) << r.err;
        EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    }
    const auto in = run_process(
        {"/bin/sh", "-c", vergence_binary() + " can-decode --dbc " + dbc("motohawk.dbc") + " --log - < " + log});
    ASSERT_EQ(in.exit_code, 0) << in.err;
    EXPECT_NE(in.out.find(":: ExampleMessage("), std::string::npos);
}

// --iface naming no interface, a negative --count (repeated as typed), --count on a log.
TEST(CanDecode, InterfaceAndCountErrorsRepeatWhatWasTyped) {
    auto r = can_decode({"--iface", ""});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("--iface '' is not an interface name"), std::string::npos) << r.err;
    r = can_decode({"--iface", "a/b"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("--iface 'a/b' is not an interface name"), std::string::npos) << r.err;
    r = can_decode({"--iface", "nosuchcan0"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("nosuchcan0"), std::string::npos) << r.err;
    EXPECT_EQ(lines(r.err).size(), 1u) << r.err;
    const std::string log = write_log("count", "(1.000000) vcan0 123#00\n(2.000000) vcan0 123#01\n");
    r = can_decode({"--log", log, "--count", "-5"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("-5"), std::string::npos) << r.err;
    r = can_decode({"--log", log, "--count", "1"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, "(1.000000) vcan0 123#00\n");
    // The help says so: --count stops a log too (it said "Live: ...").
    r = can_decode({"--help"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("Stop after this many frames (of a log or live)"), std::string::npos) << r.out;
}

// Two signals of one name in a message: cantools refuses the file (its strict load), and so
// does can-decode, naming both lines, where its JSON object kept one value silently.
TEST(CanDecode, TwoSignalsOfOneNameAreRefused) {
    const std::string path = write_dbc("dup",
                                       "BO_ 5 Foo: 8 X\n SG_ Speed : 0|8@1+ (1,0) [0|0] \"\" X\n"
                                       " SG_ Speed : 8|8@1+ (1,0) [0|0] \"\" X\n");
    const auto r = can_decode({"--dbc", path, "--log", write_log("dup", "(1.000000) vcan0 005#0102\n")});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.err, "vergence: error: " + path +
                         ":3:2: signal Speed is defined twice in message Foo, first at line 2: "
                         "rename one (a decoded message has one value per name)\n");
}

// A Windows-1252 DBC (cantools' reading of DBC files) and an interface name that is not
// UTF-8: the JSON stays valid UTF-8 (it threw nlohmann's type_error 316 and aborted).
TEST(CanDecode, JsonStaysUtf8ForWindows1252DbcsAndOddInterfaceNames) {
    const std::string path = write_dbc("latin",
                                       "BO_ 5 Foo: 8 X\n SG_ S : 0|8@1+ (1,0) [0|0] \"\xb0"
                                       "C\" X\n"
                                       "VAL_ 5 S 1 \"gr\xfcn\" ;\n");
    const std::string log = write_log("latin",
                                      "(1.000000) v\xff"
                                      "can 005#01\n");
    auto r = can_decode({"--dbc", path, "--log", log, "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["labels"]["S"], "gr\xc3\xbcn");
    EXPECT_EQ(j["iface"],
              "v\xef\xbf\xbd"
              "can");  // U+FFFD for the byte that is not UTF-8
    EXPECT_NE(r.err.find("not UTF-8; read as Windows-1252"), std::string::npos) << r.err;
    r = can_decode({"--dbc", path, "--log", log});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out,
              "(1.000000) v\xff"
              "can 005#01 :: Foo(S: 'gr\xc3\xbcn' \xc2\xb0"
              "C)\n");
}

}  // namespace
}  // namespace vergence::test
