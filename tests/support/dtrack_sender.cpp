#include "tests/support/dtrack_sender.h"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <thread>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include "base/clock.h"
#include "base/time.h"

namespace vergence::test {

namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

// A number as DTrack prints it with `decimals` places; a value that rounds to zero is written
// 0, never -0, so that a frame's text depends on the value, not on a rounding's sign.
std::string fixed(double v, int decimals) {
    char b[64];
    std::snprintf(b, sizeof b, "%.*f", decimals, v);
    std::string s = b;
    if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
    return s;
}

bool any_holds(const std::vector<DtrackInterval>& intervals, double t_s) {
    for (const DtrackInterval& i : intervals)
        if (i.holds(t_s)) return true;
    return false;
}

std::string position_mm(const std::array<double, 3>& pos_m) {
    return fixed(pos_m[0] * 1000, 3) + " " + fixed(pos_m[1] * 1000, 3) + " " + fixed(pos_m[2] * 1000, 3);
}

// b0 ... b8: the matrix column by column (b0 b1 b2 is the first column).
std::string matrix_columns(const DtrackMat3& r) {
    std::string s;
    for (int c = 0; c < 3; ++c)
        for (int row = 0; row < 3; ++row) s += (s.empty() ? "" : " ") + fixed(r[row][c], 6);
    return s;
}

const std::string kZeroMatrix = "0.000000 0.000000 0.000000 0.000000 0.000000 0.000000 0.000000 0.000000 0.000000";

std::string body_blocks(const DtrackBodyConfig& b, double t_s, bool lost) {
    if (lost)
        return "[" + std::to_string(b.id) + " -1.000][0.000 0.000 0.000 0.0000 0.0000 0.0000][" + kZeroMatrix + "]";
    const DtrackPose p = b.pose ? b.pose(t_s) : DtrackPose{};
    const std::array<double, 3> a = dtrack_angles(p.rot);
    return "[" + std::to_string(b.id) + " " + fixed(b.quality, 3) + "][" + position_mm(p.pos_m) + " " + fixed(a[0], 4) +
           " " + fixed(a[1], 4) + " " + fixed(a[2], 4) + "][" + matrix_columns(p.rot) + "]";
}

std::string flystick_blocks(const DtrackFlystickConfig& f, int id, double t_s) {
    const bool lost = any_holds(f.lost, t_s);
    std::string s = "[" + std::to_string(id) + " " + (lost ? "-1.000" : "1.000") + " " + std::to_string(f.buttons) +
                    " " + std::to_string(f.joysticks) + "]";
    if (lost) {
        s += "[0.000 0.000 0.000][" + kZeroMatrix + "]";
    } else {
        const DtrackPose p = f.pose ? f.pose(t_s) : DtrackPose{};
        s += "[" + position_mm(p.pos_m) + "][" + matrix_columns(p.rot) + "]";
    }
    // Buttons as integers of 32 bits each (bit i = button i), then the joystick values.
    std::vector<std::uint32_t> words(static_cast<std::size_t>((f.buttons + 31) / 32), 0);
    for (const DtrackPress& press : f.presses)
        if (press.button >= 0 && press.button < f.buttons && press.when.holds(t_s))
            words[static_cast<std::size_t>(press.button / 32)] |= 1u << (press.button % 32);
    const std::vector<double> joy = f.joystick ? f.joystick(t_s) : std::vector<double>{};
    std::string tail;
    for (std::uint32_t w : words) tail += (tail.empty() ? "" : " ") + std::to_string(w);
    for (int j = 0; j < f.joysticks; ++j)
        tail += (tail.empty() ? "" : " ") + fixed(j < static_cast<int>(joy.size()) ? joy[j] : 0.0, 2);
    return s + "[" + tail + "]";
}

}  // namespace

DtrackMat3 dtrack_rotation(std::array<double, 3> axis, double angle_deg) {
    const double n = std::sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
    if (n == 0) return DtrackPose{}.rot;
    for (double& v : axis) v /= n;
    const double a = angle_deg / kDegPerRad, c = std::cos(a), s = std::sin(a), k = 1 - c;
    const double x = axis[0], y = axis[1], z = axis[2];
    return {{{c + x * x * k, x * y * k - z * s, x * z * k + y * s},
             {y * x * k + z * s, c + y * y * k, y * z * k - x * s},
             {z * x * k - y * s, z * y * k + x * s, c + z * z * k}}};
}

std::array<double, 3> dtrack_angles(const DtrackMat3& r) {
    // R = Rx(eta) Ry(theta) Rz(phi): r[0][2] = sin theta, r[1][2] = -sin eta cos theta,
    // r[2][2] = cos eta cos theta, r[0][1] = -cos theta sin phi, r[0][0] = cos theta cos phi.
    const double theta = std::asin(std::clamp(r[0][2], -1.0, 1.0));
    const double eta = std::atan2(-r[1][2], r[2][2]);
    const double phi = std::atan2(-r[0][1], r[0][0]);
    return {eta * kDegPerRad, theta * kDegPerRad, phi * kDegPerRad};
}

