// The progress line of long runs: on a terminal, one line rewritten in place ('\r') at most four
// times a second; otherwise (a log, CI) a plain line every few seconds (30 s when CI is set).
// Each line shows the label, the caller's detail (time, rates, a conserved quantity) and the ETA
// extrapolated from the fraction done.
#pragma once

#include <chrono>
#include <cstddef>
#include <memory>
#include <string>

namespace segflow::io {

class ProgressLine {
 public:
  explicit ProgressLine(std::string label);
  void update(double fraction, const std::string& detail);  // fraction of the work done, in [0, 1]
  void finish(const std::string& detail);                   // the last line, always printed
  double elapsed() const;

 private:
  using Clock = std::chrono::steady_clock;
  void print(double fraction, const std::string& detail, bool final);
  std::string label_;
  bool tty_;
  double every_;
  Clock::time_point start_, last_;
};

// The progress of a run in phases of simulated time (a DEM run's preparation and shear): a
// ProgressLine per phase with the simulated time, steps/s and particle-steps/s since the phase
// began in this process. Called with (phase, t, t_end); the call with t >= t_end closes the phase.
class PhaseProgress {
 public:
  PhaseProgress(std::string prefix, std::size_t particles, double dt)
      : prefix_(std::move(prefix)), n_(static_cast<double>(particles)), dt_(dt) {}
  void operator()(const char* phase, double t, double t_end);

 private:
  std::string detail(double t, double t_end) const;
  std::string prefix_;
  double n_, dt_;
  std::unique_ptr<ProgressLine> line_;
  std::string phase_, finished_;
  double t0_ = 0.0;
};

}  // namespace segflow::io
