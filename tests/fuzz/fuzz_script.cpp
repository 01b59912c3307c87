// libFuzzer target for the simulated controller's script format (docs/FORMATS.md): whatever
// is accepted has steps in time order with values the controller's descriptor can carry
// (else abort). Seeded with examples/interaction/buttons.txt and the committed session's.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "sims/devices/simulated_controller.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    auto steps =
        vergence::sims::parse_controller_script(std::string(reinterpret_cast<const char*>(data), size), "fuzz");
    if (!steps) return 0;
    vergence::Time last = 0;
    for (const auto& s : *steps) {
        if (s.t < last || s.value < -32767 || s.value > 32767) std::abort();
        last = s.t;
    }
    return 0;
}
