// Throughput-bound arithmetic: 32 independent accumulators (eight 4-wide FMA chains, more than
// the FMA latency needs), so one core's FMA units are saturated. Two threads on two physical
// cores: 2x; on two SMT threads of one core: about 1x.
#include <omp.h>
#include <chrono>
#include <cstdio>
#include <initializer_list>
int main() {
  const long iters = 200000000;
  for (int T : {1, 2, 1, 2, 1, 2}) {
    auto t0 = std::chrono::steady_clock::now();
    double total = 0;
#pragma omp parallel num_threads(T) reduction(+ : total)
    {
      double a[32];
      for (int i = 0; i < 32; ++i) a[i] = 1.0 + i * 1e-9 + omp_get_thread_num() * 1e-12;
      const double m = 0.999999999, c = 1e-9;
      for (long it = 0; it < iters / T; ++it) {
#pragma GCC unroll 32
        for (int i = 0; i < 32; ++i) a[i] = a[i] * m + c;
      }
      for (int i = 0; i < 32; ++i) total += a[i];
    }
    double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    printf("T=%d %.3f s  (%.2f GFMA/s) %g\n", T, dt, iters * 32.0 / dt * 1e-9, total);
  }
}
