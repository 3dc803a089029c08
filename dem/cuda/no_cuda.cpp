// Built when segflow has no CUDA backend (SEGFLOW_CUDA=OFF, or AUTO without nvcc or a GPU): a
// request for the GPU is refused with the reason and how to get one.
#include <stdexcept>

#include "dem/cuda/backend.hpp"

namespace segflow::dem {

CudaStatus cuda_status() {
  CudaStatus s;
  s.detail = "this segflow was built without the CUDA backend (configure with -DSEGFLOW_CUDA=ON on a machine "
             "with nvcc)";
  return s;
}

std::unique_ptr<Accelerator> make_cuda_accelerator(const System&) {
  throw std::invalid_argument("--device gpu: " + cuda_status().detail);
}

}  // namespace segflow::dem
