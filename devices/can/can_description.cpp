#include "devices/can/can_description.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>

#include <nlohmann/json.hpp>

#include "base/input_file.h"
#include "base/json_nesting.h"
#include "devices/can/socketcan.h"

namespace vergence::devices::can {
namespace {

using nlohmann::json;

// Errors name the file and the entry: "wheel.json: axes[1].signal: ...".
struct ConfigReader {
    const std::string& path;

    Error error(const std::string& where, const std::string& what) const {
        return Error{path + ": " + (where.empty() ? "" : where + ": ") + what};
    }
    Result<std::string> string(const json& j, const char* key, const std::string& where, bool required = true) const {
        if (!j.contains(key)) {
            if (!required) return std::string();
            return error(where, std::string("needs \"") + key + "\"");
        }
        if (!j[key].is_string()) return error(where + (where.empty() ? "" : ".") + key, "expected a string");
        return j[key].get<std::string>();
    }
    // Two numbers whose span is a finite, non-zero double (the mapping divides by it).
    Result<std::pair<double, double>> pair(const json& j, const char* key, const std::string& where) const {
        const json& v = j[key];
        if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number())
            return error(where + "." + key, "expected [low, high]");
        const double lo = v[0].get<double>(), hi = v[1].get<double>();
        if (!(lo != hi)) return error(where + "." + key, "low and high must differ");
        if (!std::isfinite(hi - lo))
            return error(where + "." + key,
                         "[" + v[0].dump() + ", " + v[1].dump() + "] spans more than a double holds");
        return std::pair{lo, hi};
    }
    // A button's raw value exactly: a whole number its signal's bits hold.
    Result<RawInt> raw_value(const json& v, const Signal& s, const std::string& where) const {
        RawInt raw = 0;
        if (v.is_number_unsigned()) {
            raw = v.get<std::uint64_t>();
        } else if (v.is_number_integer()) {
            raw = v.get<std::int64_t>();
        } else {
            const double d = v.get<double>();
            if (d != std::floor(d) || std::abs(d) >= 0x1p64)
                return error(where, v.dump() + " is not a raw value (a whole number) of signal " + s.name);
            raw = static_cast<RawInt>(d);
        }
        if (!raw_range(s).contains(raw))
            return error(where, v.dump() + " is not a raw value of signal " + s.name + " (" + std::to_string(s.length) +
                                    " bits: " + raw_range(s).text() + ")");
        return raw;
    }
    // A signal by message and signal name; without a message, the one message that has it.
    Result<std::pair<const Message*, const Signal*>> resolve(const Database& db, const json& j,
                                                             const std::string& where,
                                                             const char* key = "signal") const {
        auto sig = string(j, key, where);
        if (!sig) return sig.error();
        auto msg = string(j, "message", where, false);
        if (!msg) return msg.error();
        if (!msg->empty()) {
            const Message* m = db.message(*msg);
            if (!m) return error(where + ".message", "the DBC has no message " + *msg);
            const Signal* s = m->signal(*sig);
            if (!s) return error(where + "." + key, "message " + *msg + " has no signal " + *sig);
            if (Status one = single(*m, *sig, where + "." + key); !one) return one.error();
            return std::pair{m, s};
        }
        std::pair<const Message*, const Signal*> found{nullptr, nullptr};
        for (const Message& m : db.messages)
            if (const Signal* s = m.signal(*sig)) {
                if (found.first)
                    return error(where, "signal " + *sig + " is in " + found.first->name + " and " + m.name +
                                            ": name the \"message\"");
                found = {&m, s};
            }
        if (!found.first) return error(where + "." + key, "the DBC has no signal " + *sig);
        if (Status one = single(*found.first, *sig, where + "." + key); !one) return one.error();
        return found;
    }
    // A name the DBC gives to signals of several multiplexer values maps none of them.
    Status single(const Message& m, const std::string& name, const std::string& where) const {
        if (std::count_if(m.signals.begin(), m.signals.end(), [&](const Signal& s) { return s.name == name; }) > 1)
            return error(where, "message " + m.name + " has signal " + name +
                                    " under more than one multiplexer value: a mapping needs one signal");
        return {};
    }
};

// The entries' channel names: each one given, not empty, and used once.
struct ChannelNames {
    const ConfigReader& r;
    std::vector<std::string> used;
    Result<std::string> operator()(const json& e, const std::string& where) {
        auto ch = r.string(e, "channel", where);
        if (!ch) return ch.error();
        if (ch->empty()) return r.error(where + ".channel", "must not be empty");
        if (std::find(used.begin(), used.end(), *ch) != used.end())
            return r.error(where + ".channel", "\"" + *ch + "\" is used twice");
        used.push_back(*ch);
        return ch;
    }
};

// Parses each entry of a list with parse(entry, "key[i]"), stopping at the first error.
template <class F>
Status each_entry(const json& list, const char* key, F&& parse) {
    for (std::size_t i = 0; i < list.size(); ++i)
        if (Status s = parse(list[i], std::string(key) + "[" + std::to_string(i) + "]"); !s) return s;
    return {};
}

// An axis: a signal mapped linearly from its range (the DBC's [min|max] unless given) onto "to".
Status parse_axis(const ConfigReader& r, const json& e, const std::string& where, ChannelNames& channel,
                  CanDeviceConfig& c) {
    AxisMapping a;
    auto ch = channel(e, where);
    if (!ch) return ch.error();
    a.channel = *ch;
    auto ms = r.resolve(c.dbc, e, where);
    if (!ms) return ms.error();
    a.source = {ms->first->name, ms->second->name};
    if (e.contains("range")) {
        auto p = r.pair(e, "range", where);
        if (!p) return p.error();
        std::tie(a.from_min, a.from_max) = *p;
    } else if (ms->second->has_range()) {
        a.from_min = ms->second->min;
        a.from_max = ms->second->max;
    } else {
        return r.error(where, "signal " + a.source.signal + " has no [min|max] in the DBC: give \"range\"");
    }
    if (e.contains("to")) {
        auto p = r.pair(e, "to", where);
        if (!p) return p.error();
        std::tie(a.to_min, a.to_max) = *p;
    }
    c.axes.push_back(a);
    return {};
}

// A button: pressed at or above a threshold, or at a raw value (a number or one of the signal's labels).
Status parse_button(const ConfigReader& r, const json& e, const std::string& where, ChannelNames& channel,
                    CanDeviceConfig& c) {
    ButtonMapping b;
    auto ch = channel(e, where);
    if (!ch) return ch.error();
    b.channel = *ch;
    auto ms = r.resolve(c.dbc, e, where);
    if (!ms) return ms.error();
    b.source = {ms->first->name, ms->second->name};
    if (e.contains("threshold") == e.contains("value"))
        return r.error(where, "give either \"threshold\" (pressed at or above it) or \"value\" (pressed at it)");
    if (e.contains("threshold")) {
        if (!e["threshold"].is_number()) return r.error(where + ".threshold", "expected a number");
        b.threshold = e["threshold"].get<double>();
    } else if (e["value"].is_number() && ms->second->type != ValueType::integer) {
        // A float signal's raw value is its float: pressed when the frame decodes to the
        // value this float holds (0.1 as a 32-bit float is 0.100000001490116...).
        auto bits = encode_raw(*ms->second, e["value"].get<double>());
        if (!bits) return r.error(where + ".value", bits.error().message);
        b.float_value = physical_value(*ms->second, *bits);
    } else if (e["value"].is_number()) {
        auto raw = r.raw_value(e["value"], *ms->second, where + ".value");
        if (!raw) return raw.error();
        b.value = *raw;
    } else if (e["value"].is_string()) {
        const std::string label = e["value"].get<std::string>();
        for (const ValueLabel& l : ms->second->labels)
            if (l.label == label) b.value = l.value;
        if (!b.value) return r.error(where + ".value", "signal " + b.source.signal + " has no value labelled " + label);
        // A float signal's label names the integer its float equals (cantools' choices).
        if (ms->second->type != ValueType::integer) {
            auto bits = encode_raw(*ms->second, static_cast<double>(*b.value));
            if (!bits) return r.error(where + ".value", bits.error().message);
            b.float_value = physical_value(*ms->second, *bits);
            b.value.reset();
        }
    } else {
        return r.error(where + ".value", "expected a raw value or one of the signal's labels");
    }
    c.buttons.push_back(b);
    return {};
}

// A pose: a message's position and orientation signals (PoseMapping).
Status parse_pose(const ConfigReader& r, const json& e, const std::string& where, ChannelNames& channel,
                  CanDeviceConfig& c) {
    PoseMapping p;
    auto ch = channel(e, where);
    if (!ch) return ch.error();
    p.channel = *ch;
    auto msg = r.string(e, "message", where);
    if (!msg) return msg.error();
    const Message* m = c.dbc.message(*msg);
    if (!m) return r.error(where + ".message", "the DBC has no message " + *msg);
    p.message = *msg;
    bool any = false;
    for (auto [key, into] : {std::pair{"position", &p.position}, {"orientation", &p.orientation}}) {
        if (!e.contains(key)) continue;
        const json& v = e[key];
        if (!v.is_array() || v.size() != 3)
            return r.error(where + "." + key, std::string("expected three signal names (") +
                                                  (into == &p.position ? "x, y, z" : "yaw, pitch, roll") +
                                                  "; \"\" for none)");
        for (std::size_t k = 0; k < 3; ++k) {
            if (!v[k].is_string()) return r.error(where + "." + key, "expected signal names");
            const std::string s = v[k].get<std::string>();
            if (!s.empty() && !m->signal(s))
                return r.error(where + "." + key, "message " + *msg + " has no signal " + s);
            if (!s.empty())
                if (Status one = r.single(*m, s, where + "." + key); !one) return one.error();
            (*into)[k] = s;
            any |= !s.empty();
        }
    }
    if (!any) return r.error(where, "needs \"position\" or \"orientation\" signals");
    c.poses.push_back(p);
    return {};
}

// An output: a signal the runtime sets, its message sent with its other signals at their start values.
Status parse_output(const ConfigReader& r, const json& e, const std::string& where, CanDeviceConfig& c) {
    OutputMapping o;
    auto name = r.string(e, "name", where);
    if (!name) return name.error();
    o.name = *name;
    for (const auto& prev : c.outputs)
        if (prev.name == o.name) return r.error(where + ".name", "\"" + o.name + "\" is used twice");
    auto ms = r.resolve(c.dbc, e, where);
    if (!ms) return ms.error();
    if (ms->second->multiplexed) return r.error(where, "multiplexed signals cannot be outputs");
    // The message goes out with every signal at its start value until set.
    for (const Signal& s : ms->first->signals)
        if (auto bits = start_bits(s); !bits)
            return r.error(where, "message " + ms->first->name + ": " + bits.error().message);
    o.target = {ms->first->name, ms->second->name};
    auto from = r.string(e, "from", where, false);
    if (!from) return from.error();
    o.from = *from;
    c.outputs.push_back(o);
    return {};
}

}  // namespace

