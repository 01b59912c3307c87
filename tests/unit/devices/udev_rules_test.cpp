// udev/70-vergence.rules: its generic-class rule runs `od` on the device's report
// descriptor and matches the output with a glob, as udev matches RESULT (fnmatch). Here the
// same command runs on the corpus descriptors and the rule's own pattern is applied: the
// joystick, gamepad and multi-axis descriptors match, a keyboard and a vendor device do not.
// Also: the rule file tags the supported devices, and the message for a node we may not
// open names it.
#include <gtest/gtest.h>

#include <fnmatch.h>

#include <fstream>
#include <iterator>
#include <regex>

#include "devices/hid/descriptor_file.h"
#include "devices/hid/hidraw_node.h"
#include "tests/support/process.h"

namespace vergence::devices::hid {
namespace {

std::string rules() {
    std::ifstream in(test::source_dir() + "/udev/70-vergence.rules");
    return {std::istreambuf_iterator<char>(in), {}};
}

TEST(UdevRules, TheGenericRuleMatchesControllersByTheirDescriptor) {
    const std::string text = rules();
    std::smatch m;
    ASSERT_TRUE(std::regex_search(text, m, std::regex(R"re(PROGRAM="/bin/sh -c '([^']*)'", RESULT=="([^"]*)")re")));
    std::string command = m[1];
    const std::string pattern = m[2];
    const auto at = command.find("/sys%p/device/report_descriptor");
    ASSERT_NE(at, std::string::npos) << command;
    const std::string dir = test::scratch_dir("udev_rules");
    auto result_for = [&](const std::string& name) {
        // The binary descriptor, where sysfs would have it.
        const auto bytes = read_descriptor_file(test::source_dir() + "/tests/data/hid/" + name).value();
        const std::string file = dir + "/" + name + ".bin";
        std::ofstream(file, std::ios::binary)
            .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
        std::string c = command;
        c.replace(at, std::string("/sys%p/device/report_descriptor").size(), file);
        auto r = test::run_process({"/bin/sh", "-c", c});
        EXPECT_EQ(r.exit_code, 0) << r.err;
        // udev keeps the program's output without its trailing newline.
        while (!r.out.empty() && r.out.back() == '\n') r.out.pop_back();
        return r.out;
    };
    auto matches = [&](const std::string& name) { return fnmatch(pattern.c_str(), result_for(name).c_str(), 0) == 0; };
    EXPECT_TRUE(matches("PS4ControllerUSB.rdesc.bin"));  // 05 01 09 05: Gamepad
    EXPECT_TRUE(matches("flight_stick.hex"));  // 09 04: Joystick
    EXPECT_TRUE(matches("3dmouse_separate.hex"));  // 09 08: Multi-axis Controller
    EXPECT_FALSE(matches("arrays.hex"));  // 09 06: Keyboard
    EXPECT_FALSE(matches("dk2_style.hex"));  // vendor page
    EXPECT_EQ(result_for("PS4ControllerUSB.rdesc.bin"), " 05 01 09 05");
}

TEST(UdevRules, TheSupportedDevicesAreTaggedForTheSeat) {
    const std::string text = rules();
    for (const char* id : {"05c4", "09cc", "0ce6", "054C:05C4", "054C:0CE6", "2833", "256f", "028e"})
        EXPECT_NE(text.find(id), std::string::npos) << id;
    EXPECT_NE(text.find("TAG+=\"uaccess\""), std::string::npos);
    EXPECT_NE(text.find("SUBSYSTEM!=\"hidraw\""), std::string::npos);
}

TEST(UdevRules, PermissionDeniedNamesTheRule) {
    const std::string m = hidraw_open_error("/dev/hidraw7", EACCES);
    EXPECT_NE(m.find("/dev/hidraw7: permission denied"), std::string::npos);
    EXPECT_NE(m.find("udev/70-vergence.rules"), std::string::npos);
    EXPECT_NE(hidraw_open_error("/dev/hidraw7", ENOENT).find("unplugged"), std::string::npos);
    // A node that is not hidraw says so.
    auto q = query_hidraw("/dev/null");
    ASSERT_FALSE(q);
    EXPECT_NE(q.error().message.find("not a hidraw node"), std::string::npos) << q.error().message;
}

}  // namespace
}  // namespace vergence::devices::hid
