#include "runtime/cluster/cluster.h"

// MPI's C API only: Open MPI's (deprecated) C++ bindings would need libmpi_cxx.
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#include <unistd.h>

#include <climits>
#include <cstdio>

namespace vergence::runtime::cluster {

Result<std::unique_ptr<Cluster>> Cluster::join() {
    int provided = 0;
    if (MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS)
        return Error{"--cluster: MPI_Init_thread failed (is this run under mpirun?)"};
    // Errors return codes instead of ending the process unannounced; abort() ends the job.
    MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
    int rank = 0, size = 1;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    return std::unique_ptr<Cluster>(new Cluster(rank, size));
}

Cluster::~Cluster() { MPI_Finalize(); }

std::string Cluster::where() const {
    char host[256] = {};
    ::gethostname(host, sizeof host - 1);
    return "rank " + std::to_string(rank_) + " of " + std::to_string(size_) + " on " + host;
}

void Cluster::broadcast(std::vector<std::uint8_t>& bytes) {
    std::uint64_t n = bytes.size();
    if (MPI_Bcast(&n, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD) != MPI_SUCCESS) abort("the frame's broadcast failed");
    if (n > static_cast<std::uint64_t>(INT_MAX)) abort("a frame's inputs of " + std::to_string(n) + " bytes");
    if (rank_ != 0) bytes.resize(n);
    if (n > 0 && MPI_Bcast(bytes.data(), static_cast<int>(n), MPI_BYTE, 0, MPI_COMM_WORLD) != MPI_SUCCESS)
        abort("the frame's broadcast failed");
}

void Cluster::barrier() {
    if (MPI_Barrier(MPI_COMM_WORLD) != MPI_SUCCESS) abort("the swap barrier failed");
}

bool Cluster::all(bool ok) {
    int mine = ok ? 1 : 0, every = 0;
    if (MPI_Allreduce(&mine, &every, 1, MPI_INT, MPI_LAND, MPI_COMM_WORLD) != MPI_SUCCESS)
        abort("the ranks could not agree");
    return every != 0;
}

void Cluster::abort(const std::string& message) {
    std::fprintf(stderr, "vergence: %s: %s; ending the cluster job\n", where().c_str(), message.c_str());
    std::fflush(stderr);
    MPI_Abort(MPI_COMM_WORLD, 1);
    std::_Exit(1);  // MPI_Abort does not return; should it, the job ends here all the same
}

}  // namespace vergence::runtime::cluster
