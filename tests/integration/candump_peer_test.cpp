// The candump reader against can-utils' own log2long, field by field, on the same file.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "devices/record/candump.h"
#include "tests/support/process.h"

namespace vergence::test {
namespace {

TEST(CandumpPeer, ReaderAgreesWithLog2long) {
    if (run_process({"sh", "-c", "command -v log2long"}).exit_code != 0)
        GTEST_SKIP() << "log2long (can-utils) is not installed; bootstrap.sh installs it";
    const std::string dir = scratch_dir("candump_peer");
    const std::string log =
        "(1436509052.249713) vcan0 123#DEADBEEF\n"
        "(1436509052.249714) vcan0 1F334455#11.22.33\n"
        "(1436509052.249715) vcan0 123#R\n"
        "(1436509052.249716) vcan0 7FF#R5\n"
        "(1436509052.249717) vcan0 20000080#0000000000000000\n"
        "(1436509052.249718) can1 123##1112233\n"
        "(1436509052.249719) vcan0 0AB##3000102030405060708090A0B0C0D0E0F\n"
        "(1436509052.249720) vcan0 000#\n"
        "(1436509052.249721) vcan0 00000001#0102030405060708\n";
    std::ofstream(dir + "/in.log") << log;
    const auto peer = run_process({"sh", "-c", "log2long < " + dir + "/in.log"});
    ASSERT_EQ(peer.exit_code, 0) << peer.err;
    auto ours = devices::record::parse_candump(log, "in.log");
    ASSERT_TRUE(ours) << ours.error().message;
    const auto peer_lines = lines(peer.out);
    ASSERT_EQ(peer_lines.size(), ours->entries.size());
    for (std::size_t i = 0; i < peer_lines.size(); ++i) {
        // "(1436509052.249713)  vcan0       123   [4]  DE AD BE EF   '....'"
        std::istringstream in(peer_lines[i]);
        std::string ts, iface, id, len;
        in >> ts >> iface >> id >> len;
        const auto& e = ours->entries[i];
        SCOPED_TRACE(peer_lines[i]);
        EXPECT_EQ(iface, e.interface);
        const std::uint32_t flags = e.frame.error ? 0x20000000u : 0;
        EXPECT_EQ(std::stoul(id, nullptr, 16), e.frame.id | flags);
        EXPECT_EQ(id.size() == 8, e.frame.extended || e.frame.error);
        // log2long writes FD lengths with two digits in brackets: [03]; classic ones with one.
        EXPECT_EQ(std::stoi(len.substr(1, len.size() - 2)), e.frame.len);
        EXPECT_EQ(len.size() == 4 && e.frame.fd, e.frame.fd);
        const bool remote = peer_lines[i].find("remote request") != std::string::npos;
        EXPECT_EQ(remote, e.frame.rtr);
        EXPECT_EQ(peer_lines[i].find("ERRORFRAME") != std::string::npos, e.frame.error);
        if (!remote) {
            for (std::size_t k = 0; k < e.frame.len; ++k) {
                std::string byte;
                in >> byte;
                EXPECT_EQ(std::stoul(byte, nullptr, 16), e.frame.data[k]) << "byte " << k;
            }
        }
    }
}

}  // namespace
}  // namespace vergence::test
