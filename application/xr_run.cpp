#include "application/xr_run.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "application/options.h"
#include "application/push_feeds.h"
#include "devices/device_identity.h"
#include "runtime/display/xr_display.h"
#include "sims/devices/simulated_controller.h"
#include "sims/devices/simulated_source.h"

namespace vergence::application {
namespace {

using runtime::xr::EyeView;
using runtime::xr::HandInput;
using runtime::xr::InputState;
using runtime::xr::Located;

// The simulated gamepad's 11-byte report (sims/devices/simulated_controller.h): x, y, z, rz
// as 16-bit little-endian, the hat (8: centred, its null state) and padding, 16 buttons.
std::vector<std::uint8_t> gamepad_report(const HandInput& h) {
    std::vector<std::uint8_t> r(11, 0);
    auto axis = [&r](int i, double v) {
        const auto s = static_cast<std::int16_t>(std::lround(std::clamp(v, -1.0, 1.0) * 32767.0));
        r[2 * i] = static_cast<std::uint8_t>(static_cast<std::uint16_t>(s) & 0xff);
        r[2 * i + 1] = static_cast<std::uint8_t>(static_cast<std::uint16_t>(s) >> 8);
    };
    axis(0, h.thumb_x);
    axis(1, -h.thumb_y);  // HID's y grows downwards, OpenXR's upwards
    r[8] = 0x08;
    std::uint16_t buttons = 0;
    auto set = [&buttons](int button, bool on) {
        if (on) buttons |= static_cast<std::uint16_t>(1u << (button - 1));
    };
    set(1, h.a);
    set(4, h.b);
    set(5, h.squeeze > 0.5f);
    set(8, h.trigger > 0.5f);
    set(10, h.menu);
    r[9] = static_cast<std::uint8_t>(buttons & 0xff);
    r[10] = static_cast<std::uint8_t>(buttons >> 8);
    return r;
}

devices::Pose tracking_pose(const Located& l, const glm::dvec3& offset) {
    devices::Pose p;
    p.position = l.position + offset;
    p.orientation = l.orientation;
    if (l.position_valid) p.validity |= devices::kPositionValid;
    if (l.orientation_valid) p.validity |= devices::kOrientationValid;
    return p;
}

nlohmann::json views_json(const std::vector<EyeView>& views) {
    nlohmann::json out = nlohmann::json::array();
    for (const EyeView& v : views)
        out.push_back(
            {{"position", {v.position.x, v.position.y, v.position.z}},
             {"orientation", {v.orientation.x, v.orientation.y, v.orientation.z, v.orientation.w}},
             {"fov", {{"left", v.angle_left}, {"right", v.angle_right}, {"up", v.angle_up}, {"down", v.angle_down}}}});
    return out;
}

}  // namespace

// ---- the devices ----

struct XrInputs::Queues {
    PoseFeed head, aim[2], grip[2];
    std::unique_ptr<HidFeed> buttons[2];
    std::vector<std::uint8_t> last_report[2];
};

XrInputs::XrInputs(sims::SimulatedSource& source) : q_(std::make_shared<Queues>()) {
    auto pose = [&source](const std::string& path, const std::string& role, const std::string& what,
                          const PoseFeed& feed) {
        devices::DeviceDescriptor d;
        d.path = path;
        d.name = "OpenXR " + what;
        d.role = role;
        d.transport = devices::TransportKind::pose;
        source.add(d, [&feed, role]() -> Result<devices::Transport> { return feed.transport(role); });
    };
    pose("xr:head", "head", "head (the VIEW space)", q_->head);
    const char* sides[2] = {"left", "right"};
    for (int h = 0; h < 2; ++h) {
        const std::string side = sides[h];
        pose("xr:" + side + "/aim", side, side + " controller's aim pose", q_->aim[h]);
        pose("xr:" + side + "/grip", side + "-grip", side + " controller's grip pose", q_->grip[h]);
        devices::HidDeviceInfo info;
        info.path = "xr:" + side;
        info.name = "OpenXR " + side + " controller";
        info.bus = 6;  // BUS_VIRTUAL
        info.vendor = 0x1209;  // pid.codes' test product, as the simulated gamepad
        info.product = 0x0001;
        q_->buttons[h] = std::make_unique<HidFeed>(info, sims::controller_descriptor());
        devices::DeviceDescriptor d = devices::hid_descriptor(info);
        d.role = side + "-controller";
        d.usage_page = 0x01;  // Generic Desktop: Gamepad
        d.usage = 0x05;
        source.add(d, [feed = q_->buttons[h].get()]() -> Result<devices::Transport> { return feed->transport(); });
    }
}

XrInputs::~XrInputs() = default;

void XrInputs::publish(const InputState& in, Time t) {
    auto push = [t, this](PoseFeed& feed, const Located& l) {
        if (!l.position_valid && !l.orientation_valid) return;
        devices::PoseReading r;
        r.arrival = t;
        r.sample.time = t;
        r.sample.pose = tracking_pose(l, offset_);
        r.sample.origin = devices::PoseOrigin::exact;
        feed.push(r);
    };
    push(q_->head, in.head);
    for (int h = 0; h < 2; ++h) {
        const HandInput& hand = in.hands[h];
        if (!hand.active) continue;
        push(q_->aim[h], hand.aim);
        push(q_->grip[h], hand.grip);
        // A report when something changed, as a HID gamepad sends them.
        std::vector<std::uint8_t> report = gamepad_report(hand);
        if (report == q_->last_report[h]) continue;
        q_->last_report[h] = report;
        q_->buttons[h]->push(devices::HidReport{t, std::move(report)});
    }
}

// ---- the pacers ----

void XrPacer::keep(const XrFrameRecord& f, Time epoch) {
    frame_ = f;
    frames_.push_back(f);
    if (writer_)
        if (auto s = writer_->write(f.display_time - epoch, f); !s) {
            std::fprintf(stderr, "%s: warning: %s; the recording's XR frames stop here\n", program_name(),
                         s.error().message.c_str());
            writer_.reset();
        }
}

Status XrPacer::record(const std::string& session_dir) {
    auto w = XrFramesWriter::create(session_dir + "/" + kSessionXrFrames);
    if (!w) return w.error();
    writer_ = std::move(*w);
    return {};
}

std::string XrPacer::stats_text(const std::string& runtime, const std::string& version,
                                const std::vector<std::string>& states, std::int64_t submitted) const {
    nlohmann::json xr;
    // As `vergence xr-info --json` names the runtime; a replay's is null: no runtime ran.
    if (runtime.empty()) xr["runtime"] = nullptr;
    else xr["runtime"] = {{"name", runtime}, {"version", version}};
    xr["frames_submitted"] = submitted;
    xr["states"] = states;
    nlohmann::json frames = nlohmann::json::array();
    for (const XrFrameRecord& f : frames_) {
        frames.push_back({{"predicted_display_time_ns", f.predicted_display_time},
                          {"predicted_display_period_ns", f.predicted_display_period},
                          {"should_render", f.should_render},
                          {"views", views_json(f.views)}});
        if (f.wait_to_end_ms >= 0) frames.back()["wait_to_end_ms"] = f.wait_to_end_ms;
    }
    xr["frames"] = std::move(frames);
    return xr.dump();
}

namespace {

class LivePacer final : public XrPacer {
public:
    LivePacer(runtime::XrDisplay& display, XrInputs& inputs, Time epoch, double rest_distance_m)
        : display_(display), inputs_(inputs) {
        epoch_ = epoch;
        offset_ = runtime::xr_tracking_offset(display.session().base_space(), rest_distance_m);
        inputs_.set_offset(offset_);
        const auto size = display.session().view_size(0);
        width_ = size.first;
        height_ = size.second;
    }

