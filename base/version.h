// The software version, from the project() call in CMakeLists.txt.
#pragma once

namespace vergence {

inline constexpr const char* kVersion = VERGENCE_VERSION;

}  // namespace vergence