DeviceDescriptor CanDeviceConfig::descriptor() const {
    DeviceDescriptor d;
    d.path = interface;
    d.name = name;
    d.role = role;
    d.transport = TransportKind::can;
    return d;
}

std::vector<const Message*> CanDeviceConfig::input_messages() const {
    std::vector<const Message*> out;
    auto add = [&](const std::string& message_name) {
        const Message* m = dbc.message(message_name);
        if (m && std::find(out.begin(), out.end(), m) == out.end()) out.push_back(m);
    };
    for (const auto& a : axes) add(a.source.message);
    for (const auto& b : buttons) add(b.source.message);
    for (const auto& p : poses) add(p.message);
    return out;
}

// A GenSigStartValue (raw) as the bits an output message starts with: 0 without one, an
// error when it is not a raw value the signal's bits hold. A float signal's raw value is its
// float, as cantools reads it (raw_initial, packed with struct.pack): 1.0 is 0x3F800000.
Result<std::uint64_t> start_bits(const Signal& s) {
    auto a = s.attributes.find("GenSigStartValue");
    if (a == s.attributes.end() || !std::holds_alternative<double>(a->second)) return std::uint64_t{0};
    const double v = std::get<double>(a->second);
    if (s.type != ValueType::integer) {
        auto bits = encode_raw(s, v);
        if (!bits) return Error{bits.error().message + " (its GenSigStartValue)"};
        return *bits;
    }
    const RawRange range = raw_range(s);
    if (v != std::floor(v) || std::abs(v) >= 0x1p64 || !range.contains(static_cast<RawInt>(v)))
        return Error{"signal " + s.name + "'s GenSigStartValue " + python_float_text(v) +
                     " is not a raw value of its " + std::to_string(s.length) + " bits (" + range.text() + ")"};
    return static_cast<std::uint64_t>(static_cast<RawInt>(v)) & bit_span(s).mask;
}

