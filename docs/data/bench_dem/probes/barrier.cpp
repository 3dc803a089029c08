#include <omp.h>
#include <cstdio>
#include <chrono>
#include <atomic>
int main(){
  for(int rep=0;rep<3;++rep){
  const int iters=100000;
  auto t0=std::chrono::steady_clock::now();
  #pragma omp parallel num_threads(2)
  { for(int it=0; it<iters; ++it){
      #pragma omp barrier
  } }
  double dt=std::chrono::duration<double>(std::chrono::steady_clock::now()-t0).count();
  printf("barrier %.2f us\n",dt/iters*1e6);
  t0=std::chrono::steady_clock::now();
  for(int it=0; it<iters; ++it){
  #pragma omp parallel num_threads(2)
  { asm volatile(""); }
  }
  dt=std::chrono::duration<double>(std::chrono::steady_clock::now()-t0).count();
  printf("fork/join %.2f us\n",dt/iters*1e6);
  }
}