    std::optional<Time> wait_frame() override {
        note_wait_to_end();
        const std::optional<Time> t = display_.wait_frame();
        if (!t) return std::nullopt;
        const runtime::xr::Frame& f = display_.frame();
        XrFrameRecord r;
        r.display_time = f.display_time;
        r.predicted_display_time = f.predicted_display_time;
        r.predicted_display_period = f.predicted_display_period;
        r.should_render = f.should_render;
        r.width = width_;
        r.height = height_;
        r.base_space = display_.session().base_space();
        r.views = f.views;
        keep(r, epoch_);
        input_ = display_.session().sync_input(f);
        log_events();
        return t;
    }
    void after_drain() override {
        if (input_) inputs_.publish(*input_, frame_.display_time);
        else if (!warned_) {
            std::fprintf(stderr, "%s: warning: the headset's controllers: %s\n", program_name(),
                         input_.error().message.c_str());
            warned_ = true;
        }
    }
    void pulse(runtime::xr::Hand hand, std::int64_t duration_ns, float amplitude) override {
        if (auto s = display_.session().pulse(hand, duration_ns, amplitude); !s && !warned_) {
            std::fprintf(stderr, "%s: warning: %s\n", program_name(), s.error().message.c_str());
            warned_ = true;
        }
    }
    std::string stats_json() const override {
        const runtime::xr::Session& s = display_.session();
        return stats_text(s.runtime_name(), s.runtime_version(), s.states(), s.frames_submitted());
    }
    Status close() override {
        note_wait_to_end();
        display_.close(2'000'000'000);
        log_events();
        if (display_.error()) return *display_.error();
        return {};
    }

private:
    // Each session state entered and each controller's interaction profile, once, as it comes.
    void log_events() {
        const std::vector<std::string>& states = display_.session().states();
        for (; logged_states_ < states.size(); ++logged_states_)
            std::fprintf(stderr, "%s: OpenXR session %s\n", program_name(), states[logged_states_].c_str());
        if (!input_) return;
        for (int h = 0; h < 2; ++h) {
            const std::string& profile = input_->hands[h].profile;
            if (profile == profiles_[h]) continue;
            profiles_[h] = profile;
            std::fprintf(stderr, "%s: OpenXR %s controller: %s\n", program_name(), h == 0 ? "left" : "right",
                         profile.empty() ? "none" : profile.c_str());
        }
    }

    // The frame before has ended (or the run has): its wait-to-end time is known.
    void note_wait_to_end() {
        if (!frames_.empty() && frames_.back().wait_to_end_ms < 0)
            frames_.back().wait_to_end_ms = static_cast<double>(display_.wait_to_end()) / 1e6;
    }

    runtime::XrDisplay& display_;
    XrInputs& inputs_;
    Result<InputState> input_ = InputState{};
    bool warned_ = false;
    std::size_t logged_states_ = 0;
    std::string profiles_[2];
};

class ReplayPacer final : public XrPacer {
public:
    ReplayPacer(std::vector<XrFrameRecord> frames, Clock& clock, Time epoch, double rest_distance_m)
        : recorded_(std::move(frames)), clock_(clock) {
        epoch_ = epoch;
        offset_ = runtime::xr_tracking_offset(recorded_.front().base_space, rest_distance_m);
        width_ = recorded_.front().width;
        height_ = recorded_.front().height;
    }
    std::string stats_json() const override { return stats_text("", "", {}, submitted_); }

