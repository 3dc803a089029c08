// How fast a System steps: `steps` steps timed from its current state (on its device), with the
// time split into the sections the System times, the neighbour rebuilds, the contacts per particle
// (counted every step on the CPU; on a GPU from the last step, a synchronisation per step would
// cost more than it tells) and the bytes its state holds. `segflow bench dem` reports it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "dem/system.hpp"

namespace segflow::dem {

struct ThroughputRun {
  std::size_t particles = 0;
  int steps = 0, threads = 0;
  std::string device = "cpu";
  double seconds = 0.0, particle_steps_per_s = 0.0, ns_per_particle_step = 0.0;
  Timers split;                       // the System's sections over the timed steps [s]
  std::int64_t rebuilds = 0;
  double contacts_per_particle = 0.0;  // touching pairs x 2 / particles
  double listed_per_particle = 0.0;    // neighbour-list entries x 2 / particles (CPU; not counted on the GPU)
  std::size_t data_bytes = 0;         // particles, list and buffers (CPU) or device memory (GPU)
};

ThroughputRun measure_throughput(System& s, int steps, int threads);

}  // namespace segflow::dem
