#include "application/cluster_run.h"

#include <algorithm>
#include <chrono>

#include <nlohmann/json.hpp>

#include "application/app_client.h"
#include "devices/hub.h"
#include "runtime/cluster/cluster.h"

namespace vergence::application {

namespace {

// The broadcast, timed on the steady clock, its cost a new frame's.
void timed_broadcast(runtime::cluster::Cluster& cluster, std::vector<std::uint8_t>& bytes, ClusterCosts& costs) {
    const auto t0 = std::chrono::steady_clock::now();
    cluster.broadcast(bytes);
    ClusterFrameCost c;
    c.broadcast_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    c.bytes = bytes.size();
    costs.frames.push_back(c);
}

}  // namespace

std::string ClusterCosts::json(int rank, int ranks) const {
    nlohmann::json j;
    j["rank"] = rank;
    j["ranks"] = ranks;
    nlohmann::json per = nlohmann::json::array();
    for (const ClusterFrameCost& c : frames)
        per.push_back({{"broadcast_ms", c.broadcast_ms}, {"barrier_ms", c.barrier_ms}, {"bytes", c.bytes}});
    j["per_frame"] = std::move(per);
    return j.dump();
}

ClusterMaster::ClusterMaster(AppClient& client, runtime::cluster::Cluster& cluster, devices::DeviceHub& hub, Time epoch,
                             ClusterCosts& costs)
    : client_(client), cluster_(cluster), recorder_(std::make_unique<devices::mirror::HubRecorder>(hub)),
      costs_(costs) {
    next_.epoch = epoch;
}

ClusterMaster::~ClusterMaster() = default;

void ClusterMaster::begin_frame(const runtime::FrameTiming& timing) {
    next_.keys = std::move(typed_);
    typed_.clear();
    for (runtime::Key k : next_.keys) client_.on_key(k);
    next_.mouse = client_.window_mouse();
    client_.set_mouse(next_.mouse);
    client_.begin_frame(timing);
    next_.devices = recorder_->take();
    next_.steps.clear();
}

void ClusterMaster::fixed_update(std::int64_t step, Time t, double dt_s) {
    next_.steps.emplace_back(step, t);
    next_.step_dt_s = dt_s;
    client_.fixed_update(step, t, dt_s);
}

void ClusterMaster::frame(const runtime::FrameTiming& timing) {
    next_.timing = timing;
    bytes_ = encode_cluster_frame(next_);
    timed_broadcast(cluster_, bytes_, costs_);
    client_.frame(timing);
}

bool ClusterMaster::running() const { return client_.running(); }

std::size_t ClusterMaster::max_bytes() const {
    std::size_t most = 0;
    for (const ClusterFrameCost& c : costs_.frames) most = std::max(most, c.bytes);
    return most;
}

void ClusterMaster::end(LoopCounts counts, bool failed) {
    recorder_.reset();
    ClusterFrame f;
    f.end = true;
    counts.master_failed = failed;
    f.counts = counts;
    bytes_ = encode_cluster_frame(f);
    cluster_.broadcast(bytes_);
}

void run_worker(AppClient& client, runtime::cluster::Cluster& cluster, devices::mirror::MirrorSource& mirror,
                ClusterCosts& costs, LoopCounts& counts, const std::function<void(const std::string&)>& fail) {
    std::vector<std::uint8_t> bytes;
    for (;;) {
        timed_broadcast(cluster, bytes, costs);
        auto f = decode_cluster_frame(bytes);
        if (!f) fail(f.error().message);
        if (f->end) {
            costs.frames.pop_back();  // the end is no frame
            counts = f->counts;
            return;
        }
        client.set_epoch(f->epoch);
        for (runtime::Key k : f->keys) client.on_key(k);
        client.set_mouse(f->mouse);
        mirror.feed(f->devices);
        client.begin_frame(f->timing);
        for (const auto& [step, t] : f->steps) client.fixed_update(step, t, f->step_dt_s);
        client.frame(f->timing);
        counts.frames = f->timing.index + 1;
        if (client.error()) fail(client.error()->message);
        if (mirror.dropped() > 0)
            fail("frame " + std::to_string(f->timing.index) + ": " + std::to_string(mirror.dropped()) +
                 " of the master's samples or statuses were for devices this rank's mirror does not know; its "
                 "frames would not be the master's");
    }
}

}  // namespace vergence::application
