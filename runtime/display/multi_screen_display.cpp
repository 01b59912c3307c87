#include "runtime/display/multi_screen_display.h"

#include "runtime/render/compositor.h"

namespace vergence::runtime {

using stereo::OutputMode;

struct MultiScreenDisplay::Screen {
    ScreenOutputOptions options;
    StereoOutput output;
    std::unique_ptr<RenderTarget> frame, right;  // the composed frame (quad-buffer: left, right eye)
    Image image;
    GLuint window_fbo = 0, window_fbo_right = 0;  // in the screen's window context: reads frame
};

Result<std::unique_ptr<MultiScreenDisplay>> MultiScreenDisplay::create(const MultiScreenDisplayOptions& options) {
    if (options.screens.empty()) return Error{"a multi-screen display needs at least one screen"};
    std::unique_ptr<MultiScreenDisplay> d(new MultiScreenDisplay(options.windows, options.capture || !options.windows));
    if (options.windows) {
        for (const ScreenOutputOptions& s : options.screens) {
            WindowOptions wo;
            wo.size = stereo::composed_extent(s.mode, s.eye_size);
            wo.title = options.title + ": " + s.name;
            wo.quad_buffer = s.mode == OutputMode::quad_buffer;
            wo.on_key = options.on_key;
            wo.position = s.position;
            wo.monitor = s.monitor;
            wo.fullscreen = s.fullscreen;
            wo.share = d->contexts_.empty() ? nullptr : d->contexts_.front().get();
            auto c = create_window_context(wo);
            if (!c) return Error{"screen " + s.name + ": " + c.error().message};
            d->contexts_.push_back(std::move(*c));
        }
    } else {
        auto c = create_headless_context();
        if (!c) return c.error();
        d->contexts_.push_back(std::move(*c));
    }
    d->contexts_.front()->make_current();  // every screen's outputs live in the first context
    for (const ScreenOutputOptions& s : options.screens) {
        auto out = StereoOutput::create(s.eye_size, s.mode, options.single_pass);
        if (!out) return out.error();
        d->screens_.push_back(std::unique_ptr<Screen>(new Screen{s, std::move(*out), nullptr, nullptr, {}, 0, 0}));
    }
    return d;
}

MultiScreenDisplay::MultiScreenDisplay(bool windows, bool capture) : windows_(windows), capture_(capture) {}

MultiScreenDisplay::~MultiScreenDisplay() {
    // Each window's framebuffers are its own context's; the rest belongs to the first.
    for (std::size_t i = 0; windows_ && i < screens_.size() && i < contexts_.size(); ++i) {
        contexts_[i]->make_current();
        const GLuint fbos[] = {screens_[i]->window_fbo, screens_[i]->window_fbo_right};
        glDeleteFramebuffers(2, fbos);
    }
    if (!contexts_.empty()) contexts_.front()->make_current();
    screens_.clear();
}

std::string MultiScreenDisplay::description() const {
    return contexts_.front()->description() + " (" + std::to_string(screens_.size()) +
           (screens_.size() == 1 ? " screen)" : " screens)");
}

std::string MultiScreenDisplay::screen_name(std::size_t screen) const { return screens_.at(screen)->options.name; }

bool MultiScreenDisplay::single_pass() const { return screens_.front()->output.single_pass(); }

void MultiScreenDisplay::begin_frame(Time) { contexts_.front()->poll_events(); }

std::span<const View> MultiScreenDisplay::views(const ViewRequest& request) {
    views_.clear();
    view_of_.clear();
    for (std::size_t s = 0; s < screens_.size(); ++s) {
        const stereo::EyeViews& eyes = s < request.screens.size() ? request.screens[s] : request.eyes;
        const std::span<const View> v = screens_[s]->output.views(eyes);
        for (std::size_t j = 0; j < v.size(); ++j) {
            View view = v[j];
            view.screen = s;
            views_.push_back(view);
            view_of_.emplace_back(s, j);
        }
    }
    return views_;
}

void MultiScreenDisplay::compose() {
    for (auto& s : screens_) {
        const stereo::Extent size = s->output.frame_size();
        auto target = [&](std::unique_ptr<RenderTarget>& t) -> RenderTarget& {
            if (!t || t->size() != size) t = std::make_unique<RenderTarget>(size, RenderTarget::Format::rgba8);
            return *t;
        };
        if (s->output.mode() == OutputMode::quad_buffer)
            s->output.compose_eyes(target(s->frame).framebuffer(), target(s->right).framebuffer(), size);
        else s->output.compose(target(s->frame).framebuffer(), size, false);
    }
}

// Headless, the composed frame; in a window, its back buffer (a quad-buffer window's left).
const Image* MultiScreenDisplay::frame_image(std::size_t screen) {
    if (!capture_) return nullptr;
    Screen& s = *screens_.at(screen);
    if (!windows_) {
        read_pixels(s.frame->framebuffer(), s.frame->size(), s.image, GL_COLOR_ATTACHMENT0);
        return &s.image;
    }
    contexts_[screen]->make_current();
    glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
    read_pixels(0, contexts_[screen]->framebuffer_extent(), s.image, s.right ? GL_BACK_LEFT : GL_BACK);
    contexts_.front()->make_current();
    return &s.image;
}

const Image& MultiScreenDisplay::view_image(std::size_t i) {
    const auto [screen, view] = view_of_.at(i);
    return screens_[screen]->output.view_image(view);
}

// Once the frame has finished in the first context, each window copies its screen's frame (a
// texture of that context, shared) into its back buffer, scaled to the window's framebuffer,
// and finishes too: what a window shows is then what frame_image reads back from it.
void MultiScreenDisplay::finish() {
    glFinish();
    if (!windows_) return;
    auto copy = [](GLuint& fbo, const RenderTarget& from, GLenum draw_buffer, stereo::Extent to) {
        if (!fbo) {
            glGenFramebuffers(1, &fbo);
            glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
            glFramebufferTexture2D(GL_READ_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, from.texture(), 0);
        }
        glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
        glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
        glDrawBuffer(draw_buffer);
        const stereo::Extent size = from.size();
        glBlitFramebuffer(0, 0, size.width, size.height, 0, 0, to.width, to.height, GL_COLOR_BUFFER_BIT,
                          size == to ? GL_NEAREST : GL_LINEAR);
    };
    for (std::size_t i = 0; i < screens_.size(); ++i) {
        Screen& s = *screens_[i];
        contexts_[i]->make_current();
        const stereo::Extent to = contexts_[i]->framebuffer_extent();
        if (s.right) {
            copy(s.window_fbo, *s.frame, GL_BACK_LEFT, to);
            copy(s.window_fbo_right, *s.right, GL_BACK_RIGHT, to);
        } else {
            copy(s.window_fbo, *s.frame, GL_BACK, to);
        }
        glFinish();
    }
    contexts_.front()->make_current();
}

// Every window swaps, one after the other.
void MultiScreenDisplay::present() {
    if (!windows_) return;
    for (auto& c : contexts_) c->swap_buffers();
}

stereo::Extent MultiScreenDisplay::output_extent(std::size_t screen) const {
    if (windows_) return contexts_.at(screen)->framebuffer_extent();
    return screens_.at(screen)->output.frame_size();
}

MouseState MultiScreenDisplay::mouse() const { return contexts_.front()->mouse(); }

bool MultiScreenDisplay::close_requested() const {
    for (const auto& c : contexts_)
        if (c->close_requested()) return true;
    return false;
}

}  // namespace vergence::runtime
