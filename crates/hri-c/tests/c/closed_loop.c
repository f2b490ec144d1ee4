/* The Panda study's sampled-data case through the C API alone: the plant integrated by RK4 at
 * 1 ms with the arm's functions (hri_arm_forward_dynamics, the human of eq. (4) and its path
 * at every stage), the supervised cascade stepped at 1 kHz, the command held over each step;
 * C = ∫‖f_H‖² dt integrated with the plant. Prints C and compares it with the Rust run's:
 *   closed_loop PANDA_SCENARIO.toml T_FINAL_S EXPECTED_C
 * The path and the human's gains are the shipped Panda scenario's (circle of 0.15 m about
 * [0.45, 0, 0.45] in the plane of normal [1, 0, 1], 1 rad/s; the paper's gain schedule). */
#define _POSIX_C_SOURCE 199309L
#include "hri.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#define N 7
#define DIM (2 * N + 1)

static uint64_t arm;
static double tau_held[3];

static double now_ns(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

static int by_value(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

static char *read_file(const char *path) {
  FILE *f = fopen(path, "rb");
  if (!f) exit(2);
  fseek(f, 0, SEEK_END);
  long n = ftell(f);
  fseek(f, 0, SEEK_SET);
  char *text = malloc((size_t)n + 1);
  if (fread(text, 1, (size_t)n, f) != (size_t)n) exit(2);
  text[n] = 0;
  fclose(f);
  return text;
}

/* The plan: x_d = c + r (cos θ u + sin θ v), θ = t. */
static void plan(double t, double p[3], double v[3], double a[3]) {
  const double c[3] = {0.45, 0.0, 0.45}, r = 0.15, w = 1.0, s2 = 0.7071067811865476;
  const double u[3] = {0.0, 1.0, 0.0}, vv[3] = {-s2, 0.0, s2};
  double s = sin(w * t), co = cos(w * t);
  for (int i = 0; i < 3; i++) {
    p[i] = c[i] + u[i] * (r * co) + vv[i] * (r * s);
    v[i] = u[i] * (-r * w * s) + vv[i] * (r * w * co);
    a[i] = u[i] * (-r * w * w * co) + vv[i] * (-r * w * w * s);
  }
}

/* Eq. (4) with the paper's gains: f_H = −C_H ẋ − G_H (x − x_d). */
static void human(double t, const double x[3], const double xd[3], const double x_d[3], double f[3]) {
  double a = 0.3 * t, a2 = a * a;
  double k = a2 > 40.0 ? 1.0 : -expm1(-a2);
  for (int i = 0; i < 3; i++) {
    double s = sin(xd[i]);
    double c = k * (21.0 - 20.0 * s), g = k * (201.0 - 200.0 * s);
    f[i] = -(c * xd[i] + g * (x[i] - x_d[i]));
  }
}

/* What the plant measures at (t, y): x, ẋ, the plan, f_H. */
static int sense(double t, const double *y, double x[3], double xd[3], double p[3], double v[3], double a[3], double f[3]) {
  double j[3 * N];
  if (hri_arm_tool_position(arm, y, N, x, 3) != HRI_STATUS_OK) return 1;
  if (hri_arm_jacobian(arm, y, N, j, 3 * N) != HRI_STATUS_OK) return 1;
  for (int r = 0; r < 3; r++) {
    xd[r] = 0.0;
    for (int c = 0; c < N; c++) xd[r] += j[r * N + c] * y[N + c];
  }
  plan(t, p, v, a);
  human(t, x, xd, p, f);
  return 0;
}

static int rhs(double t, const double *y, double *dy) {
  double x[3], xd[3], p[3], v[3], a[3], f[3];
  if (sense(t, y, x, xd, p, v, a, f)) return 1;
  if (hri_arm_forward_dynamics(arm, y, y + N, N, tau_held, f, dy + N, N) != HRI_STATUS_OK) return 1;
  for (int i = 0; i < N; i++) dy[i] = y[N + i];
  dy[2 * N] = f[0] * f[0] + f[1] * f[1] + f[2] * f[2];
  return 0;
}

int main(int argc, char **argv) {
  if (argc != 4) {
    fprintf(stderr, "usage: %s PANDA_SCENARIO.toml T_FINAL_S EXPECTED_C\n", argv[0]);
    return 2;
  }
  char *toml = read_file(argv[1]);
  double t_final = atof(argv[2]), expected = atof(argv[3]);
  char err[512];
  uint64_t ctl;
  if (hri_controller_new(toml, 1e-3, 3.0, NULL, 0, &ctl, err, sizeof err) != HRI_STATUS_OK ||
      hri_arm_new_from_scenario(toml, NULL, &arm, err, sizeof err) != HRI_STATUS_OK) {
    fprintf(stderr, "%s\n", err);
    return 1;
  }
  double y[DIM] = {0}, k1[DIM], k2[DIM], k3[DIM], k4[DIM], tmp[DIM];
  if (hri_arm_start_posture(arm, y, N) != HRI_STATUS_OK) return 1;
  const double h = 1e-3;
  long steps = lround(t_final / h);
  /* With HRI_TIMING set: the latency of each hri_controller_step call (ns). */
  double *lat = getenv("HRI_TIMING") ? malloc((size_t)steps * sizeof(double)) : NULL;
  for (long k = 0; k < steps; k++) {
    double t = (double)k * h, tn = (double)(k + 1) * h;
    double x[3], xd[3], p[3], v[3], a[3], f[3];
    if (sense(t, y, x, xd, p, v, a, f)) return 1;
    double t0 = lat ? now_ns() : 0.0;
    HriStatus s = hri_controller_step(ctl, t, x, xd, p, v, a, f, 3, tau_held);
    if (lat) lat[k] = now_ns() - t0;
    if (s != HRI_STATUS_OK) {
      fprintf(stderr, "t = %g s: status %d\n", t, (int)s);
      return 1;
    }
    if (rhs(t, y, k1)) return 1;
    for (int i = 0; i < DIM; i++) tmp[i] = y[i] + 0.5 * h * k1[i];
    if (rhs(t + 0.5 * h, tmp, k2)) return 1;
    for (int i = 0; i < DIM; i++) tmp[i] = y[i] + 0.5 * h * k2[i];
    if (rhs(t + 0.5 * h, tmp, k3)) return 1;
    for (int i = 0; i < DIM; i++) tmp[i] = y[i] + h * k3[i];
    if (rhs(tn, tmp, k4)) return 1;
    double h6 = h / 6.0;
    for (int i = 0; i < DIM; i++) y[i] = y[i] + h6 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
  }
  double c = y[2 * N], rel = fabs(c - expected) / fabs(expected);
  printf("closed loop in C: C = %.12f N²s over %g s, the Rust run's %.12f, relative difference %.2e\n",
         c, t_final, expected, rel);
  if (lat) {
    qsort(lat, (size_t)steps, sizeof(double), by_value);
    printf("hri_controller_step over the run (%ld steps): p50 %.0f ns, p99 %.0f ns, max %.0f ns\n",
           steps, lat[steps / 2], lat[(long)(0.99 * (double)steps)], lat[steps - 1]);
    free(lat);
  }
  hri_controller_destroy(ctl);
  hri_arm_destroy(arm);
  free(toml);
  return rel <= 1e-12 ? 0 : 1;
}
