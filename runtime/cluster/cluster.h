// One process of a cluster run under MPI (Open MPI's mpirun): its rank and the job's size, the
// frame's broadcast from rank 0 (the master) and the swap barrier before presenting. Only the
// frame loop's thread calls it. Failures end the whole job: abort() prints its line, naming
// the rank, and MPI_Abort takes every rank down with it, so no rank is left waiting for a
// message that will not come.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "base/result.h"

namespace vergence::runtime::cluster {

class Cluster {
public:
    // MPI is started (MPI_THREAD_FUNNELED: other threads exist, only this one calls MPI).
    // Outside mpirun, a job of one.
    static Result<std::unique_ptr<Cluster>> join();
    ~Cluster();  // MPI_Finalize
    Cluster(const Cluster&) = delete;
    Cluster& operator=(const Cluster&) = delete;

    int rank() const { return rank_; }
    int size() const { return size_; }
    bool master() const { return rank_ == 0; }
    // "rank 2 of 4 on HOST"
    std::string where() const;

    // Rank 0's bytes to every rank: rank 0 sends `bytes`, the others receive into it (its size,
    // then its bytes: two MPI_Bcast calls).
    void broadcast(std::vector<std::uint8_t>& bytes);
    // Every rank waits here until all have come (MPI_Barrier): the walls swap together.
    void barrier();
    // Whether every rank's `ok` is true (MPI_Allreduce of a logical and).
    bool all(bool ok);
    // Ends the job: `message` on stderr with this rank named, then MPI_Abort.
    [[noreturn]] void abort(const std::string& message);

private:
    Cluster(int rank, int size) : rank_(rank), size_(size) {}
    int rank_ = 0, size_ = 1;
};

}  // namespace vergence::runtime::cluster