    // The clock stands where the live run's did when the frame began: the previous frame's
    // display time, by which every sample of the frames before it had arrived.
    std::optional<Time> wait_frame() override {
        if (next_ >= recorded_.size()) return std::nullopt;
        XrFrameRecord f = recorded_[next_];
        clock_.sleep_until(next_ == 0 ? epoch_ : epoch_ + recorded_[next_ - 1].display_time);
        f.display_time += epoch_;
        ++next_;
        ++submitted_;  // the frames a replay renders stand for those the run submitted
        keep(f, epoch_);
        return f.display_time;
    }

private:
    std::vector<XrFrameRecord> recorded_;
    Clock& clock_;
    std::size_t next_ = 0;
};

}  // namespace

Result<std::unique_ptr<XrPacer>> XrPacer::live(runtime::XrDisplay& display, XrInputs& inputs, Time epoch,
                                               double rest_distance_m) {
    return std::unique_ptr<XrPacer>(new LivePacer(display, inputs, epoch, rest_distance_m));
}

Result<std::unique_ptr<XrPacer>> XrPacer::replay(const std::string& session_dir, Clock& clock, Time epoch,
                                                 double rest_distance_m) {
    auto frames = read_xr_frames(session_dir + "/" + kSessionXrFrames);
    if (!frames) return frames.error();
    for (const std::string& w : frames->warnings) std::fprintf(stderr, "%s: warning: %s\n", program_name(), w.c_str());
    return std::unique_ptr<XrPacer>(new ReplayPacer(std::move(frames->frames), clock, epoch, rest_distance_m));
}

}  // namespace vergence::application
