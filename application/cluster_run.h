// A cluster run (--cluster under mpirun; docs/ARCHITECTURE.md "Clusters"): rank 0, the master,
// alone opens devices, reads recordings and owns the clock; each frame it sends every rank the
// frame's inputs (ClusterFrame: the frame's timing, the fixed steps to run, the keys and mouse
// of its window, and what its device hub did, devices/mirror/hub_mirror.h), and every rank runs
// the same update from them: its hub mirrors the master's, its application steps the same
// steps, so the scene is the same on every node without being sent. Each rank draws its own
// screens; a barrier before presenting keeps the walls on one frame.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "application/cluster_frame.h"

namespace vergence::runtime::cluster {
class Cluster;
}  // namespace vergence::runtime::cluster
namespace vergence::devices {
class DeviceHub;
}  // namespace vergence::devices

namespace vergence::application {

class AppClient;

// What each frame of a cluster run cost this rank: the frame's broadcast (the master sending,
// a worker waiting for it and receiving), the swap barrier, and the message's bytes.
struct ClusterFrameCost {
    double broadcast_ms = 0, barrier_ms = 0;
    std::size_t bytes = 0;
};
struct ClusterCosts {
    std::vector<ClusterFrameCost> frames;
    // stats.json's "cluster" object, as JSON text: this rank, the job's size, each frame's costs.
    std::string json(int rank, int ranks) const;
};

// The master's side of each frame, around the run's own client: when the slot opens it applies
// the keys typed since the last frame and drains the devices; each fixed step is noted; before
// the frame is drawn its inputs go to every rank. The master's mouse and keys reach its own
// client the way they reach the others', so every rank updates alike.
class ClusterMaster final : public runtime::FrameClient {
public:
    ClusterMaster(AppClient& client, runtime::cluster::Cluster& cluster, devices::DeviceHub& hub, Time epoch,
                  ClusterCosts& costs);
    ~ClusterMaster() override;

    void begin_frame(const runtime::FrameTiming& timing) override;
    void fixed_update(std::int64_t step, Time t, double dt_s) override;
    void frame(const runtime::FrameTiming& timing) override;
    bool running() const override;

    // A key typed in the master's window: it acts at the next frame, on every rank.
    void key(runtime::Key k) { typed_.push_back(k); }
    // The loop is over: the recorder lets go of the hub, which may close now.
    void release_hub() { recorder_.reset(); }
    // The run is over: every rank is told, with the loop's counts, and whether it failed.
    void end(LoopCounts counts, bool failed);
    // The largest frame message sent (bytes), from the costs it kept.
    std::size_t max_bytes() const;

private:
    AppClient& client_;
    runtime::cluster::Cluster& cluster_;
    std::unique_ptr<devices::mirror::HubRecorder> recorder_;
    ClusterFrame next_;
    std::vector<runtime::Key> typed_;
    ClusterCosts& costs_;
    std::vector<std::uint8_t> bytes_;
};

// A worker's run: the master's frames as they come, each updated and drawn as the master's
// was, until the end; `counts` are the frames run so far, then the master's. A malformed frame,
// a sample for a device the mirror does not know (this rank would draw other frames) or an
// error of this rank's ends the job through `fail` (which does not return).
void run_worker(AppClient& client, runtime::cluster::Cluster& cluster, devices::mirror::MirrorSource& mirror,
                ClusterCosts& costs, LoopCounts& counts, const std::function<void(const std::string&)>& fail);

}  // namespace vergence::application
