// MPI for `mpirun -np N segflow calibrate ...`: the sweep's points are dealt out over the
// ranks (point k to rank k mod N), each rank runs its share as local `segflow dem` processes, and
// after a barrier rank 0 reads every point and fits. The ranks exchange nothing but the barrier and
// a failure count: the points' files are the gathered result, so the run folder must be on a file
// system every rank sees (as for the SLURM array). Without MPI in the build, or when the process
// was not started by mpirun, this is a one-rank session and costs nothing.
#pragma once

namespace segflow::calibrate {

class MpiSession {
 public:
  MpiSession();  // initialises MPI only when launched by an MPI starter (and built with MPI)
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool active() const { return active_; }
  // Waits for every rank; returns the sum of `failures` over the ranks.
  long long all_failures(long long failures) const;

 private:
  bool active_ = false;
  int rank_ = 0, size_ = 1;
};

// True when this build can use MPI.
bool mpi_built();

}  // namespace segflow::calibrate
