#include "application/cluster_run.h"

#include <algorithm>

#include "application/app_client.h"
#include "devices/hub.h"
#include "runtime/cluster/cluster.h"

namespace vergence::application {

ClusterMaster::ClusterMaster(AppClient& client, runtime::cluster::Cluster& cluster, devices::DeviceHub& hub, Time epoch)
    : client_(client), cluster_(cluster), recorder_(std::make_unique<devices::mirror::HubRecorder>(hub)) {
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
    last_bytes_ = bytes_.size();
    max_bytes_ = std::max(max_bytes_, last_bytes_);
    cluster_.broadcast(bytes_);
    client_.frame(timing);
}

bool ClusterMaster::running() const { return client_.running(); }

void ClusterMaster::end(const LoopCounts& counts) {
    recorder_.reset();  // the hub closes next; the recorder lets go of it first
    ClusterFrame f;
    f.end = true;
    f.counts = counts;
    bytes_ = encode_cluster_frame(f);
    cluster_.broadcast(bytes_);
}

LoopCounts run_worker(AppClient& client, runtime::cluster::Cluster& cluster, devices::mirror::MirrorSource& mirror) {
    std::vector<std::uint8_t> bytes;
    for (;;) {
        cluster.broadcast(bytes);
        auto f = decode_cluster_frame(bytes);
        if (!f) cluster.abort(f.error().message);
        if (f->end) return f->counts;
        client.set_epoch(f->epoch);
        for (runtime::Key k : f->keys) client.on_key(k);
        client.set_mouse(f->mouse);
        mirror.feed(f->devices);
        client.begin_frame(f->timing);
        for (const auto& [step, t] : f->steps) client.fixed_update(step, t, f->step_dt_s);
        client.frame(f->timing);
        if (client.error()) cluster.abort(client.error()->message);
    }
}

}  // namespace vergence::application
