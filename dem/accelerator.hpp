// An accelerator advances a System's state somewhere else (the CUDA backend, dem/cuda/): System
// owns it, hands it each step, and brings its own host copy of the state up to date only when a
// caller reads that state (synchronize()). The physics is the same kernels either way: an
// accelerator calls contact.hpp, effects.hpp and particle_steps.hpp on its own data layout.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>

namespace segflow::dem {

class System;
struct StepInputs;
struct StepState;
struct Timers;

class Accelerator {
 public:
  virtual ~Accelerator() = default;
  // One step (step_driver.hpp) of the accelerator's state with the System's parameters of this
  // step, its phases timed into `timers`.
  virtual void step(const StepInputs& in, Timers& timers) = 0;
  // The step state where it is advanced (host memory: the clock and the counters are current
  // without a download; the lid and the heights as of the last step).
  virtual const StepState& state() const = 0;
  // Writes the state (particles in the accelerator's order, lid, species heights, spring,
  // counters, rebuild state) into `host`; with_list also the half neighbour list with its springs.
  virtual void download(System& host, bool with_list) = 0;
  // System::refresh() there: predicted velocities = current ones, a fresh neighbour list, forces
  // without a history update.
  virtual void refresh(const StepInputs& in, Timers& timers) = 0;
  virtual double kinetic_energy() = 0;  // reduced where the state lives [J]
  virtual const char* name() const = 0;
  virtual std::size_t bytes() const = 0;  // memory held where the state lives
};

// The slot in System: moving a System moves its accelerator; copying one that has an accelerator
// is refused (the copy would share device state, or hold a stale host copy).
class AcceleratorSlot {
 public:
  AcceleratorSlot() = default;
  AcceleratorSlot(AcceleratorSlot&&) noexcept = default;
  AcceleratorSlot& operator=(AcceleratorSlot&&) noexcept = default;
  AcceleratorSlot(const AcceleratorSlot& o) {
    if (o.p) throw std::logic_error("a System running on an accelerator cannot be copied; copy it before attaching");
  }
  AcceleratorSlot& operator=(const AcceleratorSlot& o) {
    if (o.p) throw std::logic_error("a System running on an accelerator cannot be copied; copy it before attaching");
    p.reset();
    return *this;
  }
  std::unique_ptr<Accelerator> p;
  bool stale = false;       // the host copy of particles and scalars lags the accelerator's state
  bool list_stale = false;  // the host neighbour list does
};

}  // namespace segflow::dem
