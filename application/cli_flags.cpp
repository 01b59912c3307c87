#include "application/cli_flags.h"

#include <cstdio>

#include <CLI/CLI.hpp>

namespace vergence::application {
namespace {

std::string format(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

}  // namespace

CLI::Option* NumericFlags::number(CLI::App& app, const std::string& flag, double& target, NumberRange range,
                                  const std::string& help) {
    return add(app, flag, help, "NUMBER", format(target),
               [&target, range](const std::string& f, const std::string& t) -> Status {
                   auto v = parse_number(f, t, range);
                   if (!v) return v.error();
                   target = *v;
                   return {};
               });
}

CLI::Option* NumericFlags::number(CLI::App& app, const std::string& flag, std::optional<double>& target,
                                  NumberRange range, const std::string& help) {
    return add(app, flag, help, "NUMBER", "", [&target, range](const std::string& f, const std::string& t) -> Status {
        auto v = parse_number(f, t, range);
        if (!v) return v.error();
        target = *v;
        return {};
    });
}

Status NumericFlags::check() const {
    for (const Entry& e : entries_)
        if (e.option->count())
            if (auto s = e.store(e.flag, e.text); !s) return s;
    return {};
}

CLI::Option* NumericFlags::add(CLI::App& app, const std::string& flag, const std::string& help, const std::string& type,
                               const std::string& shown, Store store) {
    Entry& e = entries_.emplace_back();
    e.flag = flag;
    e.store = std::move(store);
    // A flag given twice takes the last value, so that replay can override what a
    // session recorded.
    e.option =
        app.add_option(flag, e.text, help)->multi_option_policy(CLI::MultiOptionPolicy::TakeLast)->type_name(type);
    if (!shown.empty()) e.option->default_str(shown);
    return e.option;
}

std::string one_line(std::string s) {
    for (char& c : s)
        if (c == '\n') c = ' ';
    while (!s.empty() && s.back() == ' ') s.pop_back();
    return s;
}

bool names_flag(const std::vector<std::string>& words, const std::string& flag) {
    for (const std::string& w : words)
        if (w == flag || w.rfind(flag + "=", 0) == 0) return true;
    return false;
}

}  // namespace vergence::application
