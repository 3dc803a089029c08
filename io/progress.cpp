#include "io/progress.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>

namespace segflow::io {

ProgressLine::ProgressLine(std::string label)
    : label_(std::move(label)), tty_(::isatty(::fileno(stdout)) == 1), every_(std::getenv("CI") ? 30.0 : 5.0),
      start_(Clock::now()), last_(start_) {}

double ProgressLine::elapsed() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

void ProgressLine::update(double fraction, const std::string& detail) {
  const double since = std::chrono::duration<double>(Clock::now() - last_).count();
  if (since < (tty_ ? 0.25 : every_)) return;
  print(fraction, detail, false);
}

void ProgressLine::finish(const std::string& detail) { print(1.0, detail, true); }

void ProgressLine::print(double fraction, const std::string& detail, bool final) {
  const double t = elapsed();
  char eta[32] = "";
  if (!final && fraction > 1e-6) std::snprintf(eta, sizeof eta, "  ETA %.0f s", t * (1.0 - fraction) / fraction);
  std::printf("%s  %s %5.1f %%  %s  (%.1f s)%s%s", tty_ ? "\r" : "", label_.c_str(), 100.0 * fraction, detail.c_str(), t,
              eta, tty_ && !final ? "   " : "\n");
  std::fflush(stdout);
  last_ = Clock::now();
}

void PhaseProgress::operator()(const char* phase, double t, double t_end) {
  if (!line_ && finished_ == phase) return;  // the closing call after a line already finished
  if (!line_ || phase_ != phase) {
    if (line_) line_->finish(detail(t_end, t_end));
    phase_ = phase;
    line_ = std::make_unique<ProgressLine>(prefix_ + phase);
    t0_ = t;
  }
  const double frac = t_end > t0_ ? (t - t0_) / (t_end - t0_) : 1.0;
  if (t >= t_end) {
    line_->finish(detail(t, t_end));
    line_.reset();
    finished_ = phase_;
    phase_.clear();
  } else {
    line_->update(frac, detail(t, t_end));
  }
}

std::string PhaseProgress::detail(double t, double t_end) const {
  const double wall = line_->elapsed();
  const double rate = wall > 0 ? (t - t0_) / dt_ / wall : 0.0;
  char b[160];
  std::snprintf(b, sizeof b, "t = %7.3f / %.3f s   %8.0f steps/s   %6.2f M particle-steps/s", t, t_end, rate,
                rate * n_ / 1e6);
  return b;
}

}  // namespace segflow::io
