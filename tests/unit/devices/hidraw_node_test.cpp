// A path named where a hidraw node is expected (`--controller hid:PATH`, `hid-decode
// /dev/hidrawN`) that is not one: each kind is refused with what it is, without being read
// or waited on.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <fstream>

#include "devices/hid/hidraw_node.h"
#include "tests/support/process.h"

namespace vergence::devices::hid {
namespace {

std::string why(const std::string& path) {
    const Status s = check_hidraw_node(path);
    return s ? std::string("(accepted)") : s.error().message;
}

TEST(HidrawNode, WhatIsNotAHidrawNodeSaysWhatItIs) {
    const std::string dir = test::scratch_dir("hidraw_node_paths");
    std::ofstream(dir + "/descriptor.bin") << "05 01\n";
    ASSERT_EQ(::mkfifo((dir + "/fifo").c_str(), 0600), 0);
    EXPECT_EQ(why(dir + "/descriptor.bin"), dir + "/descriptor.bin: a regular file, not a hidraw node (/dev/hidrawN)");
    EXPECT_EQ(why(dir), dir + ": a directory, not a hidraw node (/dev/hidrawN)");
    EXPECT_EQ(why(dir + "/fifo"), dir + "/fifo: a FIFO, not a hidraw node (/dev/hidrawN)");
    EXPECT_EQ(why(dir + "/gone"), dir + "/gone: no such device (unplugged?)");
    // Another class's character device is refused by its sysfs class before it is opened
    // (opening /dev/ptmx would make a pseudo-terminal; a serial port would wait for its
    // carrier): /sys/dev/char/1:3/subsystem is the mem class, 5:2's the tty class.
    EXPECT_EQ(why("/dev/null"),
              "/dev/null: a character device of the mem class (1:3), not a hidraw node (/dev/hidrawN)");
    EXPECT_EQ(why("/dev/ptmx"),
              "/dev/ptmx: a character device of the tty class (5:2), not a hidraw node (/dev/hidrawN)");
    EXPECT_EQ(check_hidraw_node("/dev/ptmx", HidrawAccess::read).error().message, why("/dev/ptmx"));
    // query_hidraw says the same, and a FIFO does not make it wait for a writer.
    auto q = query_hidraw(dir + "/fifo");
    ASSERT_FALSE(q);
    EXPECT_NE(q.error().message.find("a FIFO, not a hidraw node"), std::string::npos) << q.error().message;
}

}  // namespace
}  // namespace vergence::devices::hid
