#include <omp.h>
#include <cstdio>
#include <vector>
#include <chrono>
#include <cmath>
int main(){
  const int n=4096; std::vector<double> a(n*8,1.0001);
  for(int T: {1,2,1,2,1,2}){
    auto t0=std::chrono::steady_clock::now();
    double s=0;
    #pragma omp parallel num_threads(T) reduction(+:s)
    { double loc=0; int t=omp_get_thread_num(); 
      for(int it=0; it<20000/T; ++it){ for(int k=0;k<n;++k){ double x=a[k+t*n]; loc+=std::sqrt(x*x+it*1e-9)*1.0000001;} }
      s+=loc; }
    double dt=std::chrono::duration<double>(std::chrono::steady_clock::now()-t0).count();
    printf("T=%d %.3f s (%g)\n",T,dt,s);
  }
}
