#include "calibrate/mpi_session.hpp"

#include <cstdlib>

#ifdef SEGFLOW_HAVE_MPI
#include <mpi.h>
#endif

namespace segflow::calibrate {

namespace {

// Open MPI, MPICH/Hydra and SLURM's PMI set these for the processes they start.
bool launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
    if (std::getenv(v)) return true;
  return false;
}

}  // namespace

bool mpi_built() {
#ifdef SEGFLOW_HAVE_MPI
  return true;
#else
  return false;
#endif
}

MpiSession::MpiSession() {
#ifdef SEGFLOW_HAVE_MPI
  if (!launched_by_mpi()) return;
  MPI_Init(nullptr, nullptr);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  active_ = true;
#endif
}

MpiSession::~MpiSession() {
#ifdef SEGFLOW_HAVE_MPI
  if (active_) MPI_Finalize();
#endif
}

long long MpiSession::all_failures(long long failures) const {
#ifdef SEGFLOW_HAVE_MPI
  if (active_) {
    long long total = 0;
    MPI_Allreduce(&failures, &total, 1, MPI_LONG_LONG, MPI_SUM, MPI_COMM_WORLD);
    return total;
  }
#endif
  return failures;
}

}  // namespace segflow::calibrate
