// What the network test peers' command lines share: splitting an option's value into fields,
// reading numbers with an error that names the option, and serving until a signal or a time.
#pragma once

#include <string>
#include <vector>

#include "base/result.h"

namespace vergence::test {

// "a:b::c" split at ':' gives {"a", "b", "", "c"}; an empty text gives {}.
std::vector<std::string> split_fields(const std::string& text, char sep);

// A whole field as a number; the error says "<option>: '<text>' is not a number".
Result<double> field_double(const std::string& text, const std::string& option);
Result<int> field_int(const std::string& text, const std::string& option);
// "x/y/z" as three numbers.
Result<std::vector<double>> field_doubles(const std::string& text, char sep, std::size_t count,
                                          const std::string& option);

// Blocks until SIGINT or SIGTERM (handlers installed here) or until duration_s has passed
// (duration_s <= 0: no limit), calling `every_20ms(t_s)` with the seconds since the call.
template <class F>
void serve_until_stopped(double duration_s, F&& every_20ms);
double serve_elapsed_s();  // used by serve_until_stopped; seconds on the steady clock
void install_peer_stop_handlers();
bool peer_stop_requested();
void sleep_20ms();

template <class F>
void serve_until_stopped(double duration_s, F&& every_20ms) {
    install_peer_stop_handlers();
    const double start = serve_elapsed_s();
    while (!peer_stop_requested()) {
        const double t = serve_elapsed_s() - start;
        if (duration_s > 0 && t >= duration_s) break;
        every_20ms(t);
        sleep_20ms();
    }
}

}  // namespace vergence::test
