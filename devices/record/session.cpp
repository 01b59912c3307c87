#include "devices/record/session.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>

#include <nlohmann/json.hpp>

#include "base/input_file.h"
#include "base/text_lines.h"
#include "devices/device_identity.h"
#include "devices/record/json_fields.h"

namespace vergence::devices::record {

namespace {

using nlohmann::json;

Result<TransportKind> kind_from(const std::string& s) {
    for (TransportKind k : {TransportKind::hid, TransportKind::usb, TransportKind::can, TransportKind::pose})
        if (s == transport_kind_name(k)) return k;
    return Error{"unknown kind '" + s + "' (hid, usb, can or pose)"};
}

}  // namespace

Result<Session> read_session(const std::string& dir) {
    const std::string path = dir + "/session.json";
    auto text = read_input_file(path);
    if (!text) return Error{"not a recorded session: " + text.error().message};
    auto parsed = parse_json(*text, path);
    if (!parsed) return parsed.error();
    const json& j = *parsed;
    auto field_error = [&](const std::string& what) { return Error{path + ": " + what}; };
    if (!j.is_object()) return field_error("the top level is not an object");
    Session s;
    JsonFields top(j, path + ": ");
    if (const std::string format = top.text("format"); !format.empty() && format != "vergence-session")
        return field_error("\"format\" is \"" + format + "\", not \"vergence-session\": not a recorded session");
    if (!j.contains("version")) return field_error("no \"version\"; a session written by vergence record has one");
    s.version = static_cast<int>(top.whole("version", 0, 1'000'000));
    if (!top.error() && s.version != kSessionVersion)
        return field_error("version " + std::to_string(s.version) + " is not " + std::to_string(kSessionVersion) +
                           ", the one this vergence reads");
    s.software = top.text("software");
    s.clock_base_ns = top.whole("clock_base_ns", 0, std::numeric_limits<std::int64_t>::max());
    s.duration_s = top.number("duration_s", 0, kMaxSessionSeconds, "s");
    s.frames = top.whole("frames", 0, std::numeric_limits<std::int64_t>::max());
    s.demo = top.words("demo");
    if (top.error()) return *top.error();
    if (!j.contains("devices") || !j["devices"].is_array()) return field_error("no \"devices\" list");
    std::set<std::string> ids;
    int n = 0;
    for (const json& d : j["devices"]) {
        const std::string which = "device " + std::to_string(n++);
        if (!d.is_object()) return field_error(which + " is not an object");
        SessionDevice dev;
        JsonFields id(d, path + ": " + which + ": ");
        dev.id = id.text("id");
        if (id.error()) return *id.error();
        if (dev.id.empty()) return field_error(which + " has no \"id\"");
        const std::string label = which + " (\"" + dev.id + "\")";
        JsonFields f(d, path + ": " + label + ": ");
        if (!ids.insert(dev.id).second) return field_error(label + ": the id is used twice");
        const std::string kind_name = f.text("kind");
        dev.stream = f.text("stream");
        dev.velocities = f.text("velocities");
        dev.interface = f.text("interface");
        DeviceDescriptor& dd = dev.descriptor;
        dd.name = f.text("name");
        dd.serial = f.text("serial");
        dd.role = f.text("role");
        dd.path = f.text("path");
        dd.bus = static_cast<std::uint16_t>(f.whole("bus", 0, 0xffff));
        dd.vendor = static_cast<std::uint16_t>(f.whole("vendor", 0, 0xffff));
        dd.product = static_cast<std::uint16_t>(f.whole("product", 0, 0xffff));
        dd.usage_page = static_cast<std::uint16_t>(f.whole("usage_page", 0, 0xffff));
        dd.usage = static_cast<std::uint16_t>(f.whole("usage", 0, 0xffff));
        dd.interface_class = static_cast<std::uint8_t>(f.whole("interface_class", 0, 0xff));
        dd.interface_subclass = static_cast<std::uint8_t>(f.whole("interface_subclass", 0, 0xff));
        dd.interface_protocol = static_cast<std::uint8_t>(f.whole("interface_protocol", 0, 0xff));
        dd.interface_number = static_cast<std::uint8_t>(f.whole("interface_number", 0, 0xff));
        if (f.error()) return *f.error();
        auto kind = kind_from(kind_name);
        if (!kind) return field_error(label + ": " + kind.error().message);
        dd.transport = *kind;
        auto in_folder = [](const std::string& name) { return !name.empty() && name.find('/') == std::string::npos; };
        if (!in_folder(dev.stream)) return field_error(label + ": \"stream\" must name a file in the session folder");
        if (!std::filesystem::exists(dir + "/" + dev.stream))
            return field_error(label + ": its stream " + dev.stream + " is missing");
        if (!dev.velocities.empty() && !in_folder(dev.velocities))
            return field_error(label + ": \"velocities\" must name a file in the session folder");
        if (!dev.velocities.empty() && !std::filesystem::exists(dir + "/" + dev.velocities))
            return field_error(label + ": its velocities " + dev.velocities + " are missing");
        s.devices.push_back(std::move(dev));
    }
    return s;
}

Status write_session(const std::string& dir, const Session& s) {
    json j;
    j["format"] = "vergence-session";
    j["version"] = s.version;
    j["software"] = s.software;
    j["clock_base_ns"] = s.clock_base_ns;
    j["duration_s"] = s.duration_s;
    j["frames"] = s.frames;
    j["demo"] = s.demo;
    j["devices"] = json::array();
    for (const SessionDevice& d : s.devices) {
        json o = {
            {"id", d.id}, {"stream", d.stream}, {"usage_page", d.descriptor.usage_page}, {"usage", d.descriptor.usage}};
        for_each_identity_field(d.descriptor, "kind",
                                [&](std::string_view k, const auto& v) { o[std::string(k)] = v; });
        if (d.descriptor.transport == TransportKind::usb) {
            o["interface_class"] = d.descriptor.interface_class;
            o["interface_subclass"] = d.descriptor.interface_subclass;
            o["interface_protocol"] = d.descriptor.interface_protocol;
            o["interface_number"] = d.descriptor.interface_number;
        }
        if (!d.velocities.empty()) o["velocities"] = d.velocities;
        if (!d.interface.empty()) o["interface"] = d.interface;
        j["devices"].push_back(o);
    }
    const std::string path = dir + "/session.json", tmp = path + ".part";
    {
        std::ofstream out(tmp);
        out << j.dump(2) << '\n';
        out.flush();
        if (!out) return Error{"cannot write " + tmp};
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) return Error{"cannot write " + path};
    return {};
}

}  // namespace vergence::devices::record