Result<CanDeviceConfig> parse_can_device(std::string_view text, const std::string& path) {
    ConfigReader r{path};
    // Nesting first: a file nested thousands deep would overflow the stack in the parse.
    if (Status st = check_json_nesting(text, path); !st) return st.error();
    json j;
    try {
        j = json::parse(text);
    } catch (const json::parse_error& e) {
        return Error{path + ": not valid JSON (byte " + std::to_string(e.byte) + "): " + e.what()};
    } catch (const json::exception& e) {  // out_of_range: a number past a double (1e999)
        return Error{path + ": not valid JSON: " + e.what()};
    }
    if (!j.is_object()) return r.error("", "expected a JSON object");
    CanDeviceConfig c;
    c.path = path;
    for (auto [key, out] : {std::pair{"name", &c.name}, {"interface", &c.interface}, {"dbc", &c.dbc_path}}) {
        auto v = r.string(j, key, "");
        if (!v) return v.error();
        *out = *v;
    }
    auto role = r.string(j, "role", "", false);
    if (!role) return role.error();
    c.role = role->empty() ? "controller" : *role;
    if (!valid_interface_name(c.interface))
        return r.error("interface", "\"" + c.interface + "\" is not an interface name (" + kInterfaceNameRule + ")");
    for (const auto& [key, v] : j.items())
        if (key != "name" && key != "role" && key != "interface" && key != "dbc" && key != "axes" && key != "buttons" &&
            key != "poses" && key != "outputs" && key != "stale_after_ms")
            return r.error(
                key,
                "unknown key (expected name, role, interface, dbc, axes, buttons, poses, outputs, stale_after_ms)");
    std::filesystem::path dbc = c.dbc_path;
    if (dbc.is_relative()) dbc = std::filesystem::path(path).parent_path() / dbc;
    c.dbc_path = dbc.lexically_normal().string();
    auto db = read_dbc(c.dbc_path);
    if (!db) return db.error();
    c.dbc = std::move(*db);
    if (j.contains("stale_after_ms")) {
        // Up to a day, as a DBC's cycle time: the nanoseconds it becomes must not overflow.
        const json& v = j["stale_after_ms"];
        if (!v.is_number() || !(v.get<double>() > 0) || v.get<double>() > 86'400'000)
            return r.error("stale_after_ms",
                           (v.is_number() ? v.dump() + ": " : std::string()) +
                               "expected a positive number of milliseconds, at most 86400000 (a day)");
        c.stale_after_ms = v.get<double>();
    }
    auto list = [&](const char* key) -> Result<json> {
        if (!j.contains(key)) return json::array();
        if (!j[key].is_array()) return r.error(key, "expected a list");
        return j[key];
    };
    // The lists in this order, each entry checked as it is read.
    ChannelNames channel{r, {}};
    using EntryParser = std::function<Status(const json&, const std::string&)>;
    const std::pair<const char*, EntryParser> lists[] = {
        {"axes", [&](const json& e, const std::string& w) { return parse_axis(r, e, w, channel, c); }},
        {"buttons", [&](const json& e, const std::string& w) { return parse_button(r, e, w, channel, c); }},
        {"poses", [&](const json& e, const std::string& w) { return parse_pose(r, e, w, channel, c); }},
        {"outputs", [&](const json& e, const std::string& w) { return parse_output(r, e, w, c); }},
    };
    for (const auto& [key, parse] : lists) {
        auto entries = list(key);
        if (!entries) return entries.error();
        if (Status s = each_entry(*entries, key, parse); !s) return s.error();
    }
    if (c.axes.empty() && c.buttons.empty() && c.poses.empty() && c.outputs.empty())
        return r.error("", "maps no signals: give axes, buttons, poses or outputs");
    return c;
}

Result<CanDeviceConfig> load_can_device(const std::string& path) {
    auto text = read_input_file(path);
    if (!text) return text.error();
    return parse_can_device(*text, path);
}

}  // namespace vergence::devices::can
