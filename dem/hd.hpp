// One host/device marker for every kernel shared by the CPU loops and the CUDA backend.
// Under nvcc the functions become __host__ __device__; g++ sees plain inline functions.
// This header, vec3.hpp and the kernel headers depend on <cmath> only (architecture.md, style 1).
#pragma once

// Kernels are forced inline: the pair loop passes a dozen small structs per contact, and an
// out-of-line call (GCC's choice for the contact kernel) doubled its cost (measured).
#if defined(__CUDACC__)
#define SEGFLOW_HD __host__ __device__ __forceinline__
#elif defined(__GNUC__)
#define SEGFLOW_HD inline __attribute__((always_inline))
#else
#define SEGFLOW_HD inline
#endif

// Lambdas passed to an execution policy (dem/cuda/engine.hpp) run on the device under nvcc
// (extended lambdas, --extended-lambda) and as plain host lambdas otherwise.
#if defined(__CUDACC__)
#define SEGFLOW_LAMBDA __host__ __device__
#else
#define SEGFLOW_LAMBDA
#endif
