// An OpenXR session (runtime/xr/xr_session.h) against the test runtime through the real
// loader: the session's states in the specification's
// order for an exit the runtime asks for, one the application asks for, and a loss; each
// frame's predicted display time on CLOCK_MONOTONIC; each eye's pose and field of view as the
// runtime served them. Without the core validation layer: Debian's 1.0.20 layer was built
// without EGL and refuses XR_MNDX_egl_enable's binding in xrCreateSession's chain
// (VUID-XrSessionCreateInfo-next-next; docs/DEVICES.md).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>

#include <epoxy/gl.h>
#include <nlohmann/json.hpp>

#include "runtime/render/gl_context.h"
#include "runtime/xr/xr_session.h"
#include "tests/support/process.h"
#include "tests/support/xr_test_env.h"

namespace vergence::test {
namespace {

using nlohmann::json;
namespace xr = runtime::xr;

// The process's environment for one session against the test runtime configured by `config`
// (the loader reads it when the instance is made).
class XrSessionTest : public ::testing::Test {
protected:
    void start(const std::string& name, const json& config) {
        dir_ = scratch_dir(name);
        use_xr_test_runtime(dir_, config);
        auto gl = runtime::create_headless_context();
        ASSERT_TRUE(gl) << gl.error().message;
        gl_ = std::move(*gl);
        auto s = xr::Session::create("vergence xr test");
        ASSERT_TRUE(s) << s.error().message;
        session_ = std::move(*s);
    }
    // Runs frames until the session is over: at most `limit` polls; `exit_after` frames, then
    // the application asks to exit (-1: never). With `draw`, each view's image is cleared to
    // its colour (view 0 red, view 1 blue) when the frame should render.
    void run(int limit, int exit_after = -1, bool draw = false) {
        for (int i = 0; i < limit && !session_->over(); ++i) {
            ASSERT_TRUE(session_->poll_events()) << "poll " << i;
            if (!session_->running()) continue;
            auto f = session_->wait_frame();
            ASSERT_TRUE(f) << f.error().message;
            frames_.push_back(*f);
            ASSERT_TRUE(session_->begin_frame());
            for (std::size_t v = 0; draw && f->should_render && v < session_->view_count(); ++v) {
                auto image = session_->acquire(v);
                ASSERT_TRUE(image) << image.error().message;
                GLuint fbo = 0;
                glGenFramebuffers(1, &fbo);
                glBindFramebuffer(GL_FRAMEBUFFER, fbo);
                glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, image->texture, 0);
                ASSERT_EQ(glCheckFramebufferStatus(GL_FRAMEBUFFER), static_cast<GLenum>(GL_FRAMEBUFFER_COMPLETE));
                glDisable(GL_FRAMEBUFFER_SRGB);  // the bytes as they are
                glClearColor(v == 0 ? 1.0f : 0.0f, 0.0f, v == 0 ? 0.0f : 1.0f, 1.0f);
                glClear(GL_COLOR_BUFFER_BIT);
                glBindFramebuffer(GL_FRAMEBUFFER, 0);
                glDeleteFramebuffers(1, &fbo);
                glFinish();
                ASSERT_TRUE(session_->release(v));
            }
            ASSERT_TRUE(session_->end_frame(*f));
            if (exit_after >= 0 && static_cast<int>(frames_.size()) == exit_after) {
                ASSERT_TRUE(session_->request_exit());
            }
        }
    }
    void TearDown() override {
        session_.reset();  // before the GL context, as an application ends
        gl_.reset();
        for (const char* v :
             {"XR_RUNTIME_JSON", "VERGENCE_XR_TEST_CONFIG", "XR_ENABLE_API_LAYERS", "XR_CORE_VALIDATION_FILE_NAME"})
            unsetenv(v);
    }

