#include "devices/record/session.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>

#include <nlohmann/json.hpp>

#include "devices/record/text_lines.h"

namespace vergence::devices::record {

namespace {

using nlohmann::json;

Result<TransportKind> kind_from(const std::string& s) {
    for (TransportKind k : {TransportKind::hid, TransportKind::usb, TransportKind::can, TransportKind::pose})
        if (s == transport_kind_name(k)) return k;
    return Error{"unknown kind '" + s + "' (hid, usb, can or pose)"};
}

// Line and column of a byte offset, for parse errors.
std::string line_col(const std::string& text, std::size_t offset) {
    int line = 1, col = 1;
    for (std::size_t i = 0; i < offset && i < text.size(); ++i) {
        if (text[i] == '\n') {
            ++line;
            col = 1;
        } else {
            ++col;
        }
    }
    return std::to_string(line) + ":" + std::to_string(col);
}

}  // namespace

Result<Session> read_session(const std::string& dir) {
    const std::string path = dir + "/session.json";
    auto text = read_file(path);
    if (!text) return Error{"not a recorded session: " + text.error().message};
    json j;
    try {
        j = json::parse(*text);
    } catch (const json::parse_error& e) {
        return Error{path + ":" + line_col(*text, e.byte ? e.byte - 1 : 0) + ": not valid JSON"};
    }
    Session s;
    auto field_error = [&](const std::string& what) { return Error{path + ": " + what}; };
    try {
        if (!j.is_object()) return field_error("the top level is not an object");
        s.version = j.value("version", 0);
        if (s.version != kSessionVersion)
            return field_error("version " + std::to_string(s.version) + " is not " + std::to_string(kSessionVersion) +
                               ", the one this vergence reads");
        s.software = j.value("software", "");
        s.clock_base_ns = j.value("clock_base_ns", std::int64_t{0});
        s.duration_s = j.value("duration_s", 0.0);
        if (j.contains("demo")) s.demo = j["demo"].get<std::vector<std::string>>();
        if (!j.contains("devices") || !j["devices"].is_array()) return field_error("no \"devices\" list");
        std::set<std::string> ids;
        int n = 0;
        for (const json& d : j["devices"]) {
            const std::string which = "device " + std::to_string(n++);
            if (!d.is_object()) return field_error(which + " is not an object");
            SessionDevice dev;
            dev.id = d.value("id", "");
            if (dev.id.empty()) return field_error(which + " has no \"id\"");
            const std::string label = which + " (\"" + dev.id + "\")";
            if (!ids.insert(dev.id).second) return field_error(label + ": the id is used twice");
            auto kind = kind_from(d.value("kind", ""));
            if (!kind) return field_error(label + ": " + kind.error().message);
            dev.stream = d.value("stream", "");
            if (dev.stream.empty() || dev.stream.find('/') != std::string::npos)
                return field_error(label + ": \"stream\" must name a file in the session folder");
            if (!std::filesystem::exists(dir + "/" + dev.stream))
                return field_error(label + ": its stream " + dev.stream + " is missing");
            dev.velocities = d.value("velocities", "");
            if (!dev.velocities.empty() && !std::filesystem::exists(dir + "/" + dev.velocities))
                return field_error(label + ": its velocities " + dev.velocities + " are missing");
            dev.interface = d.value("interface", "");
            DeviceDescriptor& dd = dev.descriptor;
            dd.transport = *kind;
            dd.name = d.value("name", "");
            dd.serial = d.value("serial", "");
            dd.role = d.value("role", "");
            dd.path = d.value("path", "");
            dd.bus = d.value("bus", std::uint16_t{0});
            dd.vendor = d.value("vendor", std::uint16_t{0});
            dd.product = d.value("product", std::uint16_t{0});
            dd.usage_page = d.value("usage_page", std::uint16_t{0});
            dd.usage = d.value("usage", std::uint16_t{0});
            dd.interface_class = d.value("interface_class", std::uint8_t{0});
            dd.interface_subclass = d.value("interface_subclass", std::uint8_t{0});
            dd.interface_protocol = d.value("interface_protocol", std::uint8_t{0});
            dd.interface_number = d.value("interface_number", std::uint8_t{0});
            s.devices.push_back(std::move(dev));
        }
    } catch (const json::exception& e) {
        return field_error(std::string("a field has the wrong type (") + e.what() + ")");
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
    j["demo"] = s.demo;
    j["devices"] = json::array();
    for (const SessionDevice& d : s.devices) {
        json o = {{"id", d.id},
                  {"kind", std::string(transport_kind_name(d.descriptor.transport))},
                  {"stream", d.stream},
                  {"name", d.descriptor.name},
                  {"path", d.descriptor.path},
                  {"serial", d.descriptor.serial},
                  {"role", d.descriptor.role},
                  {"bus", d.descriptor.bus},
                  {"vendor", d.descriptor.vendor},
                  {"product", d.descriptor.product},
                  {"usage_page", d.descriptor.usage_page},
                  {"usage", d.descriptor.usage}};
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
