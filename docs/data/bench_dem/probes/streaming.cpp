#include <omp.h>
#include <cstdio>
#include <vector>
#include <chrono>
#include <cstdlib>
int main(int argc,char**argv){
  const size_t n=atoi(argv[1]); const int A=28;
  std::vector<double> a(n*A,1.0);
  for(int rep=0;rep<3;++rep)
  for(int T: {1,2}){
    auto t0=std::chrono::steady_clock::now();
    const int iters=10000;
    #pragma omp parallel num_threads(T)
    { int t=omp_get_thread_num(); size_t k0=n*t/T,k1=n*(t+1)/T;
      for(int it=0; it<iters; ++it){
        for(int q=0;q<A/2;++q){ double* x=&a[q*n]; const double* y=&a[(q+A/2)*n];
          for(size_t k=k0;k<k1;++k) x[k]+=1e-9*y[k]; }
        #pragma omp barrier
      } }
    double dt=std::chrono::duration<double>(std::chrono::steady_clock::now()-t0).count();
    printf("T=%d %.2f us/iter\n",T,dt/iters*1e6);
  }
}
