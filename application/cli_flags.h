// What the commands share of the command line itself (CLI11): numeric flags converted after
// the parse by options.h's one check, and the words of a parse error or a typed command.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "application/options.h"
#include "base/result.h"

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace vergence::application {

// Numeric flags are taken as text and converted after the parse by the one check in
// options.h (parse_number, parse_whole_number): finite, in range, and an error that repeats
// the flag and what was typed. (CLI11's own conversion lets NaN through range checks and
// turns "-5" for an unsigned flag into 18446744073709551611.)
class NumericFlags {
public:
    CLI::Option* number(CLI::App& app, const std::string& flag, double& target, NumberRange range,
                        const std::string& help);
    CLI::Option* number(CLI::App& app, const std::string& flag, std::optional<double>& target, NumberRange range,
                        const std::string& help);
    template <class Int>
    CLI::Option* whole(CLI::App& app, const std::string& flag, Int& target, std::int64_t min, std::int64_t max,
                       const std::string& help) {
        return add(app, flag, help, "INT", "",
                   [&target, min, max](const std::string& f, const std::string& t) -> Status {
                       auto v = parse_whole_number(f, t, min, max);
                       if (!v) return v.error();
                       target = static_cast<Int>(*v);
                       return {};
                   });
    }
    // Converts every flag that was given; the first error.
    Status check() const;

private:
    using Store = std::function<Status(const std::string&, const std::string&)>;
    struct Entry {
        std::string flag, text;
        CLI::Option* option = nullptr;
        Store store;
    };
    CLI::Option* add(CLI::App& app, const std::string& flag, const std::string& help, const std::string& type,
                     const std::string& shown, Store store);
    std::deque<Entry> entries_;  // CLI11 writes into each entry's text: addresses stay put
};

// A command's options as typed: its Options and the numeric flags among them. Shared between
// the option builder and the run, which CLI11 calls apart.
template <class Options>
struct TypedOptions {
    Options options;
    NumericFlags numbers;
};
// What runs such a command: its numeric flags converted (a bad one is its error), then `run`.
template <class Options>
std::function<int()> run_after_numbers(std::shared_ptr<TypedOptions<Options>> typed, int (*run)(const Options&)) {
    return [typed, run] {
        if (auto s = typed->numbers.check(); !s) return fail(s.error().message);
        return run(typed->options);
    };
}

// A CLI11 message on one line (its line breaks as spaces, no trailing space).
std::string one_line(std::string s);

// Whether `flag` is among the words typed ("--flag VALUE" or "--flag=VALUE").
bool names_flag(const std::vector<std::string>& words, const std::string& flag);

}  // namespace vergence::application