    std::string dir_;
    std::unique_ptr<runtime::GlContext> gl_;
    std::unique_ptr<xr::Session> session_;
    std::vector<xr::Frame> frames_;
};

// The specification's order: IDLE and READY at creation; SYNCHRONIZED, VISIBLE, FOCUSED once
// frames run; down through VISIBLE and SYNCHRONIZED to STOPPING on an exit; IDLE, then EXITING,
// after xrEndSession.
const std::vector<std::string> kExit = {"idle",    "ready",        "synchronized", "visible", "focused",
                                        "visible", "synchronized", "stopping",     "idle",    "exiting"};

TEST_F(XrSessionTest, ARuntimeRequestedExitStepsDownToExiting) {
    start("xr_session_runtime_exit", {{"exit_after_frames", 4}});
    run(100);
    EXPECT_TRUE(session_->over());
    EXPECT_EQ(session_->states(), kExit);
    EXPECT_EQ(session_->frames_submitted(), 4);
}

TEST_F(XrSessionTest, AnApplicationRequestedExitStepsDownToExiting) {
    start("xr_session_app_exit", json::object());
    run(100, 3);
    EXPECT_TRUE(session_->over());
    EXPECT_EQ(session_->states(), kExit);
    EXPECT_EQ(session_->frames_submitted(), 3);
}

TEST_F(XrSessionTest, ALossPendingEndsTheSession) {
    start("xr_session_loss", {{"loss_after_frames", 2}});
    run(100);
    EXPECT_TRUE(session_->over());
    EXPECT_FALSE(session_->running());
    const std::vector<std::string> want = {"idle", "ready", "synchronized", "visible", "focused", "loss_pending"};
    EXPECT_EQ(session_->states(), want);
    EXPECT_EQ(session_->frames_submitted(), 2);
}

// Times: the runtime's XrTime is CLOCK_MONOTONIC plus the configured offset, its frames one
// period apart. Views: the configured head in LOCAL, turned 90 degrees about y (its x axis is
// LOCAL's -z), each eye half the IPD along it, with the configured angles.
TEST_F(XrSessionTest, FramesCarryTheRuntimesTimesAndViews) {
    const double s = std::sqrt(0.5);
    start("xr_session_views", {{"exit_after_frames", 3},
                               {"display_period_ns", 12500000},
                               {"time_offset_ns", 777000000000},
                               {"ipd_m", 0.06},
                               {"head", {{"position", {0.5, 1.7, -0.25}}, {"orientation", {0, s, 0, s}}}},
                               {"fov", {{-0.9, 0.7, 0.8, -0.6}, {-0.7, 0.9, 0.75, -0.65}}}});
    run(100);
    ASSERT_EQ(frames_.size(), 3u);
    for (std::size_t i = 0; i < frames_.size(); ++i) {
        const xr::Frame& f = frames_[i];
        EXPECT_EQ(f.predicted_display_time - f.display_time, 777000000000) << i;
        EXPECT_EQ(f.predicted_display_period, 12500000) << i;
        if (i > 0) {
            EXPECT_EQ(f.predicted_display_time - frames_[i - 1].predicted_display_time, 12500000) << i;
        }
        EXPECT_TRUE(f.should_render) << i;
        ASSERT_TRUE(f.views_valid);
        ASSERT_EQ(f.views.size(), 2u);
        // The head's x axis, turned 90 degrees about y: (0, 0, -1); the left eye is at -0.03 along it.
        const double side[2] = {-0.03, 0.03};
        const double fov[2][4] = {{-0.9, 0.7, 0.8, -0.6}, {-0.7, 0.9, 0.75, -0.65}};
        for (int e = 0; e < 2; ++e) {
            const xr::EyeView& v = f.views[e];
            EXPECT_NEAR(v.position.x, 0.5, 1e-6);
            EXPECT_NEAR(v.position.y, 1.7, 1e-6);
            EXPECT_NEAR(v.position.z, -0.25 - side[e], 1e-6) << "eye " << e;
            EXPECT_NEAR(v.orientation.y, s, 1e-6);
            EXPECT_NEAR(v.orientation.w, s, 1e-6);
            EXPECT_NEAR(v.angle_left, fov[e][0], 1e-6);
            EXPECT_NEAR(v.angle_right, fov[e][1], 1e-6);
            EXPECT_NEAR(v.angle_up, fov[e][2], 1e-6);
            EXPECT_NEAR(v.angle_down, fov[e][3], 1e-6);
        }
    }
}

// Each view's swapchain is the runtime's recommended size, and what is drawn into its images
// reaches the runtime as one projection layer: the test runtime reads each view's released
// image back at xrEndFrame (VERGENCE_XR_TEST_DUMP).
TEST_F(XrSessionTest, DrawnViewsReachTheRuntimeAsAProjectionLayer) {
    const std::string dump = scratch_dir("xr_session_dump");
    setenv("VERGENCE_XR_TEST_DUMP", dump.c_str(), 1);
    start("xr_session_draw", {{"exit_after_frames", 2},
                              {"views",
                               {{{"recommended_width", 96}, {"recommended_height", 80}},
                                {{"recommended_width", 100}, {"recommended_height", 84}}}}});
    run(100, -1, true);
    unsetenv("VERGENCE_XR_TEST_DUMP");
    ASSERT_EQ(frames_.size(), 2u);
    const int sizes[2][2] = {{96, 80}, {100, 84}};
    const unsigned char colours[2][4] = {{255, 0, 0, 255}, {0, 0, 255, 255}};
    for (int frame = 0; frame < 2; ++frame) {
        for (int v = 0; v < 2; ++v) {
            const std::string bytes =
                file_text(dump + "/frame_" + std::to_string(frame) + "_view_" + std::to_string(v) + ".rgba");
            const std::string header = std::to_string(sizes[v][0]) + " " + std::to_string(sizes[v][1]) + "\n";
            ASSERT_EQ(bytes.substr(0, header.size()), header) << "frame " << frame << " view " << v;
            const std::string pixels = bytes.substr(header.size());
            ASSERT_EQ(pixels.size(), static_cast<std::size_t>(sizes[v][0]) * sizes[v][1] * 4);
            for (std::size_t p = 0; p < pixels.size(); p += 4)
                for (int c = 0; c < 4; ++c)
                    ASSERT_EQ(static_cast<unsigned char>(pixels[p + c]), colours[v][c])
                        << "frame " << frame << " view " << v << " pixel " << p / 4;
        }
    }
}

}  // namespace
}  // namespace vergence::test
