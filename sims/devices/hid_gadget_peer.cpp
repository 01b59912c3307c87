#include "sims/devices/hid_gadget_peer.h"

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <set>

namespace vergence::sims {

Status HidGadgetPeer::start(Time epoch) {
    fd_ = ::open(path_.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd_ < 0) return Error{path_ + ": " + std::strerror(errno)};
    written_.assign(reports_.size(), 0);
    thread_ = std::thread([this, epoch] {
        for (std::size_t i = 0; i < reports_.size() && !stop_; ++i) {
            clock_.sleep_until(epoch + reports_[i].t);
            const auto& data = reports_[i].data;
            for (;;) {
                if (stop_) return;
                const ssize_t n = ::write(fd_, data.data(), data.size());
                if (n == static_cast<ssize_t>(data.size())) break;
                if (n < 0 && errno == EAGAIN) {
                    // The previous report has not gone out yet (or nobody polls): wait.
                    pollfd p{fd_, POLLOUT, 0};
                    ::poll(&p, 1, 20);
                    continue;
                }
                error_ = path_ + ": write: " + (n < 0 ? std::strerror(errno) : "short");
                stop_ = true;
                return;
            }
            written_[i] = clock_.now();
            done_.fetch_add(1);
        }
    });
    return {};
}

bool HidGadgetPeer::wait() {
    if (thread_.joinable()) thread_.join();
    return error_.empty() && done_.load() == reports_.size();
}

void HidGadgetPeer::stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
}

std::vector<RawHidReport> scripted_reports(const SimulatedHidConfig& config) {
    VirtualClock clock(0);
    auto t = SimulatedHidTransport::create(config, clock, 0);
    if (!t) return {};
    std::set<Time> times;
    for (const HidStep& s : config.script) times.insert(s.t);
    for (const RawHidReport& r : config.raw_reports) times.insert(r.t);
    std::vector<RawHidReport> out;
    for (Time at : times) {
        clock.set(at);
        while (auto r = (*t)->read(0).value()) out.push_back({r->arrival, r->data});
    }
    return out;
}

}  // namespace vergence::sims
