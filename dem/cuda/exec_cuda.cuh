// The CUDA execution policy of DeviceEngine (engine.hpp): a grid-stride kernel per for_each, CUB
// for reductions, the stable radix sort of the cell keys and the scan of the list counts, with
// one temporary-storage buffer kept across calls (no allocation per step). Only nvcc sees this.
#pragma once

#include <cuda_runtime.h>

#include <cstdint>
#include <cub/device/device_radix_sort.cuh>
#include <cub/device/device_reduce.cuh>
#include <cub/device/device_scan.cuh>
#include <stdexcept>
#include <string>
#include <thrust/iterator/counting_iterator.h>
#include <thrust/iterator/transform_iterator.h>


namespace segflow::dem {

inline void cuda_check(cudaError_t e, const char* what) {
  if (e != cudaSuccess) throw std::runtime_error(std::string("CUDA: ") + what + ": " + cudaGetErrorString(e));
}

template <class F>
__global__ void segflow_for_each_kernel(std::size_t n, F f) {
  const std::size_t stride = static_cast<std::size_t>(blockDim.x) * gridDim.x;
  for (std::size_t i = static_cast<std::size_t>(blockIdx.x) * blockDim.x + threadIdx.x; i < n; i += stride) f(i);
}

struct CudaExec {
  static const char* name() { return "cuda"; }
  CudaExec() = default;
  CudaExec(const CudaExec&) = delete;
  CudaExec& operator=(const CudaExec&) = delete;
  ~CudaExec() {
    for (cudaEvent_t e : events_)
      if (e) cudaEventDestroy(e);
    if (temp_) cudaFree(temp_);
    if (result_) cudaFree(result_);
    if (sort_k_) cudaFree(sort_k_);
    if (sort_v_) cudaFree(sort_v_);
  }
  // The phase clock (step_driver.hpp): CUDA events on the default stream, so a phase is timed
  // where it runs, not by when the host queued it. seconds_since() waits for its closing event;
  // a step waits for its drift reduction anyway. Events come from a ring: a phase is closed long
  // before its slot comes round again.
  using Mark = int;
  Mark mark() {
    const int k = next_event();
    cuda_check(cudaEventRecord(events_[k]), "event record");
    return k;
  }
  double seconds_since(Mark m) {
    const int k = next_event();
    cuda_check(cudaEventRecord(events_[k]), "event record");
    cuda_check(cudaEventSynchronize(events_[k]), "event synchronize");
    float ms = 0.0f;
    cuda_check(cudaEventElapsedTime(&ms, events_[m], events_[k]), "event elapsed time");
    return 1e-3 * static_cast<double>(ms);
  }

  template <class T>
  T* alloc(std::size_t n) {
    void* p = nullptr;
    if (n) cuda_check(cudaMalloc(&p, n * sizeof(T)), "cudaMalloc");
    return static_cast<T*>(p);
  }
  template <class T>
  void release(T* p) {
    if (p) cudaFree(p);
  }
  template <class T>
  void to_device(T* d, const T* h, std::size_t n) {
    if (n) cuda_check(cudaMemcpy(d, h, n * sizeof(T), cudaMemcpyHostToDevice), "copy to device");
  }
  template <class T>
  void to_host(T* h, const T* d, std::size_t n) {
    if (n) cuda_check(cudaMemcpy(h, d, n * sizeof(T), cudaMemcpyDeviceToHost), "copy to host");
  }
  template <class F>
  void for_each(std::size_t n, F f) {
    if (!n) return;
    const unsigned threads = 128;
    const std::size_t blocks = (n + threads - 1) / threads;
    segflow_for_each_kernel<<<static_cast<unsigned>(blocks < 1048576 ? blocks : 1048576), threads>>>(n, f);
    cuda_check(cudaGetLastError(), "kernel launch");
  }
  template <class T, class F, class Op>
  T transform_reduce(std::size_t n, F f, T init, Op op) {
    if (!n) return init;
    auto in = thrust::make_transform_iterator(thrust::counting_iterator<std::size_t>(0), f);
    std::size_t bytes = 0;
    cuda_check(cub::DeviceReduce::Reduce(nullptr, bytes, in, static_cast<T*>(nullptr), n, op, init), "reduce size");
    grow(bytes);
    grow_result(sizeof(T));
    T* out = static_cast<T*>(result_);
    cuda_check(cub::DeviceReduce::Reduce(temp_, bytes, in, out, n, op, init), "reduce");
    T h;
    to_host(&h, out, 1);
    return h;
  }
  void sort_pairs(std::int32_t* keys, std::int32_t* values, std::size_t n) {
    if (!n) return;
    if (sort_n_ < n) {
      if (sort_k_) cudaFree(sort_k_);
      if (sort_v_) cudaFree(sort_v_);
      sort_k_ = alloc<std::int32_t>(n);
      sort_v_ = alloc<std::int32_t>(n);
      sort_n_ = n;
    }
    std::size_t bytes = 0;
    const int items = static_cast<int>(n);
    cuda_check(cub::DeviceRadixSort::SortPairs(nullptr, bytes, keys, sort_k_, values, sort_v_, items), "sort size");
    grow(bytes);
    cuda_check(cub::DeviceRadixSort::SortPairs(temp_, bytes, keys, sort_k_, values, sort_v_, items), "sort");
    cuda_check(cudaMemcpy(keys, sort_k_, n * sizeof(std::int32_t), cudaMemcpyDeviceToDevice), "sort copy");
    cuda_check(cudaMemcpy(values, sort_v_, n * sizeof(std::int32_t), cudaMemcpyDeviceToDevice), "sort copy");
  }
  void exclusive_scan(const std::int32_t* in, std::int32_t* out, std::size_t n) {
    if (!n) return;
    std::size_t bytes = 0;
    const int items = static_cast<int>(n);
    cuda_check(cub::DeviceScan::ExclusiveSum(nullptr, bytes, in, out, items), "scan size");
    grow(bytes);
    cuda_check(cub::DeviceScan::ExclusiveSum(temp_, bytes, in, out, items), "scan");
  }

 private:
  int next_event() {
    const int k = event_ring_;
    event_ring_ = (event_ring_ + 1) % kEvents;
    if (!events_[k]) cuda_check(cudaEventCreate(&events_[k]), "event create");
    return k;
  }
  void grow(std::size_t bytes) {
    if (bytes <= temp_bytes_) return;
    if (temp_) cudaFree(temp_);
    temp_bytes_ = bytes + bytes / 2;
    cuda_check(cudaMalloc(&temp_, temp_bytes_), "cudaMalloc (temporary storage)");
  }
  void grow_result(std::size_t bytes) {
    if (bytes <= result_bytes_) return;
    if (result_) cudaFree(result_);
    result_bytes_ = bytes < 64 ? 64 : bytes;
    cuda_check(cudaMalloc(&result_, result_bytes_), "cudaMalloc (result)");
  }
  void* temp_ = nullptr;
  std::size_t temp_bytes_ = 0;
  void* result_ = nullptr;
  std::size_t result_bytes_ = 0;
  std::int32_t *sort_k_ = nullptr, *sort_v_ = nullptr;
  std::size_t sort_n_ = 0;
  static constexpr int kEvents = 16;
  cudaEvent_t events_[kEvents] = {};
  int event_ring_ = 0;
};

}  // namespace segflow::dem
