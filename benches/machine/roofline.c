/* Machine limits for the roofline estimate of docs/performance.md: sustained memory
   bandwidth (STREAM-like triad a = b + s c over arrays far larger than the caches,
   and over a cache-sized working set) and the peak double-precision FMA rate of one
   core. Build and run: benches/machine/roofline.sh. */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
static double now(void) { struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t); return t.tv_sec + 1e-9 * t.tv_nsec; }
static double triad(size_t n, int reps) {
  double *a = aligned_alloc(64, n * 8), *b = aligned_alloc(64, n * 8), *c = aligned_alloc(64, n * 8);
  for (size_t i = 0; i < n; i++) { a[i] = 0; b[i] = 1; c[i] = 2; }
  double best = 1e30;
  for (int r = 0; r < reps; r++) {
    double t = now();
    for (size_t i = 0; i < n; i++) a[i] = b[i] + 3.0 * c[i];
    t = now() - t;
    if (t < best) best = t;
  }
  volatile double sink = a[n / 2]; (void)sink;
  free(a); free(b); free(c);
  return 3.0 * 8.0 * n / best; /* bytes per second: two reads, one write */
}
static double fma_peak(long iters) {
  typedef double v4 __attribute__((vector_size(32)));
  v4 acc[10]; v4 m = {1.0000001, 1.0000001, 1.0000001, 1.0000001}, s = {1e-9, 1e-9, 1e-9, 1e-9};
  for (int k = 0; k < 10; k++) acc[k] = (v4){k, k, k, k};
  double t = now();
  for (long i = 0; i < iters; i++)
    for (int k = 0; k < 10; k++) acc[k] = acc[k] * m + s;
  t = now() - t;
  double sum = 0; for (int k = 0; k < 10; k++) sum += acc[k][0];
  volatile double sink = sum; (void)sink;
  return 10.0 * 4 * 2 * iters / t; /* flop per second */
}
int main(void) {
  printf("triad, 3 x 64 MiB (memory): %.2f GB/s\n", triad(8u << 20, 10) / 1e9);
  printf("triad, 3 x 256 KiB (L2): %.2f GB/s\n", triad(32u << 10, 2000) / 1e9);
  printf("triad, 3 x 8 MiB (L3): %.2f GB/s\n", triad(1u << 20, 50) / 1e9);
  printf("fma, 4 lanes x 10 chains: %.2f Gflop/s\n", fma_peak(200000000L) / 1e9);
  return 0;
}
