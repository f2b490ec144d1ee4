/* The C ABI from C: a controller and an arm made, stepped and called, then every hostile input
 * the contract names (NULL pointers, wrong lengths, NaN, destroyed and made-up handles, a
 * refused configuration) answered with a status and never a crash; a forced panic stays
 * inside. Built and run by .ci/run against the static library:
 *   cc -std=c11 -Wall -Wextra -Werror -Iinclude tests/c/hostile.c target/release/libhri.a -lm -lpthread -ldl
 */
#include "hri.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int failures = 0;

#define EXPECT(cond)                                                          \
  do {                                                                        \
    if (!(cond)) {                                                            \
      fprintf(stderr, "%s:%d: expected %s\n", __FILE__, __LINE__, #cond);     \
      failures++;                                                             \
    }                                                                         \
  } while (0)

static char *read_file(const char *path) {
  FILE *f = fopen(path, "rb");
  if (!f) {
    fprintf(stderr, "cannot read %s\n", path);
    exit(2);
  }
  fseek(f, 0, SEEK_END);
  long n = ftell(f);
  fseek(f, 0, SEEK_SET);
  char *text = malloc((size_t)n + 1);
  if (fread(text, 1, (size_t)n, f) != (size_t)n) exit(2);
  text[n] = 0;
  fclose(f);
  return text;
}

/* Whether `s` ends no UTF-8 sequence early. */
static int utf8_whole(const char *s) {
  for (size_t i = 0; s[i];) {
    unsigned char b = (unsigned char)s[i];
    size_t n = b < 0x80 ? 1 : b < 0xE0 ? 2 : b < 0xF0 ? 3 : 4;
    for (size_t k = 1; k < n; k++)
      if (((unsigned char)s[i + k] & 0xC0) != 0x80) return 0;
    i += n;
  }
  return 1;
}

static int all_finite(const double *v, size_t n) {
  for (size_t i = 0; i < n; i++)
    if (!isfinite(v[i])) return 0;
  return 1;
}

int main(int argc, char **argv) {
  if (argc != 2) {
    fprintf(stderr, "usage: %s PANDA_SCENARIO.toml\n", argv[0]);
    return 2;
  }
  char *toml = read_file(argv[1]);
  char err[256];

  /* A controller of the Panda scenario (3 axes) and its arm. */
  uint64_t c = 0, a = 0;
  EXPECT(hri_controller_new(toml, 1e-3, 3.0, NULL, 0, &c, err, sizeof err) == HRI_STATUS_OK);
  EXPECT(hri_arm_new_from_scenario(toml, NULL, &a, err, sizeof err) == HRI_STATUS_OK);
  size_t dim = 0, n = 0;
  EXPECT(hri_controller_task_dim(c, &dim) == HRI_STATUS_OK && dim == 3);
  EXPECT(hri_arm_joints(a, &n) == HRI_STATUS_OK && n == 7);

  double q[7] = {0.1, -0.7, 0.2, -2.3, 0.1, 1.6, 0.7}, qd[7] = {0}, x[3], j[21], m[49], h[7];
  double zero[3] = {0}, f[3] = {0.5, -0.2, 0.1}, tau[3], torque[7], total[7];
  EXPECT(hri_arm_tool_position(a, q, 7, x, 3) == HRI_STATUS_OK);
  EXPECT(hri_arm_jacobian(a, q, 7, j, 21) == HRI_STATUS_OK);
  EXPECT(hri_arm_mass_matrix(a, q, 7, m, 49) == HRI_STATUS_OK && m[0] > 0.0);
  EXPECT(hri_arm_nle(a, q, qd, 7, h, 7) == HRI_STATUS_OK);
  double xd[3] = {x[0] + 0.01, x[1], x[2]};
  EXPECT(hri_controller_step(c, 0.0, x, zero, xd, zero, zero, f, 3, tau) == HRI_STATUS_OK);
  EXPECT(all_finite(tau, 3));
  EXPECT(hri_arm_joint_torques(a, q, qd, 7, tau, NULL, 1e-3, torque, total, 7) == HRI_STATUS_OK);
  EXPECT(all_finite(torque, 7));

  /* NaN measurements, a repeated time, a gap: named, a finite command always written. */
  double nan3[3] = {NAN, 0.0, 0.0};
  for (int i = 0; i < 3; i++) tau[i] = NAN;
  EXPECT(hri_controller_step(c, 0.001, nan3, zero, xd, zero, zero, f, 3, tau) == HRI_STATUS_FAULT_NON_FINITE);
  EXPECT(all_finite(tau, 3));
  EXPECT(hri_controller_step(c, 0.001, x, zero, xd, zero, zero, f, 3, tau) == HRI_STATUS_OK);
  EXPECT(hri_controller_step(c, 0.001, x, zero, xd, zero, zero, f, 3, tau) == HRI_STATUS_FAULT_NOT_LATER);
  EXPECT(hri_controller_step(c, 1.0, x, zero, xd, zero, zero, f, 3, tau) == HRI_STATUS_FAULT_GAP);
  EXPECT(all_finite(tau, 3));
  EXPECT(hri_controller_step(c, INFINITY, x, zero, xd, zero, zero, f, 3, tau) == HRI_STATUS_FAULT_NON_FINITE);

  /* NULL pointers and wrong lengths. */
  EXPECT(hri_controller_step(c, 1.001, NULL, zero, xd, zero, zero, f, 3, tau) == HRI_STATUS_NULL_POINTER);
  EXPECT(hri_controller_step(c, 1.001, x, zero, xd, zero, zero, f, 3, NULL) == HRI_STATUS_NULL_POINTER);
  EXPECT(hri_controller_step(c, 1.001, x, zero, xd, zero, zero, f, 2, tau) == HRI_STATUS_WRONG_LENGTH);
  EXPECT(hri_controller_task_dim(c, NULL) == HRI_STATUS_NULL_POINTER);
  EXPECT(hri_arm_mass_matrix(a, q, 6, m, 49) == HRI_STATUS_WRONG_LENGTH);
  EXPECT(hri_arm_mass_matrix(a, q, 7, m, 36) == HRI_STATUS_WRONG_LENGTH);
  EXPECT(hri_arm_jacobian(a, NULL, 7, j, 21) == HRI_STATUS_NULL_POINTER);
  double nan7[7] = {NAN, 0, 0, 0, 0, 0, 0};
  EXPECT(hri_arm_aba(a, q, nan7, q, 7, h, 7) == HRI_STATUS_NON_FINITE);
  EXPECT(hri_arm_joint_torques(a, q, qd, 7, nan3, NULL, 1e-3, torque, NULL, 7) == HRI_STATUS_NON_FINITE);
  /* Finite values out of their range say so, not "not finite". */
  EXPECT(hri_arm_joint_torques(a, q, qd, 7, f, NULL, 0.0, torque, NULL, 7) == HRI_STATUS_INVALID_VALUE);
  EXPECT(hri_arm_joint_torques(a, q, qd, 7, f, total, -1e-3, torque, total, 7) == HRI_STATUS_INVALID_VALUE);
  EXPECT(hri_arm_joint_torques(a, q, qd, 7, f, nan7, 1e-3, torque, total, 7) == HRI_STATUS_NON_FINITE);

  /* State into caller memory and back. */
  size_t len = 0;
  EXPECT(hri_controller_state_len(c, &len) == HRI_STATUS_OK && len > 0);
  double *state = malloc(len * sizeof(double));
  EXPECT(hri_controller_save(c, state, len) == HRI_STATUS_OK);
  EXPECT(hri_controller_save(c, state, len + 1) == HRI_STATUS_WRONG_LENGTH);
  EXPECT(hri_controller_restore(c, state, len) == HRI_STATUS_OK);
  EXPECT(hri_controller_restore(c, NULL, len) == HRI_STATUS_NULL_POINTER);
  /* The watchdog's count of faults (len - 4: before last_tau's three) must be a whole number. */
  double kept = state[len - 4];
  state[len - 4] = 0.5;
  EXPECT(hri_controller_restore(c, state, len) == HRI_STATUS_INVALID_VALUE);
  state[len - 4] = -1.0;
  EXPECT(hri_controller_restore(c, state, len) == HRI_STATUS_INVALID_VALUE);
  state[len - 4] = kept;
  state[0] = INFINITY;
  EXPECT(hri_controller_restore(c, state, len) == HRI_STATUS_NON_FINITE);

  /* A restarted clock: after t = 1e6 s, a new control run from t = 0 is refused until the
   * clock is reset; the reset keeps the learned state, a full reset restores the start. */
  uint64_t r = 0;
  EXPECT(hri_controller_new(toml, 1e-3, 3.0, NULL, 0, &r, err, sizeof err) == HRI_STATUS_OK);
  EXPECT(hri_controller_step(r, 1e6, x, zero, xd, zero, zero, f, 3, tau) == HRI_STATUS_OK);
  EXPECT(hri_controller_step(r, 1e6 + 1e-3, x, zero, xd, zero, zero, f, 3, tau) == HRI_STATUS_OK);
  EXPECT(hri_controller_step(r, 0.0, x, zero, xd, zero, zero, f, 3, tau) == HRI_STATUS_FAULT_NOT_LATER);
  EXPECT(hri_controller_step(r, 1e-3, x, zero, xd, zero, zero, f, 3, tau) == HRI_STATUS_FAULT_NOT_LATER);
  EXPECT(hri_controller_reset(r, HRI_RESET_CLOCK) == HRI_STATUS_OK);
  EXPECT(hri_controller_step(r, 0.0, x, zero, xd, zero, zero, f, 3, tau) == HRI_STATUS_OK);
  EXPECT(hri_controller_step(r, 1e-3, x, zero, xd, zero, zero, f, 3, tau) == HRI_STATUS_OK);
  size_t rlen = 0;
  EXPECT(hri_controller_state_len(r, &rlen) == HRI_STATUS_OK && rlen == len);
  double *learned = malloc(rlen * sizeof(double)), *fresh = malloc(rlen * sizeof(double));
  uint64_t n0 = 0;
  EXPECT(hri_controller_new(toml, 1e-3, 3.0, NULL, 0, &n0, err, sizeof err) == HRI_STATUS_OK);
  EXPECT(hri_controller_save(n0, fresh, rlen) == HRI_STATUS_OK);
  EXPECT(hri_controller_reset(r, HRI_RESET_ALL) == HRI_STATUS_OK);
  EXPECT(hri_controller_save(r, learned, rlen) == HRI_STATUS_OK);
  int same = 1;
  for (size_t i = 0; i < rlen; i++)
    if (!(learned[i] == fresh[i] || (isnan(learned[i]) && isnan(fresh[i])))) same = 0;
  EXPECT(same);
  EXPECT(hri_controller_reset(0xdeadbeefu, HRI_RESET_CLOCK) == HRI_STATUS_BAD_HANDLE);
  EXPECT(hri_controller_destroy(r) == HRI_STATUS_OK && hri_controller_destroy(n0) == HRI_STATUS_OK);
  free(learned);
  free(fresh);

  /* A refused configuration says why; a tiny buffer is still terminated. */
  uint64_t bad = 0;
  char tiny[8];
  memset(tiny, 'x', sizeof tiny);
  EXPECT(hri_controller_new("x = 1", 1e-3, 3.0, NULL, 0, &bad, tiny, sizeof tiny) == HRI_STATUS_CONFIG);
  EXPECT(tiny[sizeof tiny - 1] == 0);
  EXPECT(hri_controller_new(toml, -1.0, 3.0, NULL, 0, &bad, err, sizeof err) == HRI_STATUS_CONFIG);
  EXPECT(strlen(err) > 0);
  EXPECT(hri_controller_new(NULL, 1e-3, 3.0, NULL, 0, &bad, err, sizeof err) == HRI_STATUS_NULL_POINTER);
  EXPECT(hri_arm_new_bundled("kuka", &bad, err, sizeof err) == HRI_STATUS_CONFIG && strstr(err, "kuka"));
  /* The watchdog's bound is named with its own limit. */
  EXPECT(hri_controller_new(toml, 1e-3, 1.0, NULL, 0, &bad, err, sizeof err) == HRI_STATUS_CONFIG);
  EXPECT(strstr(err, "max_gap_periods") && strstr(err, "> 1") && strstr(err, "got 1"));
  /* A message cut at the buffer ends on a character boundary, at every buffer size. */
  for (size_t size = 1; size < 48; size++) {
    char cut[48];
    EXPECT(hri_arm_new_bundled("\xce\xba\xce\xba\xce\xba\xce\xba\xce\xba\xce\xba", &bad, cut, size) == HRI_STATUS_CONFIG);
    EXPECT(strlen(cut) < size && utf8_whole(cut));
  }
  /* What is not a regular file is refused, and a file too large, naming why. */
  EXPECT(hri_controller_new_from_file("/dev/zero", 1e-3, 3.0, NULL, 0, &bad, err, sizeof err) == HRI_STATUS_CONFIG);
  EXPECT(strstr(err, "not a regular file") != NULL);
  EXPECT(hri_controller_new_from_file("/nonexistent/x.toml", 1e-3, 3.0, NULL, 0, &bad, err, sizeof err) == HRI_STATUS_CONFIG);
  EXPECT(strstr(err, "/nonexistent/x.toml") != NULL);
  /* The start of a fixed-at-start baseline has six vectors of the task's axes. */
  double start[17] = {0};
  EXPECT(hri_controller_new(toml, 1e-3, 3.0, start, 17, &bad, err, sizeof err) == HRI_STATUS_WRONG_LENGTH);
  EXPECT(strstr(err, "start") != NULL);
  EXPECT(hri_version() == HRI_VERSION);

  /* Destroyed, made-up and mixed-up handles. */
  EXPECT(hri_controller_step(a, 2.0, x, zero, xd, zero, zero, f, 3, tau) == HRI_STATUS_BAD_HANDLE);
  EXPECT(hri_controller_destroy(c) == HRI_STATUS_OK);
  EXPECT(hri_controller_step(c, 2.0, x, zero, xd, zero, zero, f, 3, tau) == HRI_STATUS_BAD_HANDLE);
  EXPECT(hri_controller_destroy(c) == HRI_STATUS_BAD_HANDLE);
  EXPECT(hri_controller_step(0, 2.0, x, zero, xd, zero, zero, f, 3, tau) == HRI_STATUS_BAD_HANDLE);
  EXPECT(hri_controller_step(0xdeadbeefu, 2.0, x, zero, xd, zero, zero, f, 3, tau) == HRI_STATUS_BAD_HANDLE);
  /* The wrist sensor and the observer: NULL, wrong lengths, a controller's handle. */
  uint64_t sensor = 0, observer = 0;
  EXPECT(hri_sensor_new(NULL, &sensor, err, sizeof err) == HRI_STATUS_NULL_POINTER);
  EXPECT(hri_sensor_new("rate_hz = 1000.0\nbias = { kind = \"given\", wrench_n_nm = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0] }\ntool_mass_kg = 0.0\ntool_com_m = [0.0, 0.0, 0.0]\n",
                        &sensor, err, sizeof err) == HRI_STATUS_OK);
  double reading[6] = {0}, eye[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, wrench[6];
  EXPECT(hri_sensor_step(sensor, 0.0, NULL, eye, wrench, NULL) == HRI_STATUS_NULL_POINTER);
  EXPECT(hri_sensor_step(sensor, 0.0, reading, eye, wrench, NULL) == HRI_STATUS_OK);
  EXPECT(hri_sensor_step(a, 0.0, reading, eye, wrench, NULL) == HRI_STATUS_BAD_HANDLE);
  EXPECT(hri_observer_new(a, "gain_per_s = 50.0\n", &observer, err, sizeof err) == HRI_STATUS_OK);
  double ext[7];
  EXPECT(hri_observer_step(observer, 0.0, q, zero, q, 6, ext) == HRI_STATUS_WRONG_LENGTH);
  EXPECT(hri_observer_step(observer, 0.0, q, NULL, q, 7, ext) == HRI_STATUS_NULL_POINTER);
  EXPECT(hri_observer_step(sensor, 0.0, q, q, q, 7, ext) == HRI_STATUS_BAD_HANDLE);
  EXPECT(hri_observer_new(a, "gain_per_s = -1.0\n", &bad, err, sizeof err) == HRI_STATUS_CONFIG);
  EXPECT(strstr(err, "gain_per_s") != NULL);
  EXPECT(hri_sensor_destroy(sensor) == HRI_STATUS_OK);
  EXPECT(hri_observer_destroy(observer) == HRI_STATUS_OK);
  EXPECT(hri_observer_destroy(observer) == HRI_STATUS_BAD_HANDLE);

  EXPECT(hri_arm_destroy(a) == HRI_STATUS_OK);
  EXPECT(hri_arm_gravity(a, q, 7, h, 7) == HRI_STATUS_BAD_HANDLE);

  /* A panic stays on the library's side. */
  EXPECT(hri_selftest_panic() == HRI_STATUS_PANIC);

  free(state);
  free(toml);
  if (failures) {
    fprintf(stderr, "%d failures\n", failures);
    return 1;
  }
  printf("hostile inputs: every case a status, no crash\n");
  return 0;
}
