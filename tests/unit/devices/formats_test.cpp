// The recording formats: files as the field's tools write them parse, what we write reads
// back and writes again byte for byte, and malformed files fail with file:line.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>

#include "base/input_file.h"
#include "devices/record/candump.h"
#include "devices/record/hid_recorder.h"
#include "devices/record/session.h"
#include "devices/record/tum.h"
#include "devices/record/usb_log.h"
#include "tests/support/process.h"

namespace vergence::devices::record {
namespace {

std::string slurp(const std::string& path) { return read_input_file(path).value(); }

// A hid-recorder file as hid-tools writes it: hid-decode's comments, two devices.
constexpr const char* kHidTools = R"(# Logitech USB Receiver
# 0x05, 0x01,                    // Usage Page (Generic Desktop)        0
# 0x09, 0x02,                    // Usage (Mouse)                       2
D: 0
R: 8 05 01 09 02 a1 01 c0 00
N: Logitech USB Receiver
P: usb-0000:00:14.0-1/input0
I: 3 046d c52b
D: 1
R: 4 05 01 09 06
N: Keyboard
I: 3 046d c31c
D: 0
#  Button: 1  0  0 | # | X:	 0 | Y:    0 | Wheel:	 0
E: 000000.000000 4 01 00 00 00
D: 1
E: 000000.183949 8 00 00 04 00 00 00 00 00
D: 0
E: 000001.959698 4 00 00 fe 00
)";

TEST(HidRecorderFormat, ReadsHidToolsFilesWithSeveralDevices) {
    auto rec = parse_hid_recording(kHidTools, "mouse.hid");
    ASSERT_TRUE(rec) << rec.error().message;
    ASSERT_EQ(rec->devices.size(), 2u);
    const auto& mouse = rec->devices[0];
    EXPECT_EQ(mouse.info.name, "Logitech USB Receiver");
    EXPECT_EQ(mouse.info.phys, "usb-0000:00:14.0-1/input0");
    EXPECT_EQ(mouse.info.bus, 3);
    EXPECT_EQ(mouse.info.vendor, 0x046d);
    EXPECT_EQ(mouse.info.product, 0xc52b);
    EXPECT_EQ(mouse.descriptor.size(), 8u);
    ASSERT_EQ(mouse.events.size(), 2u);
    EXPECT_EQ(mouse.events[1].t, 1'959'698'000);
    EXPECT_EQ(mouse.events[1].data, (std::vector<std::uint8_t>{0x00, 0x00, 0xfe, 0x00}));
    ASSERT_EQ(rec->devices[1].events.size(), 1u);
    EXPECT_EQ(rec->devices[1].events[0].t, 183'949'000);
}

TEST(HidRecorderFormat, RoundTripIsByteExact) {
    const std::string dir = test::scratch_dir("hid_round_trip");
    HidDeviceInfo info;
    info.name = "Test Pad";
    info.phys = "sim";
    info.vendor = 0x1209;
    info.product = 0x0001;
    const std::vector<std::uint8_t> desc = {0x05, 0x01, 0x09, 0x05, 0xa1, 0x01, 0xc0};
    {
        auto w = HidRecorderWriter::create(dir + "/a.hid", info, desc);
        ASSERT_TRUE(w);
        ASSERT_TRUE(w->feature(std::vector<std::uint8_t>{0x02, 0x10, 0x20}));
        ASSERT_TRUE(w->event(0, std::vector<std::uint8_t>{1, 2, 3}));
        ASSERT_TRUE(w->event(1'234'567'891, std::vector<std::uint8_t>{0xff}));  // rounds down to the microsecond
    }
    auto rec = read_hid_recording(dir + "/a.hid");
    ASSERT_TRUE(rec) << rec.error().message;
    const auto& d = rec->devices.at(0);
    EXPECT_EQ(d.events.at(1).t, 1'234'567'000);
    EXPECT_EQ(d.features.at(0x02), (std::vector<std::uint8_t>{0x02, 0x10, 0x20}));
    {
        auto w = HidRecorderWriter::create(dir + "/b.hid", d.info, d.descriptor);
        ASSERT_TRUE(w);
        ASSERT_TRUE(w->feature(d.features.at(0x02)));
        for (const auto& e : d.events) ASSERT_TRUE(w->event(e.t, e.data));
    }
    EXPECT_EQ(slurp(dir + "/a.hid"), slurp(dir + "/b.hid"));
}

TEST(HidRecorderFormat, MalformedLinesNameFileAndLine) {
    const std::string head = "R: 2 05 01\nN: x\nI: 3 0001 0002\n";
    auto err = [&](const std::string& tail) {
        auto r = parse_hid_recording(head + tail, "bad.hid");
        return r ? std::string("(parsed)") : r.error().message;
    };
    EXPECT_NE(err("E: 000000.000000 3 01 02\n").find("bad.hid:4: the count says 3 bytes but 2 follow"),
              std::string::npos);
    EXPECT_NE(err("E: 000001.000000 1 01\nE: 000000.500000 1 01\n").find("bad.hid:5: time 000000.500000 is earlier"),
              std::string::npos);
    EXPECT_NE(err("X: what\n").find("bad.hid:4: unknown line type 'X:'"), std::string::npos);
    EXPECT_NE(err("E: 1.5 1 01\n").find("bad.hid:4: the time '1.5'"), std::string::npos);
    EXPECT_NE(err("E: 000000.000000 1 zz\n").find("'zz' is not a hex byte"), std::string::npos);
    auto none = parse_hid_recording("N: no descriptor\n", "empty.hid");
    ASSERT_FALSE(none);
    EXPECT_NE(none.error().message.find("no report descriptor"), std::string::npos);
}

TEST(HidRecorderFormat, ACutOffLastLineIsDroppedWithAWarning) {
    auto r = parse_hid_recording("R: 2 05 01\nE: 000000.000000 2 01 02\nE: 000000.001000 2 01", "killed.hid");
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_EQ(r->devices[0].events.size(), 1u);
    ASSERT_EQ(r->warnings.size(), 1u);
    EXPECT_NE(r->warnings[0].find("killed.hid:3"), std::string::npos);
}

TEST(CandumpFormat, EveryKindOfFrame) {
    const char* log =
        "(1436509052.249713) vcan0 123#DEADBEEF\n"
        "(1436509052.249714) vcan0 1F334455#11.22.33\n"
        "(1436509052.249715) vcan0 123#R\n"
        "(1436509052.249716) vcan0 123#R5\n"
        "(1436509052.249717) vcan0 20000080#0000000000000000\n"
        "(1436509052.249718) can1 123##1112233\n"
        "(1436509052.249719) vcan0 7FF##3"
        "00112233445566778899AABBCCDDEEFF"
        "\n"
        "(1436509052.249720123) vcan0 000#\n";
    auto r = parse_candump(log, "frames.log");
    ASSERT_TRUE(r) << r.error().message;
    const auto& e = r->entries;
    ASSERT_EQ(e.size(), 8u);
    EXPECT_EQ(e[0].t, 1436509052249713000);
    EXPECT_EQ(e[0].frame.id, 0x123u);
    EXPECT_FALSE(e[0].frame.extended);
    EXPECT_EQ(e[0].frame.len, 4);
    EXPECT_EQ(e[0].frame.data[3], 0xEF);
    EXPECT_TRUE(e[1].frame.extended);
    EXPECT_EQ(e[1].frame.id, 0x1F334455u);
    EXPECT_EQ(e[1].frame.len, 3);
    EXPECT_TRUE(e[2].frame.rtr);
    EXPECT_EQ(e[2].frame.len, 0);
    EXPECT_EQ(e[3].frame.len, 5);
    EXPECT_TRUE(e[4].frame.error);
    EXPECT_EQ(e[4].frame.id, 0x80u);
    EXPECT_TRUE(e[5].frame.fd);
    EXPECT_TRUE(e[5].frame.brs);
    EXPECT_FALSE(e[5].frame.esi);
    EXPECT_EQ(e[5].interface, "can1");
    EXPECT_TRUE(e[6].frame.brs && e[6].frame.esi);
    EXPECT_EQ(e[6].frame.len, 16);
    EXPECT_EQ(e[7].t, 1436509052249720123);  // nine decimals
    EXPECT_EQ(e[7].frame.len, 0);
}

TEST(CandumpFormat, RoundTripIsByteExact) {
    const std::string dir = test::scratch_dir("candump_round_trip");
    const char* log =
        "(0000000000.000000) vcan0 123#DEADBEEF\n"
        "(0000000000.001000) vcan0 1F334455#112233\n"
        "(0000000000.002000) vcan0 123#R5\n"
        "(0000000000.003000) vcan0 20000080#0000000000000000\n"
        "(0000000001.500000) vcan0 456##5"
        "0001020304050607"
        "08090A0B0C0D0E0F\n"
        "(0000000001.600000) vcan0 7FF#R8_9\n"
        "(0000000001.700000) vcan0 123#1122334455667788_F\n";
    auto r = parse_candump(log, "in.log");
    ASSERT_TRUE(r) << r.error().message;
    {
        auto w = CandumpWriter::create(dir + "/out.log");
        ASSERT_TRUE(w);
        for (const auto& e : r->entries) ASSERT_TRUE(w->write(e.t, e.interface, e.frame));
    }
    EXPECT_EQ(slurp(dir + "/out.log"), log);
}

TEST(CandumpFormat, MalformedLines) {
    auto err = [](const char* l) {
        auto r = parse_candump(l, "bad.log");
        return r ? std::string("(parsed)") : r.error().message;
    };
    EXPECT_NE(err("(1.5) vcan0 123#00\n").find("bad.log:1: the timestamp '1.5'"), std::string::npos);
    EXPECT_NE(err("(1.500000) vcan0 12#00\n").find("neither 3 hex digits"), std::string::npos);
    EXPECT_NE(err("(1.500000) vcan0 123#0011223\n").find("'3': a data byte is two hex digits"), std::string::npos);
    EXPECT_NE(err("(2.000000) vcan0 123#00\n(1.000000) vcan0 123#00\n").find("bad.log:2: time goes backwards"),
              std::string::npos);
    EXPECT_NE(err("vcan0 123#00\n").find("expected '(<seconds>)"), std::string::npos);
}

// Every form can-utils' parse_canframe (lib.c) reads, with the frame it makes of it: an
// optional raw DLC after 8 bytes or after R8, the length of a remote frame, the flag bits of
// an 8-digit id (EFF implied, RTR a remote frame, ERR an error frame), any FD flags nibble and
// any FD length up to 64, '.' before any byte and after the last, either case.
TEST(CandumpFormat, EveryFormParseCanframeAccepts) {
    auto one = [](const char* text) {
        auto f = parse_can_frame(text);
        EXPECT_TRUE(f) << text << ": " << f.error().message;
        return f ? *f : CanFrame{};
    };
    CanFrame f = one("7FF#R8_9");
    EXPECT_TRUE(f.rtr);
    EXPECT_EQ(f.id, 0x7FFu);
    EXPECT_EQ(f.len, 8);
    EXPECT_EQ(f.len8_dlc, 9);
    f = one("123#r8_f");
    EXPECT_TRUE(f.rtr);
    EXPECT_EQ(f.len8_dlc, 15);
    f = one("123#R0");
    EXPECT_TRUE(f.rtr);
    EXPECT_EQ(f.len, 0);
    f = one("123#1122334455667788_9");
    EXPECT_FALSE(f.rtr);
    EXPECT_EQ(f.len, 8);
    EXPECT_EQ(f.len8_dlc, 9);
    EXPECT_EQ(f.data[7], 0x88);
    f = one("123#11.22.33.44.55.66.77.88_A");
    EXPECT_EQ(f.len, 8);
    EXPECT_EQ(f.len8_dlc, 10);
    f = one("123#.de.ad.");
    EXPECT_EQ(f.len, 2);
    EXPECT_EQ(f.data[0], 0xDE);
    EXPECT_EQ(f.data[1], 0xAD);
    f = one("123#");
    EXPECT_EQ(f.len, 0);
    f = one("80000123#11");  // CAN_EFF_FLAG written out
    EXPECT_TRUE(f.extended);
    EXPECT_EQ(f.id, 0x123u);
    f = one("40000123#");  // CAN_RTR_FLAG in the id: a remote frame of length 0
    EXPECT_TRUE(f.rtr && f.extended);
    EXPECT_EQ(f.len, 0);
    f = one("40000123#R2");
    EXPECT_TRUE(f.rtr);
    EXPECT_EQ(f.len, 2);
    f = one("A0000080#0000000000000000");  // CAN_ERR_FLAG with CAN_EFF_FLAG: an error frame
    EXPECT_TRUE(f.error);
    EXPECT_EQ(f.id, 0x80u);
    f = one("20000080#R");
    EXPECT_TRUE(f.error && f.rtr);
    f = one("123##0");
    EXPECT_TRUE(f.fd);
    EXPECT_EQ(f.len, 0);
    EXPECT_FALSE(f.brs || f.esi || f.fd_flag8);
    f = one("123##5112233");  // BRS and FDF
    EXPECT_TRUE(f.brs);
    EXPECT_FALSE(f.esi);
    EXPECT_EQ(f.len, 3);
    f = one("123##8AA");  // bit 8 of the nibble, undefined in linux/can.h, is kept
    EXPECT_TRUE(f.fd_flag8);
    f = one("123##1.11.22.33.44.55.66.77.88.99");  // FD lengths need not be DLC lengths
    EXPECT_EQ(f.len, 9);
    EXPECT_EQ(f.data[8], 0x99);
}

// Written back as sprint_canframe writes each (lib.c, by hand): upper case, no separators, a
// remote frame's length only when not 0, the FD nibble with CANFD_FDF (4) set, the id's flag
// bits only for error frames.
TEST(CandumpFormat, WrittenBackAsSprintCanframeWritesIt) {
    const std::pair<const char*, const char*> cases[] = {
        {"7FF#R8_9", "7FF#R8_9"},
        {"123#r3", "123#R3"},
        {"123#R0", "123#R"},
        {"123#R8_f", "123#R8_F"},
        {"123#11.22.33.44.55.66.77.88_a", "123#1122334455667788_A"},
        {"123#deadbeef", "123#DEADBEEF"},
        {"123#.11.22.", "123#1122"},
        {"1F334455#11.22.33", "1F334455#112233"},
        {"80000123#11", "00000123#11"},
        {"40000123#", "00000123#R"},
        {"A0000080#00", "20000080#00"},
        {"20000080#R", "20000080#R"},
        {"123##0", "123##4"},
        {"123##1112233", "123##5112233"},
        {"123##3.AA", "123##7AA"},
        {"123##8AA", "123##CAA"},
        {"123##F", "123##F"},
    };
    for (const auto& [in, out] : cases) {
        auto f = parse_can_frame(in);
        ASSERT_TRUE(f) << in << ": " << f.error().message;
        EXPECT_EQ(format_can_frame(*f), out) << in;
        auto again = parse_can_frame(out);
        ASSERT_TRUE(again) << out;
        EXPECT_TRUE(*again == *f) << out;
    }
}

// What parse_canframe (lib.c) reads by reading past a part of the text is read as it reads
// it, worked out from its code by hand: a remote frame is 'R' and one digit 0..8 (8 may take
// '_' and 9..F), anything after is not read; a data frame stops after 8 bytes (64 in FD), a
// raw DLC only right after the 8th; an 11-bit id keeps its low 11 bits where it goes out
// (CAN_SFF_MASK), an RTR flag makes data a remote length, and CAN FD drops it.
TEST(CandumpFormat, WhatParseCanframeReadsPastAPartIsReadAsItReadsIt) {
    struct Case {
        std::string text;
        std::uint32_t id;
        bool rtr, fd;
        int len, len8_dlc;
        const char* said;  // part of what `ignored` says
    };
    const Case cases[] = {
        {"123#R9", 0x123, true, false, 0, 0, "'9' after 'R'"},
        {"123#RF", 0x123, true, false, 0, 0, "'F' after 'R'"},
        {"123#Rhello", 0x123, true, false, 0, 0, "'hello' after 'R'"},
        {"123#R5x", 0x123, true, false, 5, 0, "'x' after 'R5'"},
        {"123#R8_5", 0x123, true, false, 8, 0, "'_5' after 'R8'"},
        {"123#R8_9x", 0x123, true, false, 8, 9, "'x' after 'R8_9'"},
        {"123#1122334455667788_5", 0x123, false, false, 8, 0, "'_5' after 8 data bytes"},
        {"123#1122334455667788_", 0x123, false, false, 8, 0, "'_' after 8 data bytes"},
        {"123#1122334455667788x", 0x123, false, false, 8, 0, "'x' after 8 data bytes"},
        {"123#1122334455667788_9x", 0x123, false, false, 8, 9, "'x' after 8 data bytes"},
        {"123#11.22.33.44.55.66.77.88._9", 0x123, false, false, 8, 0, "'._9' after 8 data bytes"},
        {"123#112233445566778899", 0x123, false, false, 8, 0, "'99' after 8 data bytes"},
        {"123##1" + std::string(130, '0'), 0x123, false, true, 64, 0, "'00' after 64 data bytes"},
        {"FFF#11", 0x7FF, false, false, 1, 0, "the 11-bit id FFF is above 7FF: read as 7FF"},
        {"800#11", 0x000, false, false, 1, 0, "the 11-bit id 800 is above 7FF: read as 000"},
        {"40000123#11", 0x123, true, false, 1, 0, "a remote frame of length 1 (written <id>#R1)"},
        {"40000123#1122334455667788_9", 0x123, true, false, 8, 9, "a remote frame of length 8"},
        {"40000123##0", 0x123, false, true, 0, 0, "the RTR flag (40000000) of the id: CAN FD has no remote frames"},
    };
    for (const Case& c : cases) {
        std::string ignored;
        auto f = parse_can_frame(c.text, &ignored);
        ASSERT_TRUE(f) << c.text << ": " << f.error().message;
        EXPECT_EQ(f->id, c.id) << c.text;
        EXPECT_EQ(f->rtr, c.rtr) << c.text;
        EXPECT_EQ(f->fd, c.fd) << c.text;
        EXPECT_EQ(f->len, c.len) << c.text;
        EXPECT_EQ(f->len8_dlc, c.len8_dlc) << c.text;
        EXPECT_NE(ignored.find(c.said), std::string::npos) << c.text << ": " << ignored;
        if (c.rtr) {
            EXPECT_EQ(f->data[0], 0) << c.text;  // a remote frame carries no data
        }
    }
    // The forms themselves read nothing past: a lone '.' after the last of 8 bytes is one.
    for (const char* exact : {"123#11.22.33.44.55.66.77.88.", "123#1122334455667788_9", "7FF#R8_9", "123#R"}) {
        std::string ignored = "(unset)";
        ASSERT_TRUE(parse_can_frame(exact, &ignored)) << exact;
        EXPECT_EQ(ignored, "") << exact;
    }
}

// A log says once which lines were read past a part, naming the first.
TEST(CandumpFormat, ALogSaysOnceWhatWasReadPast) {
    auto r = parse_candump(
        "(1.000000) vcan0 123#11\n(1.000001) vcan0 123#1122334455667788_5\n"
        "(1.000002) vcan0 123#R9\n(1.000003) vcan0 FFF#11\n",
        "in.log");
    ASSERT_TRUE(r) << r.error().message;
    ASSERT_EQ(r->entries.size(), 4u);
    ASSERT_EQ(r->warnings.size(), 1u);
    EXPECT_EQ(r->warnings[0],
              "in.log:2: 123#1122334455667788_5: '_5' after 8 data bytes (a classic frame holds 8, then "
              "'_' and a raw DLC 9..F), as can-utils' parse_canframe reads it (and 2 more lines so)");
}

// What parse_canframe refuses (it returns 0: canplayer and log2long stop there) is an error
// that says what was expected.
TEST(CandumpFormat, WhatParseCanframeRefusesIsAnErrorSayingWhatIsExpected) {
    const std::pair<std::string, const char*> cases[] = {
        {"123#11_9", "a raw DLC, '_' and 9..F, follows only 8 bytes"},
        {"123#1122x", "unexpected 'x' after 2 data bytes: expected pairs of hex digits"},
        {"123#11..22", "unexpected '.22' after 1 data byte: expected pairs of hex digits"},
        {"123#0011223", "'3': a data byte is two hex digits"},
        {"123##5AAx", "unexpected 'x' after 1 data byte"},
        {"123##", "flags digit after '##'"},
        {"12#00", "neither 3 hex digits"},
        {"12345#00", "5 digits are a CAN XL frame, which Vergence does not read"},
        {"123DEADBEEF", "has no '#' between id and data: expected <id>#<data>"},
    };
    for (const auto& [text, part] : cases) {
        auto f = parse_can_frame(text);
        ASSERT_FALSE(f) << text;
        EXPECT_NE(f.error().message.find(part), std::string::npos) << text << ": " << f.error().message;
    }
}

// A last line without a line end, as the TUM reader takes it (text_lines.h): in a recorded
// session's stream it was being written when the recording was cut, and what is left may
// still parse ('123#1122' cut from '123#11223344'): dropped. A log from another tool keeps it
// with a warning that the frame may be incomplete.
TEST(CandumpFormat, ACutLastLineOfARecordedStreamIsDroppedWithAWarning) {
    const std::string log = "(1.000000) vcan0 123#11223344\n(2.000000) vcan0 123#1122";
    auto rec = parse_candump(log, "wheel.log", true);
    ASSERT_TRUE(rec) << rec.error().message;
    EXPECT_EQ(rec->entries.size(), 1u);
    ASSERT_EQ(rec->warnings.size(), 1u);
    EXPECT_EQ(rec->warnings[0],
              "wheel.log:2: no newline after the last record (the last line is cut short; it was dropped)");
    auto other = parse_candump(log, "drive.log");
    ASSERT_TRUE(other) << other.error().message;
    ASSERT_EQ(other->entries.size(), 2u);
    EXPECT_EQ(other->entries[1].frame.len, 2);
    ASSERT_EQ(other->warnings.size(), 1u);
    EXPECT_EQ(other->warnings[0],
              "drive.log:2: the last line has no line end; if the file was cut off there, its frame may be incomplete");
    EXPECT_TRUE(parse_candump(log + "\n", "wheel.log", true)->warnings.empty());
}

// Found by fuzz_tum: seconds times 1e9 overflowed; signs inside the number were taken.
TEST(TumFormat, TimesOutOfRangeOrMalformedAreErrors) {
    for (const char* t : {"144444441000000", "9000000001", "1.-5", "--5", "1e300"}) {
        auto r = record::parse_tum(std::string(t) + " 0 0 0 0 0 0 1\n", "t.tum");
        ASSERT_FALSE(r) << t;
        EXPECT_NE(r.error().message.find("is not a time in seconds"), std::string::npos) << r.error().message;
    }
    auto ok = record::parse_tum("9000000000 0 0 0 0 0 0 1\n", "t.tum");
    ASSERT_TRUE(ok) << ok.error().message;
    EXPECT_EQ(ok->poses[0].time, 9'000'000'000LL * 1'000'000'000LL);
}

TEST(TumFormat, NumbersReadBackExactlyAndVelocitiesFromTheSidecar) {
    const std::string dir = test::scratch_dir("tum_round_trip");
    Pose p;
    p.position = {0.1, -2.0 / 3.0, 1e-17};
    p.orientation = glm::normalize(glm::dquat(0.9, 0.1, -0.3, 0.2));
    p.linear_velocity = {1.0 / 7, 0, -5};
    p.angular_velocity = {0, 3.14159, 0};
    p.validity = kPoseAllValid;
    {
        auto w = TumWriter::create(dir + "/a.tum", dir + "/a.velocity");
        ASSERT_TRUE(w);
        ASSERT_TRUE(w->write(0, p));
        ASSERT_TRUE(w->write(1'000'000'001, p));
    }
    auto tr = read_tum(dir + "/a.tum", dir + "/a.velocity");
    ASSERT_TRUE(tr) << tr.error().message;
    ASSERT_EQ(tr->poses.size(), 2u);
    const Pose& q = tr->poses[1].pose;
    EXPECT_EQ(tr->poses[1].time, 1'000'000'001);
    EXPECT_EQ(q.position, p.position);  // bit for bit
    EXPECT_EQ(q.orientation, p.orientation);
    EXPECT_EQ(q.linear_velocity, p.linear_velocity);
    EXPECT_EQ(q.angular_velocity, p.angular_velocity);
    EXPECT_EQ(q.validity, kPoseAllValid);
    // The TUM file alone is the benchmark's 8 columns: no velocities.
    auto plain = read_tum(dir + "/a.tum", std::nullopt);
    ASSERT_TRUE(plain);
    EXPECT_EQ(plain->poses[0].pose.validity, kPositionValid | kOrientationValid);
    auto bad = parse_tum("0.0 1 2 3 0 0 0\n", "short.tum");
    ASSERT_FALSE(bad);
    EXPECT_NE(bad.error().message.find("short.tum:1: expected 8 numbers"), std::string::npos);
    auto denorm = parse_tum("0.0 1 2 3 0 0 0 2\n", "q.tum");
    ASSERT_FALSE(denorm);
    EXPECT_NE(denorm.error().message.find("quaternion's length is 2"), std::string::npos);
}

// A recorded stream ends every record with a newline. A last line without one was being
// written when the recording was cut short: dropped with a warning, even when what is left
// of it still parses (here qw lost its last digits: 0.9997 of 0.99970003, still within the
// length check's 1e-3, and a velocity validity 15 cut to 1).
TEST(TumFormat, ACutLastLineOfARecordedStreamIsDroppedWithAWarning) {
    const std::string poses =
        "0.000000000 0 0 0.65 0 0 0 1\n0.001000000 0 0 0.65 0 0.0244913 0 0.99970003\n"
        "0.002000000 0 0 0.65 0 0.0244913 0 0.9997";
    auto rec = parse_tum(poses, "head.tum", true);
    ASSERT_TRUE(rec) << rec.error().message;
    EXPECT_EQ(rec->poses.size(), 2u);
    ASSERT_EQ(rec->warnings.size(), 1u);
    EXPECT_EQ(rec->warnings[0],
              "head.tum:3: no newline after the last record (the last line is cut short; it was dropped)");
    // A trajectory from another tool keeps a last line without a newline, as evo reads it,
    // and says it may be cut, as the hid-recorder reader does.
    auto other = parse_tum(poses, "path.tum");
    ASSERT_TRUE(other) << other.error().message;
    EXPECT_EQ(other->poses.size(), 3u);
    ASSERT_EQ(other->warnings.size(), 1u);
    EXPECT_EQ(other->warnings[0],
              "path.tum:3: the last line has no line end; if the file was cut off there, its last "
              "number may be incomplete");
    EXPECT_TRUE(parse_tum(poses + "\n", "path.tum")->warnings.empty());
    // But a last line that does not parse is dropped with the same warning either way.
    auto cut = parse_tum("0 0 0 0.65 0 0 0 1\n0.001 0 0", "path.tum");
    ASSERT_TRUE(cut) << cut.error().message;
    EXPECT_EQ(cut->poses.size(), 1u);
    ASSERT_EQ(cut->warnings.size(), 1u);
    EXPECT_NE(cut->warnings[0].find("path.tum:2: expected 8 numbers"), std::string::npos) << cut->warnings[0];
    EXPECT_NE(cut->warnings[0].find("(the last line is cut short; it was dropped)"), std::string::npos);

    auto tr = parse_tum("0.000000000 0 0 0.65 0 0 0 1\n0.001000000 0 0 0.65 0 0 0 1\n", "head.tum", true);
    ASSERT_TRUE(tr);
    ASSERT_TRUE(
        parse_tum_velocities("0.000000000 0 0 0 0 0 0 15\n0.001000000 0 0 0 0 0 0 1", "head.velocity", *tr, true));
    // The velocity's cut line went, and its pose with it (cut short between the two files).
    ASSERT_EQ(tr->poses.size(), 1u);
    EXPECT_EQ(tr->poses[0].pose.validity, kPoseAllValid);
    ASSERT_EQ(tr->warnings.size(), 2u);
    EXPECT_EQ(tr->warnings[0],
              "head.velocity:2: no newline after the last record (the last line is cut short; it was dropped)");
    EXPECT_NE(tr->warnings[1].find("head.tum:2: the last pose has no velocity in head.velocity"), std::string::npos)
        << tr->warnings[1];
}

// The sidecar holds one line per pose, at the pose's time: any other agreement is an error
// naming the files and lines (it used to pass, and the replay check failed at frame 0).
TEST(TumFormat, ASidecarThatDisagreesWithItsPosesIsAnErrorNamingTheLines) {
    const std::string poses =
        "# timestamp tx ty tz qx qy qz qw\n0.000000000 0 0 0.65 0 0 0 1\n"
        "0.001000000 0 0 0.65 0 0 0 1\n0.002000000 0 0 0.65 0 0 0 1\n";
    auto err = [&](const std::string& velocities, bool cut_short = false) {
        auto tr = parse_tum(poses, "head.tum", true);
        if (!tr) return "(poses: " + tr.error().message + ")";
        const Status s = parse_tum_velocities(velocities, "head.velocity", *tr, cut_short);
        return s ? std::string("(read)") : s.error().message;
    };
    const std::string header = "# timestamp vx vy vz wx wy wz validity\n";
    const std::string v0 = "0.000000000 0 0 0 0 0 0 15\n", v1 = "0.001000000 0 0 0 0 0 0 15\n",
                      v2 = "0.002000000 0 0 0 0 0 0 15\n";
    EXPECT_EQ(err(header + v0 + v1 + v2), "(read)");
    // Shorter than its poses.
    EXPECT_EQ(err(header + v0 + v1),
              "head.velocity:3: ends after 2 velocities, but head.tum has 3 poses (pose 3 at "
              "head.tum:4, 0.002000000 s has none); the sidecar holds one line per pose: record "
              "the session again");
    // Empty.
    EXPECT_EQ(err(header),
              "head.velocity: holds no velocities, but head.tum has 3 poses (pose 1 at head.tum:2, "
              "0.000000000 s has none); the sidecar holds one line per pose: record the session again");
    // At other times.
    EXPECT_EQ(err(header + v0 + "0.001500000 0 0 0 0 0 0 15\n" + v2),
              "head.velocity:3: time 0.001500000 s is not the time of pose 2 (head.tum:3, 0.001000000 s); the sidecar "
              "holds one line per pose, at its time");
    // A pose skipped.
    EXPECT_NE(err(header + v0 + v2).find("head.velocity:3: time 0.002000000 s is not the time of pose 2"),
              std::string::npos);
    // Longer.
    EXPECT_EQ(err(header + v0 + v1 + v2 + "0.003000000 0 0 0 0 0 0 15\n"),
              "head.velocity:5: a velocity at 0.003000000 s after the last pose (head.tum:4, 0.002000000 s); the "
              "sidecar holds one line per pose");
    // A recording cut short may miss its last pose's velocity, and only that one.
    EXPECT_EQ(err(header + v0 + v1, true), "(read)");
    EXPECT_NE(err(header + v0, true).find("head.velocity:2: ends after 1 velocities"), std::string::npos);
}

TEST(UsbLogFormat, RoundTripIsByteExact) {
    const std::string dir = test::scratch_dir("usb_round_trip");
    UsbDeviceInfo info;
    info.vendor = 0x045e;
    info.product = 0x028e;
    info.interface_class = 0xff;
    info.interface_subclass = 0x5d;
    info.interface_protocol = 0x01;
    info.name = "Xbox 360 Controller";
    UsbTransfer in;
    in.type = UsbTransferType::interrupt;
    in.endpoint = 0x81;
    in.length = 32;
    UsbTransfer out;
    out.type = UsbTransferType::interrupt;
    out.endpoint = 0x02;
    out.data = {0x01, 0x03, 0x06};
    UsbTransfer ctl;
    ctl.type = UsbTransferType::control;
    ctl.setup = {0xc1, 0x01, 0x0100, 0x0000, 20};
    {
        auto w = UsbLogWriter::create(dir + "/a.usb", info);
        ASSERT_TRUE(w);
        ASSERT_TRUE(w->submitted(1000, 1, in));
        ASSERT_TRUE(w->submitted(2000, 2, out));
        ASSERT_TRUE(w->submitted(2500, 3, ctl));
        ASSERT_TRUE(w->completed(3000, {2, 0, UsbStatus::completed, {}}));
        ASSERT_TRUE(w->completed(8000, {1, 0, UsbStatus::completed, {0x00, 0x14, 0x10}}));
    }
    auto log = read_usb_log(dir + "/a.usb");
    ASSERT_TRUE(log) << log.error().message;
    EXPECT_EQ(log->info.name, "Xbox 360 Controller");
    EXPECT_EQ(log->info.interface_subclass, 0x5d);
    ASSERT_EQ(log->entries.size(), 5u);
    const auto& c = std::get<UsbSubmitEntry>(log->entries[2]);
    EXPECT_EQ(c.transfer.setup, ctl.setup);
    {
        auto w = UsbLogWriter::create(dir + "/b.usb", log->info);
        ASSERT_TRUE(w);
        for (const auto& e : log->entries) {
            if (const auto* s = std::get_if<UsbSubmitEntry>(&e)) ASSERT_TRUE(w->submitted(s->t, s->id, s->transfer));
            else {
                const auto& x = std::get<UsbCompleteEntry>(e);
                ASSERT_TRUE(w->completed(x.t, {x.id, 0, x.status, x.data}));
            }
        }
    }
    EXPECT_EQ(slurp(dir + "/a.usb"), slurp(dir + "/b.usb"));
    auto bad = parse_usb_log("S: 0.0 1 interrupt 02 3 01 02\n", "bad.usb");
    ASSERT_FALSE(bad);
    EXPECT_NE(bad.error().message.find("bad.usb:1: the length and bytes do not agree"), std::string::npos);
}

// USB descriptors' idVendor and idProduct are 16 bits, bInterfaceClass, SubClass and Protocol
// 8 (USB 2.0, 9.6.1, 9.6.5): 1045e used to wrap to 045e.
TEST(UsbLogFormat, DeviceFieldsOutsideTheirBitsAreErrors) {
    for (const char* d :
         {"D: 1045e 028e ff 5d 01 Pad\n", "D: 045e 10000 ff 5d 01 Pad\n", "D: 045e 028e 100 5d 01 Pad\n",
          "D: 045e 028e ff 1ff 01 Pad\n", "D: 045e 028e ff 5d 101 Pad\n"}) {
        auto r = parse_usb_log(d, "big.usb");
        ASSERT_FALSE(r) << d;
        EXPECT_NE(r.error().message.find("big.usb:1: 'D: "), std::string::npos) << r.error().message;
        EXPECT_NE(r.error().message.find("the vendor and product are 0..ffff, the class, subclass and protocol 0..ff"),
                  std::string::npos)
            << r.error().message;
    }
    auto ok = parse_usb_log("D: ffff ffff ff ff ff Pad\n", "edge.usb");
    ASSERT_TRUE(ok) << ok.error().message;
    EXPECT_EQ(ok->info.vendor, 0xffff);
    EXPECT_EQ(ok->info.interface_protocol, 0xff);
}

// A cut last line as the TUM and candump readers take it: a completion that lost its last
// byte pair still parses when the count was cut too ('C: 0.003000000 1 completed 2 00 14'
// cut to '... completed 1 00'); in a recorded stream it is dropped.
TEST(UsbLogFormat, ACutLastLineOfARecordedStreamIsDroppedWithAWarning) {
    const std::string log =
        "D: 045e 028e ff 5d 01 Pad\nS: 0.001000000 1 interrupt 81 32\nC: 0.003000000 1 completed 1 00";
    auto rec = parse_usb_log(log, "pad.usb", true);
    ASSERT_TRUE(rec) << rec.error().message;
    EXPECT_EQ(rec->entries.size(), 1u);
    ASSERT_EQ(rec->warnings.size(), 1u);
    EXPECT_EQ(rec->warnings[0],
              "pad.usb:3: no newline after the last record (the last line is cut short; it was dropped)");
    auto other = parse_usb_log(log, "pad.usb");
    ASSERT_TRUE(other) << other.error().message;
    EXPECT_EQ(other->entries.size(), 2u);
    ASSERT_EQ(other->warnings.size(), 1u);
    EXPECT_EQ(
        other->warnings[0],
        "pad.usb:3: the last line has no line end; if the file was cut off there, its last field may be incomplete");
}

TEST(SessionManifest, ClearErrors) {
    const std::string dir = test::scratch_dir("session_errors");
    auto write = [&](const std::string& text) {
        std::FILE* f = std::fopen((dir + "/session.json").c_str(), "w");
        std::fputs(text.c_str(), f);
        std::fclose(f);
    };
    auto err = [&]() {
        auto s = read_session(dir);
        return s ? std::string("(read)") : s.error().message;
    };
    write("{\"version\": 1,\n \"devices\": [\n");
    EXPECT_NE(err().find("session.json:3:1: not valid JSON"), std::string::npos) << err();
    write(R"({"version": 1, "devices": [{"id": "a", "kind": "telepathy", "stream": "a.x"}]})");
    EXPECT_NE(err().find("device 0 (\"a\"): unknown kind 'telepathy'"), std::string::npos) << err();
    write(R"({"version": 1, "devices": [{"id": "a", "kind": "hid", "stream": "a.hid"}]})");
    EXPECT_NE(err().find("its stream a.hid is missing"), std::string::npos) << err();
    std::FILE* f = std::fopen((dir + "/a.hid").c_str(), "w");
    std::fclose(f);
    write(R"({"version": 1, "devices": [{"id": "a", "kind": "hid", "stream": "a.hid"},
                                       {"id": "a", "kind": "hid", "stream": "a.hid"}]})");
    EXPECT_NE(err().find("the id is used twice"), std::string::npos) << err();
    write(R"({"version": 7, "devices": []})");
    EXPECT_NE(err().find("version 7"), std::string::npos) << err();
}

// Every field of session.json is checked for its type and range before use, naming the
// field; nesting is checked before the parse (a deep file overflowed the parser's stack).
TEST(SessionManifest, EveryFieldIsCheckedForItsTypeAndRange) {
    const std::string dir = test::scratch_dir("session_fields");
    std::FILE* f = std::fopen((dir + "/a.hid").c_str(), "w");
    std::fclose(f);
    auto err = [&](const std::string& text) {
        std::FILE* out = std::fopen((dir + "/session.json").c_str(), "w");
        std::fputs(text.c_str(), out);
        std::fclose(out);
        auto s = read_session(dir);
        return s ? std::string("(read)") : s.error().message;
    };
    const std::string path = dir + "/session.json: ";
    auto top = [&](const std::string& fields) { return err("{\"version\": 1, " + fields + "\"devices\": []}"); };
    EXPECT_EQ(top(""), "(read)");
    EXPECT_EQ(top(R"("duration_s": -1, )"), path + "\"duration_s\" is -1; expected a number from 0 to 9e+09 s");
    EXPECT_EQ(top(R"("duration_s": 1e300, )"), path + "\"duration_s\" is 1e+300; expected a number from 0 to 9e+09 s");
    EXPECT_EQ(top(R"("duration_s": "2", )"), path + "\"duration_s\" is \"2\"; expected a number from 0 to 9e+09 s");
    EXPECT_NE(top(R"("duration_s": 1e400, )").find(path + "not valid JSON"), std::string::npos);
    EXPECT_EQ(top(R"("frames": 2.5, )"),
              path + "\"frames\" is 2.5; expected a whole number from 0 to 9223372036854775807");
    EXPECT_EQ(top(R"("frames": -3, )"),
              path + "\"frames\" is -3; expected a whole number from 0 to 9223372036854775807");
    EXPECT_EQ(top(R"("demo": ["demo", 3], )"), path + "\"demo\" is [\"demo\",3]; expected a list of strings");
    EXPECT_EQ(
        top(R"("clock_base_ns": 18446744073709551615, )"),
        path + "\"clock_base_ns\" is 18446744073709551615; expected a whole number from 0 to 9223372036854775807");
    EXPECT_EQ(top(R"("format": "vergence-expected", )"),
              path + "\"format\" is \"vergence-expected\", not \"vergence-session\": not a recorded session");
    // 1.5 used to read as version 1.
    EXPECT_EQ(err(R"({"version": 1.5, "devices": []})"),
              path + "\"version\" is 1.5; expected a whole number from 0 to 1000000");
    EXPECT_EQ(err(R"({"devices": []})"), path + "no \"version\"; a session written by vergence record has one");
    auto device = [&](const std::string& fields) {
        return err(R"({"version": 1, "devices": [{"id": "pad", "kind": "hid", "stream": "a.hid", )" + fields + "}]}");
    };
    EXPECT_EQ(device(R"("vendor": 4617)"), "(read)");
    // 70000 and -1 used to wrap to 4464 and 65535.
    EXPECT_EQ(device(R"("vendor": 70000)"),
              path + "device 0 (\"pad\"): \"vendor\" is 70000; expected a whole number from 0 to 65535");
    EXPECT_EQ(device(R"("product": -1)"),
              path + "device 0 (\"pad\"): \"product\" is -1; expected a whole number from 0 to 65535");
    EXPECT_EQ(device(R"("interface_number": 256)"),
              path + "device 0 (\"pad\"): \"interface_number\" is 256; expected a whole number from 0 to 255");
    EXPECT_EQ(device(R"("name": 5)"), path + "device 0 (\"pad\"): \"name\" is 5; expected a string");
    EXPECT_EQ(err(R"({"version": 1, "devices": [{"id": 7}]})"), path + "device 0: \"id\" is 7; expected a string");
    EXPECT_EQ(device(R"("velocities": "../x")"),
              path + "device 0 (\"pad\"): \"velocities\" must name a file in the session folder");
    // 100,000 nested arrays: an error before the parse, at the first level too deep.
    const std::string deep =
        "{\"version\": 1, \"devices\": " + std::string(100'000, '[') + std::string(100'000, ']') + "}";
    EXPECT_EQ(err(deep), dir + "/session.json:1:282: JSON nested deeper than 256 levels");
}

// A finished recording writes its end: the last frame's display time and the frames run.
TEST(SessionManifest, TheEndIsWrittenAndReadBack) {
    const std::string dir = test::scratch_dir("session_end");
    Session s;
    s.software = "vergence test";
    EXPECT_FALSE(s.finished());
    s.duration_s = 211 / 90.0;
    s.frames = 211;
    ASSERT_TRUE(write_session(dir, s));
    auto r = read_session(dir);
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_EQ(r->frames, 211);
    EXPECT_EQ(r->duration_s, 211 / 90.0);
    EXPECT_TRUE(r->finished());
}

}  // namespace
}  // namespace vergence::devices::record
