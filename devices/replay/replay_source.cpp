#include "devices/replay/replay_source.h"

#include <algorithm>
#include <deque>

namespace vergence::devices::replay {
namespace {

// Waits for a recorded time on the clock, the way live transports wait for data: returns
// true when `due` has come (sleeping at most `timeout` for it).
bool wait_for(Clock& clock, Time due, Duration timeout) {
    const Time now = clock.now();
    if (due <= now) return true;
    if (timeout <= 0) return false;
    clock.sleep_until(std::min(due, now + timeout));
    return due <= clock.now();
}

// A stream whose recording is over reads as a quiet device does: nothing, after the whole
// `timeout`.
void wait_out(Clock& clock, Duration timeout) {
    if (timeout > 0) clock.sleep_until(clock.now() + timeout);
}

class ReplayHid final : public HidTransport {
public:
    ReplayHid(HidDeviceInfo info, record::HidRecordedDevice rec, Clock& clock, Time start)
        : info_(std::move(info)), rec_(std::move(rec)), clock_(clock), start_(start) {}
    const HidDeviceInfo& info() const override { return info_; }
    Result<std::vector<std::uint8_t>> report_descriptor() override { return rec_.descriptor; }
    Result<std::optional<HidReport>> read(Duration timeout) override {
        if (next_ >= rec_.events.size()) {
            wait_out(clock_, timeout);
            return std::optional<HidReport>();
        }
        const Time due = start_ + rec_.events[next_].t;
        if (!wait_for(clock_, due, timeout)) return std::optional<HidReport>();
        HidReport r{due, rec_.events[next_].data};
        ++next_;
        return std::optional<HidReport>(std::move(r));
    }
    Status write(std::span<const std::uint8_t>) override { return {}; }  // a recording has no one to hear
    Result<std::vector<std::uint8_t>> get_feature(std::uint8_t id, std::size_t length) override {
        const auto it = rec_.features.find(id);
        if (it == rec_.features.end()) return Error{"the recording holds no feature report " + std::to_string(id)};
        std::vector<std::uint8_t> out = it->second;
        if (out.size() > length) out.resize(length);
        return out;
    }
    Status set_feature(std::span<const std::uint8_t>) override { return {}; }

private:
    HidDeviceInfo info_;
    record::HidRecordedDevice rec_;
    Clock& clock_;
    Time start_;
    std::size_t next_ = 0;
};

class ReplayPose final : public PoseStream {
public:
    ReplayPose(std::string name, record::TumTrajectory tr, Clock& clock, Time start)
        : name_(std::move(name)), tr_(std::move(tr)), clock_(clock), start_(start) {}
    const std::string& name() const override { return name_; }
    Result<std::optional<PoseReading>> read(Duration timeout) override {
        if (next_ >= tr_.poses.size()) {
            wait_out(clock_, timeout);
            return std::optional<PoseReading>();
        }
        PoseSample s = tr_.poses[next_];
        s.time += start_;
        if (!wait_for(clock_, s.time, timeout)) return std::optional<PoseReading>();
        ++next_;
        return std::optional<PoseReading>(PoseReading{s.time, s});
    }

private:
    std::string name_;
    record::TumTrajectory tr_;
    Clock& clock_;
    Time start_;
    std::size_t next_ = 0;
};

class ReplayCan final : public CanTransport {
public:
    ReplayCan(std::string iface, record::CanLog log, Clock& clock, Time start)
        : iface_(std::move(iface)), log_(std::move(log)), clock_(clock), start_(start) {
        // Logs written by candump carry absolute times: play them from their first frame.
        if (!log_.entries.empty()) offset_ = log_.entries.front().t;
    }
    const std::string& interface_name() const override { return iface_; }
    Result<std::optional<CanFrame>> read(Duration timeout) override {
        while (next_ < log_.entries.size()) {
            const Time due = start_ + (log_.entries[next_].t - offset_);
            if (!wait_for(clock_, due, timeout)) return std::optional<CanFrame>();
            CanFrame f = log_.entries[next_++].frame;
            f.arrival = due;
            if (filters_pass(filters_, f)) return std::optional<CanFrame>(f);
        }
        wait_out(clock_, timeout);
        return std::optional<CanFrame>();
    }
    Status write(const CanFrame&) override { return {}; }
    Status set_filters(std::span<const CanFilter> filters) override {
        filters_.assign(filters.begin(), filters.end());
        return {};
    }

private:
    std::string iface_;
    record::CanLog log_;
    Clock& clock_;
    Time start_;
    Duration offset_ = 0;
    std::size_t next_ = 0;
    std::vector<CanFilter> filters_;
};

// Matches the driver's submissions against the recorded ones, in order, and completes them
// with the recorded results at the recorded times. A driver that asks for something else
// than the recording holds gets an error naming the line.
class ReplayUsb final : public UsbTransport {
public:
    ReplayUsb(UsbDeviceInfo info, record::UsbLog log, std::string origin, Clock& clock, Time start)
        : info_(std::move(info)), log_(std::move(log)), origin_(std::move(origin)), clock_(clock), start_(start) {
        for (const auto& e : log_.entries)
            if (const auto* c = std::get_if<record::UsbCompleteEntry>(&e)) completions_[c->id] = *c;
    }
    const UsbDeviceInfo& info() const override { return info_; }
    Result<std::uint64_t> submit(const UsbTransfer& t) override {
        while (cursor_ < log_.entries.size() && !std::holds_alternative<record::UsbSubmitEntry>(log_.entries[cursor_]))
            ++cursor_;
        if (cursor_ >= log_.entries.size())
            return Error{"replay of " + origin_ + " has no more transfers (the driver submitted " +
                         record::format_usb_transfer(t) + ")"};
        const auto& s = std::get<record::UsbSubmitEntry>(log_.entries[cursor_++]);
        const bool same = s.transfer.type == t.type && s.transfer.endpoint == t.endpoint &&
                          (t.type != UsbTransferType::control || s.transfer.setup == t.setup) &&
                          (t.in() || s.transfer.data == t.data);
        if (!same)
            return Error{where(origin_, s.line) + "the replay diverged: the driver submitted " +
                         record::format_usb_transfer(t) + ", the recording has " +
                         record::format_usb_transfer(s.transfer)};
        const std::uint64_t id = next_id_++;
        const auto it = completions_.find(s.id);
        if (it != completions_.end()) pending_.push_back({id, it->second});
        return id;
    }
    Result<std::optional<UsbCompletion>> next_completion(Duration timeout) override {
        if (pending_.empty()) {
            wait_out(clock_, timeout);
            return std::optional<UsbCompletion>();
        }
        // The earliest recorded completion among those submitted.
        auto best = std::min_element(pending_.begin(), pending_.end(),
                                     [](const auto& a, const auto& b) { return a.second.t < b.second.t; });
        const Time due = start_ + best->second.t;
        if (!wait_for(clock_, due, timeout)) return std::optional<UsbCompletion>();
        UsbCompletion c{best->first, due, best->second.status, best->second.data};
        pending_.erase(best);
        return std::optional<UsbCompletion>(std::move(c));
    }

private:
    UsbDeviceInfo info_;
    record::UsbLog log_;
    std::string origin_;
    Clock& clock_;
    Time start_;
    std::size_t cursor_ = 0;
    std::uint64_t next_id_ = 1;
    std::map<std::uint64_t, record::UsbCompleteEntry> completions_;
    std::deque<std::pair<std::uint64_t, record::UsbCompleteEntry>> pending_;
};

}  // namespace

Result<std::unique_ptr<ReplaySource>> ReplaySource::open(const std::string& dir, Clock& clock, Time start) {
    auto session = record::read_session(dir);
    if (!session) return session.error();
    std::unique_ptr<ReplaySource> src(new ReplaySource(clock, start));
    src->session_ = *session;
    // A session that never wrote its end was cut short: a pose stream may then hold one pose
    // more than its velocity sidecar (the writer was stopped between the two lines).
    const bool cut_short = !session->finished();
    bool any_record = false;
    for (const record::SessionDevice& dev : session->devices) {
        Stream st;
        st.device = dev;
        const std::string path = dir + "/" + dev.stream;
        auto keep = [&](const std::vector<std::string>& w) {
            src->warnings_.insert(src->warnings_.end(), w.begin(), w.end());
        };
        auto ends = [&](Duration t) {  // the time of this stream's last record
            if (!any_record || t > src->duration_) {
                src->duration_ = t;
                src->last_stream_ = dev.stream;
            }
            any_record = true;
        };
        switch (dev.descriptor.transport) {
            case TransportKind::hid: {
                auto rec = record::read_hid_recording(path);
                if (!rec) return rec.error();
                keep(rec->warnings);
                if (rec->devices.size() != 1)
                    return Error{path + ": holds " + std::to_string(rec->devices.size()) +
                                 " devices; a session stream holds one"};
                st.hid = std::move(rec->devices.front());
                if (!st.hid->events.empty()) ends(st.hid->events.back().t);
                break;
            }
            case TransportKind::pose: {
                auto tr = record::read_tum(
                    path,
                    dev.velocities.empty() ? std::nullopt : std::optional<std::string>(dir + "/" + dev.velocities),
                    cut_short);
                if (!tr) return tr.error();
                keep(tr->warnings);
                if (!tr->poses.empty()) ends(tr->poses.back().time);
                st.poses = std::move(*tr);
                break;
            }
            case TransportKind::can: {
                auto log = record::read_candump(path, /*recorded=*/true);
                if (!log) return log.error();
                keep(log->warnings);
                if (!log->entries.empty()) ends(log->entries.back().t - log->entries.front().t);
                st.can = std::move(*log);
                break;
            }
            case TransportKind::usb: {
                auto log = record::read_usb_log(path, /*recorded=*/true);
                if (!log) return log.error();
                keep(log->warnings);
                Duration last = 0;
                for (const auto& e : log->entries) std::visit([&](const auto& x) { last = std::max(last, x.t); }, e);
                if (!log->entries.empty()) ends(last);
                st.usb = std::move(*log);
                break;
            }
        }
        src->streams_.push_back(std::move(st));
    }
    return src;
}

std::vector<HotplugEvent> ReplaySource::poll(Time) {
    std::vector<HotplugEvent> out;
    if (announced_) return out;
    announced_ = true;
    for (const Stream& s : streams_) {
        if (!only_role_.empty() && s.device.descriptor.role != only_role_) continue;
        DeviceDescriptor d = s.device.descriptor;
        d.source = "replay";
        d.path = "replay:" + s.device.id;
        out.push_back({HotplugEvent::Kind::added, d});
    }
    return out;
}

std::unique_ptr<CanTransport> make_replay_can(std::string interface, record::CanLog log, Clock& clock, Time start) {
    return std::make_unique<ReplayCan>(std::move(interface), std::move(log), clock, start);
}

Result<Transport> ReplaySource::open(const DeviceDescriptor& d) {
    for (const Stream& s : streams_) {
        if ("replay:" + s.device.id != d.path) continue;
        Transport t;
        if (s.hid) {
            HidDeviceInfo info = s.hid->info;
            info.path = d.path;
            info.serial = s.device.descriptor.serial;
            t.hid = std::make_unique<ReplayHid>(info, *s.hid, clock_, start_);
        } else if (s.poses) {
            t.pose = std::make_unique<ReplayPose>(s.device.id, *s.poses, clock_, start_);
        } else if (s.can) {
            t.can = std::make_unique<ReplayCan>(s.device.interface.empty() ? s.device.id : s.device.interface, *s.can,
                                                clock_, start_);
        } else if (s.usb) {
            UsbDeviceInfo info = s.usb->info;
            info.path = d.path;
            t.usb = std::make_unique<ReplayUsb>(info, *s.usb, s.device.stream, clock_, start_);
        }
        return t;
    }
    return Error{"no such device in the session"};
}

}  // namespace vergence::devices::replay
