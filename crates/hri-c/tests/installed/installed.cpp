// The same from C++ (the header's C++ linkage): built only from an installed prefix.
#include <hri.h>

#include <array>
#include <cstdio>
#include <string>

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  if (hri_version() != HRI_VERSION) return 1;
  std::uint64_t h = 0;
  std::array<char, 512> err{};
  if (hri_controller_new_from_file(argv[1], 1e-3, 3.0, nullptr, 0, &h, err.data(), err.size()) != HRI_STATUS_OK) {
    std::fprintf(stderr, "%s\n", err.data());
    return 1;
  }
  std::array<double, 3> x{0.46, 0.0, 0.45}, x_d{0.45, 0.0, 0.45}, zero{}, tau{};
  const HriStatus s = hri_controller_step(h, 0.0, x.data(), zero.data(), x_d.data(), zero.data(), zero.data(),
                                          zero.data(), 3, tau.data());
  hri_controller_destroy(h);
  if (s != HRI_STATUS_OK || !(tau[0] < 0.0)) return 1;
  std::printf("ok (C++): tau = [%g, %g, %g]\n", tau[0], tau[1], tau[2]);
  return 0;
}
