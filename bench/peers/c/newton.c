/* The warm Newton posture loop of issue 7 on the CasADi kernel (f), in C.
 *
 * Not generated (bench/peers/README.md). The algorithm of the issue's
 * reference loop: at each steering wheel angle, Newton on the six hand
 * constraints C(q, theta) = 0 in the free coordinates (beta1, beta2, beta3,
 * beta4, gamma2, gamma3; alpha1 and alpha4 held), from the previous posture
 * (no tangent predictor, no line search), with a dense 6x6 LU with partial
 * pivoting, until ||C||_inf <= tol.
 */
#include <math.h>
#include <stddef.h>

#include "peers.h"

/* The free coordinates' indices in q (spec §4). */
static const int FREE[6] = {2, 3, 4, 5, 6, 7};

/* Solves a x = b in place (a row-major 6x6, overwritten by its LU factors;
 * b overwritten by x). Returns 0, or -1 on a zero pivot. */
static int lu_solve6(double a[36], double b[6]) {
  for (int k = 0; k < 6; k++) {
    int piv = k;
    double best = fabs(a[6 * k + k]);
    for (int i = k + 1; i < 6; i++) {
      double v = fabs(a[6 * i + k]);
      if (v > best) {
        best = v;
        piv = i;
      }
    }
    if (!(best > 0.0)) return -1;
    if (piv != k) {
      for (int j = 0; j < 6; j++) {
        double t = a[6 * k + j];
        a[6 * k + j] = a[6 * piv + j];
        a[6 * piv + j] = t;
      }
      double t = b[k];
      b[k] = b[piv];
      b[piv] = t;
    }
    double inv = 1.0 / a[6 * k + k];
    for (int i = k + 1; i < 6; i++) {
      double l = a[6 * i + k] * inv;
      a[6 * i + k] = l;
      for (int j = k + 1; j < 6; j++) a[6 * i + j] -= l * a[6 * k + j];
      b[i] -= l * b[k];
    }
  }
  for (int i = 5; i >= 0; i--) {
    double s = b[i];
    for (int j = i + 1; j < 6; j++) s -= a[6 * i + j] * b[j];
    b[i] = s / a[6 * i + i];
  }
  return 0;
}

static double norm_inf6(const double c[6]) {
  double m = 0.0;
  for (int i = 0; i < 6; i++) {
    double v = fabs(c[i]);
    if (!(v <= m)) m = v; /* a NaN propagates */
  }
  return m;
}

int peers_newton_posture(const double p[21], double q[8], double theta, double tol, int max_iter) {
  double c[6], j[36];
  for (int it = 0;; it++) {
    casadi_newton_kernel(p, q, theta, c, j);
    double r = norm_inf6(c);
    if (r <= tol) return it;
    if (!isfinite(r) || it >= max_iter) return -1;
    for (int i = 0; i < 6; i++) c[i] = -c[i];
    if (lu_solve6(j, c) != 0) return -1;
    for (int k = 0; k < 6; k++) q[FREE[k]] += c[k];
  }
}

long peers_newton_sweep(const double p[21], double q[8], const double* thetas, long n, double tol, int max_iter, double* out) {
  long total = 0;
  for (long k = 0; k < n; k++) {
    int it = peers_newton_posture(p, q, thetas[k], tol, max_iter);
    if (it < 0) return -1 - k;
    total += it;
    if (out != NULL)
      for (int i = 0; i < 8; i++) out[8 * k + i] = q[i];
  }
  return total;
}
