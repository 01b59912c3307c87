// What every lane test file shares: whether it runs inside the virtual hardware lane.
#pragma once

#include <cstdlib>

#include <gtest/gtest.h>

namespace vergence::lane {

// VERGENCE_VM=1 is set by the lane's init (sims/vm/init).
inline bool in_lane() { return std::getenv("VERGENCE_VM") != nullptr; }

}  // namespace vergence::lane

#define REQUIRE_LANE() \
    if (!::vergence::lane::in_lane()) GTEST_SKIP() << "runs inside the virtual hardware lane (sims/vm/vergence-vm)"
