/* A program built only from an installed prefix (`cargo xtask install-c --prefix P`): with
   pkg-config (`cc $(pkg-config --cflags --libs hri)`) or CMake (find_package(hri)). It checks
   the header's version against the library's, makes the controller of the scenario file given
   as argv[1] and steps it once. Exit 0 and "ok" when all holds. */
#include <hri.h>
#include <stdio.h>

int main(int argc, char **argv) {
  uint64_t h = 0;
  char err[512];
  double x[3] = {0.46, 0.0, 0.45}, x_d[3] = {0.45, 0.0, 0.45}, zero[3] = {0.0, 0.0, 0.0}, tau[3];
  enum HriStatus s;
  if (argc != 2) {
    fprintf(stderr, "usage: %s SCENARIO.toml\n", argv[0]);
    return 2;
  }
  if (hri_version() != HRI_VERSION) {
    fprintf(stderr, "header %d, library %u\n", HRI_VERSION, (unsigned)hri_version());
    return 1;
  }
  s = hri_controller_new_from_file(argv[1], 1e-3, 3.0, NULL, 0, &h, err, sizeof err);
  if (s != HRI_STATUS_OK) {
    fprintf(stderr, "hri_controller_new_from_file: %d %s\n", (int)s, err);
    return 1;
  }
  /* The tool 1 cm off the plan: the inner loop pulls it back along x. */
  s = hri_controller_step(h, 0.0, x, zero, x_d, zero, zero, zero, 3, tau);
  if (s != HRI_STATUS_OK || hri_controller_destroy(h) != HRI_STATUS_OK || !(tau[0] < 0.0)) {
    fprintf(stderr, "step: %d\n", (int)s);
    return 1;
  }
  printf("ok: hri %u, tau = [%g, %g, %g]\n", (unsigned)hri_version(), tau[0], tau[1], tau[2]);
  return 0;
}
