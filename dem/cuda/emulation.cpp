#include "dem/cuda/backend.hpp"
#include "dem/cuda/engine.hpp"
#include "dem/cuda/exec_host.hpp"

namespace segflow::dem {

std::unique_ptr<Accelerator> make_host_emulation(const System& host) {
  return std::make_unique<DeviceEngine<HostExec>>(host);
}

}  // namespace segflow::dem
