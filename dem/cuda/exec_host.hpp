// The host execution policy of DeviceEngine (engine.hpp): plain serial loops and std algorithms
// in place of CUDA launches and Thrust/CUB. It runs the CUDA backend's exact data layout and
// kernels on the CPU, so the CPU test suite checks the backend's logic (full neighbour lists,
// history carried by pair keys, reductions) on machines without a GPU; exec_cuda.cuh is the
// same interface over the device.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <numeric>
#include <vector>


namespace segflow::dem {

struct HostExec {
  static const char* name() { return "host emulation of the CUDA backend"; }
  // The phase clock (step_driver.hpp): wall time, the loops being synchronous.
  using Mark = std::chrono::steady_clock::time_point;
  Mark mark() const { return std::chrono::steady_clock::now(); }
  double seconds_since(Mark m) const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - m).count();
  }
  template <class T>
  T* alloc(std::size_t n) {
    return n ? new T[n] : nullptr;
  }
  template <class T>
  void release(T* p) {
    delete[] p;
  }
  template <class T>
  void to_device(T* d, const T* h, std::size_t n) {
    if (n) std::memcpy(d, h, n * sizeof(T));
  }
  template <class T>
  void to_host(T* h, const T* d, std::size_t n) {
    if (n) std::memcpy(h, d, n * sizeof(T));
  }
  template <class T>
  void copy(T* dst, const T* src, std::size_t n) {
    if (n) std::memcpy(dst, src, n * sizeof(T));
  }
  template <class F>
  void for_each(std::size_t n, F f) {
    for (std::size_t k = 0; k < n; ++k) f(k);
  }
  template <class T, class F, class Op>
  T transform_reduce(std::size_t n, F f, T init, Op op) {
    T acc = init;
    for (std::size_t k = 0; k < n; ++k) acc = op(acc, f(k));
    return acc;
  }
  // Stable sort of (key, value) pairs by key.
  void sort_pairs(std::int32_t* keys, std::int32_t* values, std::size_t n) {
    std::vector<std::int32_t> idx(n);
    std::iota(idx.begin(), idx.end(), 0);
    std::stable_sort(idx.begin(), idx.end(), [&](std::int32_t a, std::int32_t b) { return keys[a] < keys[b]; });
    std::vector<std::int32_t> k2(n), v2(n);
    for (std::size_t q = 0; q < n; ++q) {
      k2[q] = keys[idx[q]];
      v2[q] = values[idx[q]];
    }
    std::copy(k2.begin(), k2.end(), keys);
    std::copy(v2.begin(), v2.end(), values);
  }
  void exclusive_scan(const std::int32_t* in, std::int32_t* out, std::size_t n) {
    std::int32_t s = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const std::int32_t v = in[k];
      out[k] = s;
      s += v;
    }
  }
};

}  // namespace segflow::dem
