// Read-modify-write bandwidth against working-set size, 1 thread over all of it vs 2 threads over
// one half each (each thread keeps its own half in every pass, as the DEM's blocks do).
#include <omp.h>
#include <chrono>
#include <cstdio>
#include <vector>
#include <initializer_list>
int main() {
  for (double kb : {128.0, 256.0, 512.0, 768.0, 1024.0, 1536.0, 2048.0, 4096.0, 8192.0}) {
    const size_t n = static_cast<size_t>(kb * 1024 / 16);  // two arrays of doubles
    std::vector<double> a(n, 1.0), b(n, 1e-9);
    double best[3] = {1e9, 1e9, 1e9};
    for (int rep = 0; rep < 3; ++rep)
      for (int T : {1, 2}) {
        const int passes = static_cast<int>(2e9 / (kb * 1024));
#pragma omp parallel num_threads(T)
        {
          const size_t t = omp_get_thread_num(), k0 = n * t / T, k1 = n * (t + 1) / T;
          for (size_t k = k0; k < k1; ++k) a[k] += b[k];  // first touch by its thread
        }
        auto t0 = std::chrono::steady_clock::now();
#pragma omp parallel num_threads(T)
        {
          const size_t t = omp_get_thread_num(), k0 = n * t / T, k1 = n * (t + 1) / T;
          double* A = a.data(); const double* B = b.data();
          for (int p = 0; p < passes; ++p) {
            for (size_t k = k0; k < k1; ++k) A[k] = A[k] * 0.999999 + B[k];
            asm volatile("" ::: "memory");
          }
        }
        double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        double gbs = passes * kb * 1024 * 1.5 / dt * 1e-9;  // read a,b write a
        if (dt < best[T]) best[T] = dt;
        (void)gbs;
      }
    const int passes = static_cast<int>(2e9 / (kb * 1024));
    printf("%6.0f KB: 1 thread %6.1f GB/s, 2 threads %6.1f GB/s, ratio %.2f\n", kb,
           passes * kb * 1024 * 1.5 / best[1] * 1e-9, passes * kb * 1024 * 1.5 / best[2] * 1e-9, best[1] / best[2]);
  }
}
