// The CUDA backend: DeviceEngine (engine.hpp) over CudaExec (exec_cuda.cuh).
#include <cuda_runtime.h>

#include <stdexcept>
#include <string>

#include "dem/cuda/backend.hpp"
#include "dem/cuda/exec_cuda.cuh"
#include "dem/cuda/engine.hpp"

namespace segflow::dem {

CudaStatus cuda_status() {
  CudaStatus s;
  s.built = true;
  int count = 0;
  const cudaError_t e = cudaGetDeviceCount(&count);
  if (e != cudaSuccess) {
    s.detail = std::string("no usable CUDA device (") + cudaGetErrorString(e) + ")";
    return s;
  }
  if (count == 0) {
    s.detail = "no CUDA device present";
    return s;
  }
  int dev = 0;
  cudaGetDevice(&dev);
  cudaDeviceProp prop{};
  cudaGetDeviceProperties(&prop, dev);
  s.device = true;
  s.detail = std::string(prop.name) + " (compute capability " + std::to_string(prop.major) + "." +
             std::to_string(prop.minor) + ", " + std::to_string(prop.totalGlobalMem >> 20) + " MiB)";
  return s;
}

std::unique_ptr<Accelerator> make_cuda_accelerator(const System& host) {
  const CudaStatus st = cuda_status();
  if (!st.device) throw std::invalid_argument("--device gpu: " + st.detail);
  return std::make_unique<DeviceEngine<CudaExec>>(host);
}

}  // namespace segflow::dem