DtrackPoseScript dtrack_spinning(std::array<double, 3> pos_m, std::array<double, 3> axis, double angle0_deg,
                                 double deg_per_s) {
    return [=](double t_s) { return DtrackPose{pos_m, dtrack_rotation(axis, angle0_deg + deg_per_s * t_s)}; };
}

std::string dtrack_frame_text(const DtrackSenderConfig& config, std::uint32_t frame, double t_s, double ts_s) {
    const std::string nl = "\r\n";
    std::string s = "fr " + std::to_string(frame) + nl + "ts " + fixed(ts_s, 6) + nl;
    s += "6dcal " + std::to_string(config.bodies.size()) + nl;
    std::string blocks;
    int listed = 0;
    for (const DtrackBodyConfig& b : config.bodies) {
        const bool lost = any_holds(b.lost, t_s);
        if (lost && !config.list_lost_bodies) continue;
        blocks += (listed++ ? " " : "") + body_blocks(b, t_s, lost);
    }
    s += "6d " + std::to_string(listed) + (listed ? " " : "") + blocks + nl;
    if (!config.flysticks.empty()) {
        const std::string n = std::to_string(config.flysticks.size());
        s += "6df2 " + n + " " + n;
        for (std::size_t i = 0; i < config.flysticks.size(); ++i)
            s += " " + flystick_blocks(config.flysticks[i], static_cast<int>(i), t_s);
        s += nl;
    }
    if (config.with_3d || !config.markers.empty()) {
        s += "3d " + std::to_string(config.markers.size());
        for (const DtrackMarkerConfig& m : config.markers) {
            const std::array<double, 3> p = m.pos_m ? m.pos_m(t_s) : std::array<double, 3>{};
            s += " [" + std::to_string(m.id) + " " + fixed(m.quality, 3) + "][" + position_mm(p) + "]";
        }
        s += nl;
    }
    if (config.skip_line) s += "6dmt 0" + nl;
    return s;
}

struct DtrackSender::Impl {
    DtrackSenderConfig config;
    int fd = -1;
    sockaddr_in to{};
    std::FILE* log = nullptr;
    std::thread thread;
    std::atomic<bool> stopping{false};
    std::atomic<std::int64_t> sent{0};

    void run() {
        SteadyClock clock;
        const Time origin = clock.now();
        for (std::int64_t n = 0; !stopping; ++n) {
            const Time due = grid_time(origin, n, config.rate_hz);
            // Sleep in short steps so that stop() is prompt at any rate.
            while (!stopping && clock.now() < due) clock.sleep_until(std::min(due, clock.now() + 20 * kNanosPerMilli));
            if (stopping) break;
            // ts: the wall clock's seconds since midnight UTC.
            timeval tv{};
            ::gettimeofday(&tv, nullptr);
            const double ts = static_cast<double>(tv.tv_sec % 86400) + static_cast<double>(tv.tv_usec) * 1e-6;
            const double t_s = to_seconds(due - origin);
            const auto frame = static_cast<std::uint32_t>(config.first_frame + n);
            const std::string text = dtrack_frame_text(config, frame, t_s, ts);
            ::sendto(fd, text.data(), text.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
            ++sent;
            if (!log) continue;
            std::string plain;
            for (char ch : text)
                if (ch != '\r') plain.push_back(ch);
            std::fprintf(log, "frame %u %.17g %zu\n%s", frame, t_s, text.size(), plain.c_str());
            std::fflush(log);
        }
    }
};

Result<std::unique_ptr<DtrackSender>> DtrackSender::start(DtrackSenderConfig config) {
    auto impl = std::make_unique<Impl>();
    Impl& p = *impl;
    p.config = std::move(config);
    if (p.config.rate_hz <= 0) return Error{"dtrack_sender: the rate must be > 0 Hz"};
    if (p.config.port <= 0 || p.config.port > 65535)
        return Error{"dtrack_sender: port " + std::to_string(p.config.port) + " is not a UDP port"};
    p.fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (p.fd < 0) return Error{std::string("dtrack_sender: socket: ") + std::strerror(errno)};
    p.to.sin_family = AF_INET;
    p.to.sin_port = htons(static_cast<std::uint16_t>(p.config.port));
    p.to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (!p.config.log_path.empty()) {
        p.log = std::fopen(p.config.log_path.c_str(), "w");
        if (!p.log) {
            ::close(p.fd);
            return Error{"dtrack_sender: cannot write the log " + p.config.log_path + ": " + std::strerror(errno)};
        }
    }
    p.thread = std::thread([&p] { p.run(); });
    return std::unique_ptr<DtrackSender>(new DtrackSender(std::move(impl)));
}

DtrackSender::DtrackSender(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

DtrackSender::~DtrackSender() {
    stop();
    ::close(impl_->fd);
    if (impl_->log) std::fclose(impl_->log);
}

void DtrackSender::stop() {
    if (!impl_->thread.joinable()) return;
    impl_->stopping = true;
    impl_->thread.join();
}

std::int64_t DtrackSender::frames_sent() const { return impl_->sent; }

}  // namespace vergence::test
