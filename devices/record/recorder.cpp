#include "devices/record/recorder.h"

#include <algorithm>
#include <cctype>
#include <functional>
#include <optional>

#include "base/version.h"
#include "devices/record/candump.h"
#include "devices/record/hid_recorder.h"
#include "devices/record/tum.h"
#include "devices/record/usb_log.h"

namespace vergence::devices::record {
namespace {

// Each wrapper forwards to the transport it wraps and writes what comes back. A failing
// write is reported once through the recorder and the stream goes on unrecorded.
using Report = std::function<void(const std::string&)>;

// A stream file's writer for as long as its writes succeed: the first failure is reported
// and the writer dropped, so that the device goes on, unrecorded.
template <class W>
class StreamWriter {
public:
    StreamWriter(std::optional<W> w, Report report) : w_(std::move(w)), report_(std::move(report)) {}
    // Calls f(writer) while there is a writer; f returns the write's Status.
    template <class F>
    void write(F&& f) {
        if (!w_) return;
        if (const Status s = f(*w_); !s) {
            report_(s.error().message);
            w_.reset();
        }
    }

private:
    std::optional<W> w_;
    Report report_;
};

// What every wrapper holds: the transport `T` it wraps, the writer `W` of its stream, and the
// timeline time that stream times count from.
template <class T, class W>
class Recording : public T {
public:
    Recording(std::unique_ptr<T> inner, StreamWriter<W> w, Time base)
        : inner_(std::move(inner)), w_(std::move(w)), base_(base) {}

protected:
    std::unique_ptr<T> inner_;
    StreamWriter<W> w_;
    Time base_;
};

class RecordingHid final : public Recording<HidTransport, HidRecorderWriter> {
public:
    using Recording::Recording;
    const HidDeviceInfo& info() const override { return inner_->info(); }
    Result<std::vector<std::uint8_t>> report_descriptor() override { return inner_->report_descriptor(); }
    Result<std::optional<HidReport>> read(Duration timeout) override {
        auto r = inner_->read(timeout);
        if (r && *r) w_.write([&](HidRecorderWriter& w) { return w.event((*r)->arrival - base_, (*r)->data); });
        return r;
    }
    Status write(std::span<const std::uint8_t> report) override { return inner_->write(report); }
    Result<std::vector<std::uint8_t>> get_feature(std::uint8_t id, std::size_t length) override {
        auto r = inner_->get_feature(id, length);
        if (r) w_.write([&](HidRecorderWriter& w) { return w.feature(*r); });
        return r;
    }
    Status set_feature(std::span<const std::uint8_t> report) override { return inner_->set_feature(report); }
    std::string status() const override { return inner_->status(); }
};

class RecordingPose final : public Recording<PoseStream, TumWriter> {
public:
    using Recording::Recording;
    const std::string& name() const override { return inner_->name(); }
    Result<std::optional<PoseReading>> read(Duration timeout) override {
        auto r = inner_->read(timeout);
        if (r && *r) w_.write([&](TumWriter& w) { return w.write((*r)->sample.time - base_, (*r)->sample.pose); });
        return r;
    }
    std::string status() const override { return inner_->status(); }
};

class RecordingCan final : public Recording<CanTransport, CandumpWriter> {
public:
    using Recording::Recording;
    const std::string& interface_name() const override { return inner_->interface_name(); }
    Result<std::optional<CanFrame>> read(Duration timeout) override {
        auto r = inner_->read(timeout);
        if (r && *r)
            w_.write([&](CandumpWriter& w) { return w.write((*r)->arrival - base_, inner_->interface_name(), **r); });
        return r;
    }
    Status write(const CanFrame& f) override { return inner_->write(f); }
    Status set_filters(std::span<const CanFilter> filters) override { return inner_->set_filters(filters); }
};

class RecordingUsb final : public Recording<UsbTransport, UsbLogWriter> {
public:
    RecordingUsb(std::unique_ptr<UsbTransport> inner, StreamWriter<UsbLogWriter> w, Clock& clock, Time base)
        : Recording(std::move(inner), std::move(w), base), clock_(clock) {}
    const UsbDeviceInfo& info() const override { return inner_->info(); }
    Result<std::uint64_t> submit(const UsbTransfer& t) override {
        auto id = inner_->submit(t);
        if (id) w_.write([&](UsbLogWriter& w) { return w.submitted(clock_.now() - base_, *id, t); });
        return id;
    }
    Result<std::optional<UsbCompletion>> next_completion(Duration timeout) override {
        auto c = inner_->next_completion(timeout);
        if (c && *c) w_.write([&](UsbLogWriter& w) { return w.completed((*c)->completed - base_, **c); });
        return c;
    }

private:
    Clock& clock_;  // submissions are stamped when they are made
};

// The writer of a stream file just created, or none (reported) when it could not be.
template <class W>
StreamWriter<W> opened(Result<W> r, const Report& report) {
    if (!r) {
        report(r.error().message);
        return {std::nullopt, report};
    }
    return {std::move(*r), report};
}

}  // namespace

Result<std::unique_ptr<SessionRecorder>> SessionRecorder::create(const std::string& dir, Clock& clock, Time base,
                                                                 std::vector<std::string> demo_command) {
    std::unique_ptr<SessionRecorder> r(new SessionRecorder(dir, clock, base));
    r->session_.software = std::string("vergence ") + kVersion;
    r->session_.clock_base_ns = base;
    r->session_.demo = std::move(demo_command);
    if (auto s = write_session(dir, r->session_); !s) return s.error();
    return r;
}

std::string SessionRecorder::unique_id(const DeviceDescriptor& d) const {
    std::string base = !d.role.empty() ? d.role : d.name;
    std::string id;
    for (char c : base) id += std::isalnum(static_cast<unsigned char>(c)) ? static_cast<char>(std::tolower(c)) : '-';
    if (id.empty()) id = "device";
    std::string candidate = id;
    for (int n = 2;; ++n) {
        const bool taken = std::any_of(session_.devices.begin(), session_.devices.end(),
                                       [&](const SessionDevice& s) { return s.id == candidate; });
        if (!taken) return candidate;
        candidate = id + "-" + std::to_string(n);
    }
}

void SessionRecorder::note(const std::string& m) {
    std::lock_guard lock(mutex_);
    messages_.push_back(m);
}

Transport SessionRecorder::wrap(const DeviceDescriptor& d, Transport t) {
    SessionDevice dev;
    dev.id = unique_id(d);
    dev.descriptor = d;
    Report report = [this, id = dev.id](const std::string& m) { note("recording " + id + ": " + m); };
    const std::string stem = dir_ + "/" + dev.id;
    if (t.hid) {
        dev.stream = dev.id + ".hid";
        auto desc = t.hid->report_descriptor();
        StreamWriter<HidRecorderWriter> w{std::nullopt, report};
        if (desc) w = opened(HidRecorderWriter::create(stem + ".hid", t.hid->info(), *desc), report);
        else report("cannot read the report descriptor: " + desc.error().message);
        t.hid = std::make_unique<RecordingHid>(std::move(t.hid), std::move(w), base_);
    } else if (t.pose) {
        dev.stream = dev.id + ".tum";
        dev.velocities = dev.id + ".velocity";
        t.pose = std::make_unique<RecordingPose>(
            std::move(t.pose), opened(TumWriter::create(stem + ".tum", stem + ".velocity"), report), base_);
    } else if (t.can) {
        dev.stream = dev.id + ".log";
        dev.interface = t.can->interface_name();
        t.can = std::make_unique<RecordingCan>(std::move(t.can), opened(CandumpWriter::create(stem + ".log"), report),
                                               base_);
    } else if (t.usb) {
        dev.stream = dev.id + ".usb";
        t.usb = std::make_unique<RecordingUsb>(
            std::move(t.usb), opened(UsbLogWriter::create(stem + ".usb", t.usb->info()), report), clock_, base_);
    }
    session_.devices.push_back(dev);
    if (auto s = write_session(dir_, session_); !s) report(s.error().message);
    return t;
}

Status SessionRecorder::finish(Time end, std::int64_t frames) {
    // Divided, not multiplied by 1e-9: the quotient is the double nearest the nanoseconds'
    // decimal value, which JSON then prints as that value (12.655555556, not 12.655555556000001)
    // and reads back to the same nanoseconds.
    session_.duration_s = static_cast<double>(end - base_) / 1e9;
    session_.frames = frames;
    return write_session(dir_, session_);
}

std::vector<std::string> SessionRecorder::take_messages() {
    std::lock_guard lock(mutex_);
    std::vector<std::string> out;
    out.swap(messages_);
    return out;
}

}  // namespace vergence::devices::record
