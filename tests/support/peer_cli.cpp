#include "tests/support/peer_cli.h"

#include <cerrno>
#include <cstdlib>

#include "base/clock.h"
#include "base/stop_request.h"

namespace vergence::test {

std::vector<std::string> split_fields(const std::string& text, char sep) {
    std::vector<std::string> out;
    if (text.empty()) return out;
    std::size_t start = 0;
    while (true) {
        const std::size_t at = text.find(sep, start);
        out.push_back(text.substr(start, at == std::string::npos ? std::string::npos : at - start));
        if (at == std::string::npos) return out;
        start = at + 1;
    }
}

Result<double> field_double(const std::string& text, const std::string& option) {
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || errno != 0 || *end != '\0') return Error{option + ": '" + text + "' is not a number"};
    return v;
}

Result<int> field_int(const std::string& text, const std::string& option) {
    char* end = nullptr;
    errno = 0;
    const long v = std::strtol(text.c_str(), &end, 10);
    if (text.empty() || errno != 0 || *end != '\0' || v < -2147483647L || v > 2147483647L)
        return Error{option + ": '" + text + "' is not a whole number"};
    return static_cast<int>(v);
}

Result<std::vector<double>> field_doubles(const std::string& text, char sep, std::size_t count,
                                          const std::string& option) {
    const std::vector<std::string> parts = split_fields(text, sep);
    if (parts.size() != count)
        return Error{option + ": '" + text + "' should be " + std::to_string(count) + " numbers separated by '" +
                     std::string(1, sep) + "'"};
    std::vector<double> out;
    for (const std::string& p : parts) {
        Result<double> v = field_double(p, option);
        if (!v) return v.error();
        out.push_back(*v);
    }
    return out;
}

double serve_elapsed_s() { return to_seconds(SteadyClock{}.now()); }
void install_peer_stop_handlers() { install_stop_handlers(); }
bool peer_stop_requested() { return stop_requested() != 0; }
void sleep_20ms() {
    SteadyClock clock;
    clock.sleep_until(clock.now() + 20 * kNanosPerMilli);
}

}  // namespace vergence::test
