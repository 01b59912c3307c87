#include "application/push_feeds.h"

#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <optional>

namespace vergence::application {
namespace {

// A queue one thread fills and a device's reader empties, waiting at most its timeout.
template <class T>
class Items {
public:
    void push(T item) {
        {
            const std::lock_guard lock(mutex_);
            items_.push_back(std::move(item));
        }
        ready_.notify_one();
    }
    std::optional<T> pop(Duration timeout) {
        std::unique_lock lock(mutex_);
        if (items_.empty() && timeout > 0) ready_.wait_for(lock, std::chrono::nanoseconds(timeout));
        if (items_.empty()) return std::nullopt;
        T item = std::move(items_.front());
        items_.pop_front();
        return item;
    }

private:
    std::mutex mutex_;
    std::condition_variable ready_;
    std::deque<T> items_;
};

}  // namespace

struct PoseFeed::Queue : Items<devices::PoseReading> {
    mutable std::mutex status_mutex;
    std::string status;
};
struct HidFeed::Queue : Items<devices::HidReport> {
    mutable std::mutex status_mutex;
    std::string status;
};

namespace {

class PushPose final : public devices::PoseStream {
public:
    PushPose(std::string name, std::shared_ptr<PoseFeed::Queue> q) : name_(std::move(name)), q_(std::move(q)) {}
    const std::string& name() const override { return name_; }
    Result<std::optional<devices::PoseReading>> read(Duration timeout) override { return q_->pop(timeout); }
    std::string status() const override {
        const std::lock_guard lock(q_->status_mutex);
        return q_->status;
    }

private:
    std::string name_;
    std::shared_ptr<PoseFeed::Queue> q_;
};

class PushHid final : public devices::HidTransport {
public:
    PushHid(devices::HidDeviceInfo info, std::vector<std::uint8_t> descriptor, std::shared_ptr<HidFeed::Queue> q)
        : info_(std::move(info)), descriptor_(std::move(descriptor)), q_(std::move(q)) {}
    const devices::HidDeviceInfo& info() const override { return info_; }
    Result<std::vector<std::uint8_t>> report_descriptor() override { return descriptor_; }
    Result<std::optional<devices::HidReport>> read(Duration timeout) override { return q_->pop(timeout); }
    Status write(std::span<const std::uint8_t>) override { return {}; }  // these pads have no output reports
    Result<std::vector<std::uint8_t>> get_feature(std::uint8_t, std::size_t) override {
        return Error{info_.name + " has no feature reports"};
    }
    Status set_feature(std::span<const std::uint8_t>) override { return Error{info_.name + " has no feature reports"}; }
    std::string status() const override {
        const std::lock_guard lock(q_->status_mutex);
        return q_->status;
    }

private:
    devices::HidDeviceInfo info_;
    std::vector<std::uint8_t> descriptor_;
    std::shared_ptr<HidFeed::Queue> q_;
};

}  // namespace

PoseFeed::PoseFeed() : q_(std::make_shared<Queue>()) {}
PoseFeed::~PoseFeed() = default;
void PoseFeed::push(const devices::PoseReading& reading) { q_->push(reading); }
void PoseFeed::set_status(const std::string& status) {
    const std::lock_guard lock(q_->status_mutex);
    q_->status = status;
}
devices::Transport PoseFeed::transport(const std::string& name) const {
    devices::Transport t;
    t.pose = std::make_unique<PushPose>(name, q_);
    return t;
}

HidFeed::HidFeed(devices::HidDeviceInfo info, std::vector<std::uint8_t> descriptor)
    : info_(std::move(info)), descriptor_(std::move(descriptor)), q_(std::make_shared<Queue>()) {}
HidFeed::~HidFeed() = default;
void HidFeed::push(devices::HidReport report) { q_->push(std::move(report)); }
void HidFeed::set_status(const std::string& status) {
    const std::lock_guard lock(q_->status_mutex);
    q_->status = status;
}
devices::Transport HidFeed::transport() const {
    devices::Transport t;
    t.hid = std::make_unique<PushHid>(info_, descriptor_, q_);
    return t;
}

}  // namespace vergence::application
