// The DEM's accelerators (engine.hpp): the CUDA backend, and the same engine on the CPU (host
// emulation) that the CPU tests use to check the backend's logic without a GPU.
#pragma once

#include <memory>
#include <string>

#include "dem/accelerator.hpp"

namespace segflow::dem {

class System;

struct CudaStatus {
  bool built = false;   // this segflow was compiled with the CUDA backend (SEGFLOW_CUDA)
  bool device = false;  // and a CUDA device can be used now
  std::string detail;   // the device's name, or why there is none
};
CudaStatus cuda_status();

// The CUDA backend over the state of `host` (attach it: host.attach(make_cuda_accelerator(host))).
// Throws std::invalid_argument naming the reason when the build has no CUDA backend or no device
// is usable: a request for a GPU that cannot be met is bad input, not a crash.
std::unique_ptr<Accelerator> make_cuda_accelerator(const System& host);

// The backend's engine with serial host loops in place of kernels (exec_host.hpp).
std::unique_ptr<Accelerator> make_host_emulation(const System& host);

}  // namespace segflow::dem
