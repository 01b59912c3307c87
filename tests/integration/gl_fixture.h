// A headless OpenGL context for tests that render; the test skips, saying why, when the
// machine has none.
#pragma once

#include <gtest/gtest.h>

#include <memory>

#include "runtime/render/gl_context.h"

namespace vergence::test {

class GlTest : public ::testing::Test {
protected:
    void SetUp() override {
        auto ctx = runtime::create_headless_context();
        if (!ctx) GTEST_SKIP() << "no headless OpenGL context: " << ctx.error().message;
        context_ = std::move(*ctx);
    }
    std::unique_ptr<runtime::GlContext> context_;
};

}  // namespace vergence::test
