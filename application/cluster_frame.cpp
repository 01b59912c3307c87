#include "application/cluster_frame.h"

#include <cstring>
#include <string>

namespace vergence::application {
namespace {

constexpr std::uint32_t kMagic = 0x31465643;  // "CVF1" little-endian
constexpr std::uint32_t kMaxSteps = 4096;
constexpr std::uint32_t kMaxKeys = 4096;
constexpr int kKeyCount = static_cast<int>(runtime::Key::quit) + 1;

class Writer {
public:
    explicit Writer(std::vector<std::uint8_t>& out) : out_(out) {}
    template <typename T>
    void put(T v) {
        static_assert(std::is_trivially_copyable_v<T> && sizeof(T) <= 8);
        // Little-endian byte by byte, as the hub's delta is.
        std::uint64_t u = 0;
        std::memcpy(&u, &v, sizeof(T));
        for (std::size_t i = 0; i < sizeof(T); ++i) out_.push_back(static_cast<std::uint8_t>(u >> (8 * i)));
    }

private:
    std::vector<std::uint8_t>& out_;
};

class Reader {
public:
    explicit Reader(std::span<const std::uint8_t> in) : in_(in) {}
    template <typename T>
    Status get(T& v, const char* what) {
        if (in_.size() - at_ < sizeof(T))
            return Error{"cluster frame: cut short at byte " + std::to_string(at_) + " (" + what + ")"};
        std::uint64_t u = 0;
        for (std::size_t i = 0; i < sizeof(T); ++i) u |= std::uint64_t{in_[at_ + i]} << (8 * i);
        std::memcpy(&v, &u, sizeof(T));
        at_ += sizeof(T);
        return {};
    }
    std::size_t at() const { return at_; }
    std::span<const std::uint8_t> rest() const { return in_.subspan(at_); }
    Error bad(const std::string& what) const {
        return Error{"cluster frame: " + what + " at byte " + std::to_string(at_)};
    }

private:
    std::span<const std::uint8_t> in_;
    std::size_t at_ = 0;
};

}  // namespace

std::vector<std::uint8_t> encode_cluster_frame(const ClusterFrame& f) {
    std::vector<std::uint8_t> out;
    Writer w(out);
    w.put(kMagic);
    w.put(static_cast<std::uint8_t>(f.end ? (f.counts.master_failed ? 2 : 1) : 0));
    if (f.end) {
        for (std::int64_t v : {f.counts.frames, f.counts.fixed_steps, f.counts.dropped_steps, f.counts.late_frames,
                               f.counts.dropped_slots, f.counts.last_display_time, std::int64_t{f.counts.stop_signal}})
            w.put(v);
        return out;
    }
    for (std::int64_t v : {f.timing.index, f.timing.slot, f.timing.slot_open, f.timing.display_time,
                           f.timing.dropped_slots, std::int64_t{f.timing.fixed_steps}, f.epoch})
        w.put(v);
    w.put(f.step_dt_s);
    w.put(static_cast<std::uint32_t>(f.steps.size()));
    for (const auto& [step, t] : f.steps) {
        w.put(step);
        w.put(t);
    }
    w.put(static_cast<std::uint32_t>(f.keys.size()));
    for (runtime::Key k : f.keys) w.put(static_cast<std::uint8_t>(k));
    w.put(static_cast<std::uint8_t>(f.mouse.has_value()));
    if (f.mouse) {
        const runtime::MouseState& m = *f.mouse;
        w.put(m.x);
        w.put(m.y);
        w.put(static_cast<std::int32_t>(m.window.width));
        w.put(static_cast<std::int32_t>(m.window.height));
        w.put(static_cast<std::uint8_t>(m.left | m.right << 1 | m.middle << 2));
    }
    devices::mirror::encode(f.devices, out);
    return out;
}

Result<ClusterFrame> decode_cluster_frame(std::span<const std::uint8_t> bytes) {
    ClusterFrame f;
    Reader r(bytes);
    std::uint32_t magic = 0;
    if (auto s = r.get(magic, "magic"); !s) return s.error();
    if (magic != kMagic) return r.bad("not a Vergence cluster frame (magic)");
    std::uint8_t end = 0;
    if (auto s = r.get(end, "end"); !s) return s.error();
    if (end > 2) return r.bad("end flag " + std::to_string(end));
    f.end = end != 0;
    f.counts.master_failed = end == 2;
    if (f.end) {
        std::int64_t signal = 0;
        for (std::int64_t* v : {&f.counts.frames, &f.counts.fixed_steps, &f.counts.dropped_steps, &f.counts.late_frames,
                                &f.counts.dropped_slots, &f.counts.last_display_time, &signal})
            if (auto s = r.get(*v, "counts"); !s) return s.error();
        if (signal < 0 || signal > 64) return r.bad("signal " + std::to_string(signal));
        f.counts.stop_signal = static_cast<int>(signal);
        if (!r.rest().empty()) return r.bad("bytes after the end");
        return f;
    }
    std::int64_t fixed_steps = 0;
    for (std::int64_t* v : {&f.timing.index, &f.timing.slot, &f.timing.slot_open, &f.timing.display_time,
                            &f.timing.dropped_slots, &fixed_steps, &f.epoch})
        if (auto s = r.get(*v, "timing"); !s) return s.error();
    if (auto s = r.get(f.step_dt_s, "step"); !s) return s.error();
    std::uint32_t n = 0;
    if (auto s = r.get(n, "steps"); !s) return s.error();
    if (n > kMaxSteps || n * 16ull > r.rest().size()) return r.bad(std::to_string(n) + " fixed steps");
    if (fixed_steps != n) return r.bad("fixed step count " + std::to_string(fixed_steps) + " for " + std::to_string(n));
    f.timing.fixed_steps = static_cast<int>(n);
    f.steps.resize(n);
    for (auto& [step, t] : f.steps) {
        if (auto s = r.get(step, "step"); !s) return s.error();
        if (auto s = r.get(t, "step time"); !s) return s.error();
    }
    if (auto s = r.get(n, "keys"); !s) return s.error();
    if (n > kMaxKeys || n > r.rest().size()) return r.bad(std::to_string(n) + " keys");
    for (std::uint32_t i = 0; i < n; ++i) {
        std::uint8_t k = 0;
        if (auto s = r.get(k, "key"); !s) return s.error();
        if (k >= kKeyCount) return r.bad("key " + std::to_string(k));
        f.keys.push_back(static_cast<runtime::Key>(k));
    }
    std::uint8_t has_mouse = 0;
    if (auto s = r.get(has_mouse, "mouse"); !s) return s.error();
    if (has_mouse > 1) return r.bad("mouse flag " + std::to_string(has_mouse));
    if (has_mouse) {
        runtime::MouseState m;
        std::int32_t w = 0, h = 0;
        std::uint8_t buttons = 0;
        if (auto s = r.get(m.x, "mouse"); !s) return s.error();
        if (auto s = r.get(m.y, "mouse"); !s) return s.error();
        if (auto s = r.get(w, "mouse"); !s) return s.error();
        if (auto s = r.get(h, "mouse"); !s) return s.error();
        if (auto s = r.get(buttons, "mouse"); !s) return s.error();
        if (buttons > 7) return r.bad("mouse buttons " + std::to_string(buttons));
        m.window = {w, h};
        m.left = buttons & 1;
        m.right = buttons & 2;
        m.middle = buttons & 4;
        f.mouse = m;
    }
    const std::size_t at = r.at();
    auto delta = devices::mirror::decode(r.rest());
    if (!delta) return Error{"cluster frame: devices, from byte " + std::to_string(at) + ": " + delta.error().message};
    f.devices = std::move(*delta);
    return f;
}

}  // namespace vergence::application
