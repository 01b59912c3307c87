#include "sims/devices/usb_gadget.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "base/input_file.h"

namespace vergence::sims {
namespace {

namespace fs = std::filesystem;
constexpr const char* kGadgets = "/sys/kernel/config/usb_gadget";

Status write_file(const std::string& path, std::string_view text) {
    std::FILE* f = std::fopen(path.c_str(), "w");
    if (!f) return Error{path + ": " + std::strerror(errno)};
    const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
    // configfs reports a rejected value when the file is closed.
    const bool closed = std::fclose(f) == 0;
    if (!ok || !closed)
        return Error{path + ": writing '" + std::string(text.substr(0, 32)) + "': " + std::strerror(errno)};
    return {};
}

Status make_dir(const std::string& path) {
    if (::mkdir(path.c_str(), 0755) != 0 && errno != EEXIST) return Error{path + ": " + std::strerror(errno)};
    return {};
}

std::string hex4(unsigned v) {
    char b[8];
    std::snprintf(b, sizeof b, "0x%04x", v);
    return b;
}

}  // namespace

std::vector<std::string> usb_device_controllers() {
    std::vector<std::string> out;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator("/sys/class/udc", ec)) out.push_back(e.path().filename());
    std::sort(out.begin(), out.end());
    return out;
}

Result<std::unique_ptr<UsbGadget>> UsbGadget::create(const UsbGadgetConfig& c) {
    if (!fs::is_directory(kGadgets))
        return Error{std::string(kGadgets) + " is missing: load libcomposite and mount configfs"};
    const std::string dir = std::string(kGadgets) + "/" + c.name;
    if (fs::exists(dir)) return Error{dir + " exists already: another gadget of that name"};
    std::unique_ptr<UsbGadget> g(new UsbGadget(dir));
    for (auto s :
         {make_dir(dir), write_file(dir + "/idVendor", hex4(c.vendor)), write_file(dir + "/idProduct", hex4(c.product)),
          write_file(dir + "/bcdDevice", hex4(c.bcd_device)), write_file(dir + "/bcdUSB", "0x0200"),
          make_dir(dir + "/strings/0x409"), write_file(dir + "/strings/0x409/manufacturer", c.manufacturer),
          write_file(dir + "/strings/0x409/product", c.product_name),
          write_file(dir + "/strings/0x409/serialnumber", c.serial), make_dir(dir + "/configs/c.1"),
          make_dir(dir + "/configs/c.1/strings/0x409"),
          write_file(dir + "/configs/c.1/strings/0x409/configuration", "vergence"),
          write_file(dir + "/configs/c.1/MaxPower", "100")})
        if (!s) return s.error();
    return g;
}

Status UsbGadget::add_hid(const std::string& instance, std::span<const std::uint8_t> descriptor,
                          unsigned report_length) {
    const std::string fn = "hid." + instance, f = dir_ + "/functions/" + fn;
    if (auto s = make_dir(f); !s) return s;
    for (auto s : {write_file(f + "/protocol", "0"), write_file(f + "/subclass", "0"),
                   write_file(f + "/report_length", std::to_string(report_length)),
                   write_file(f + "/report_desc",
                              std::string_view(reinterpret_cast<const char*>(descriptor.data()), descriptor.size()))})
        if (!s) return s;
    if (::symlink(f.c_str(), (dir_ + "/configs/c.1/" + fn).c_str()) != 0)
        return Error{"linking " + fn + " into the configuration: " + std::strerror(errno)};
    functions_.push_back(fn);
    return {};
}

Status UsbGadget::add_ffs(const std::string& instance) {
    const std::string fn = "ffs." + instance, f = dir_ + "/functions/" + fn;
    if (auto s = make_dir(f); !s) return s;
    if (::symlink(f.c_str(), (dir_ + "/configs/c.1/" + fn).c_str()) != 0)
        return Error{"linking " + fn + " into the configuration: " + std::strerror(errno)};
    functions_.push_back(fn);
    return {};
}

Result<std::string> UsbGadget::hidg_path(const std::string& instance) const {
    auto text = read_input_file(dir_ + "/functions/hid." + instance + "/dev");
    std::istringstream in(text ? *text : std::string());
    unsigned major = 0, minor = 0;
    char colon = 0;
    if (!(in >> major >> colon >> minor)) return Error{"hid." + instance + ": no device number"};
    return "/dev/hidg" + std::to_string(minor);
}

Status UsbGadget::bind(const std::string& udc) {
    std::string name = udc;
    if (name.empty()) {
        const auto all = usb_device_controllers();
        if (all.empty()) return Error{"no USB device controller: load dummy_hcd"};
        name = all.front();
    }
    if (auto s = write_file(dir_ + "/UDC", name); !s) return s;
    bound_ = true;
    return {};
}

Status UsbGadget::unbind() {
    if (!bound_) return {};
    if (auto s = write_file(dir_ + "/UDC", "\n"); !s) return s;
    bound_ = false;
    return {};
}

UsbGadget::~UsbGadget() {
    (void)unbind();
    for (const std::string& fn : functions_) {
        ::unlink((dir_ + "/configs/c.1/" + fn).c_str());
        ::rmdir((dir_ + "/functions/" + fn).c_str());
    }
    ::rmdir((dir_ + "/configs/c.1/strings/0x409").c_str());
    ::rmdir((dir_ + "/configs/c.1").c_str());
    ::rmdir((dir_ + "/strings/0x409").c_str());
    ::rmdir(dir_.c_str());
}

}  // namespace vergence::sims
