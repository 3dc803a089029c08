#include "dem/throughput.hpp"

#include <chrono>

namespace segflow::dem {

ThroughputRun measure_throughput(System& s, int steps, int threads) {
  const Counters c0 = s.counters();
  const Timers t0 = s.timers();
  const bool gpu = s.accelerated();
  const auto w0 = std::chrono::steady_clock::now();
  std::int64_t touching = 0;
  for (int k = 0; k < steps; ++k) {
    s.step();
    if (!gpu) touching += s.counters().touching;
  }
  if (gpu) (void)s.kinetic_energy();  // a reduction: waits for the device to finish
  ThroughputRun r;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  r.device = gpu ? "gpu" : "cpu";
  r.particles = s.size();
  r.steps = steps;
  r.threads = threads;
  const double ps = static_cast<double>(r.particles) * steps;
  r.particle_steps_per_s = ps / r.seconds;
  r.ns_per_particle_step = 1e9 * r.seconds / ps;
  r.split.integrate = s.timers().integrate - t0.integrate;
  r.split.neighbor = s.timers().neighbor - t0.neighbor;
  r.split.contacts = s.timers().contacts - t0.contacts;
  r.split.effects = s.timers().effects - t0.effects;
  r.rebuilds = s.counters().neighbor_builds - c0.neighbor_builds;
  r.contacts_per_particle = gpu ? 2.0 * static_cast<double>(s.counters().touching) / static_cast<double>(r.particles)
                                : 2.0 * static_cast<double>(touching) / ps;
  r.listed_per_particle = gpu ? 0.0 : 2.0 * static_cast<double>(s.counters().contacts - c0.contacts) / ps;
  r.data_bytes = gpu ? s.accelerator_bytes() : s.particles().bytes() + s.neighbors().bytes() + s.buffer_bytes();
  return r;
}

}  // namespace segflow::dem
