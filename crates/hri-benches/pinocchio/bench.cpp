// Pinocchio's rigid-body algorithms timed the way crates/hri-benches/examples/chain_timing.rs
// times the project's chain: N random states (q uniform within the joint limits, v and a in
// [-1, 1], tau in [-10, 10]), the whole set RUNS times, ns per call of each run; the minimum is
// the figure. `cargo xtask bench --against-pinocchio` builds it (build.sh) and runs both sides
// in turn.
//
//   bench MODEL.txt N RUNS
//
// Prints `name min median` per algorithm (ns per call), after checking RNEA at the fixed state
// of MODEL.txt.check against the value Pinocchio's Python computed.
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/model.hpp>
#include <pinocchio/serialization.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>
#include <vector>

using Clock = std::chrono::steady_clock;

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s MODEL.txt N RUNS\n", argv[0]);
    return 2;
  }
  const std::string path = argv[1];
  const long n = std::stol(argv[2]);
  const int runs = std::stoi(argv[3]);
  pinocchio::Model model;
  model.loadFromText(path);
  pinocchio::Data data(model);
  const int nv = model.nv;
  std::ifstream check(path + ".check");
  std::string frame;
  check >> frame;
  {
    Eigen::VectorXd q(nv), v(nv), a(nv);
    for (int k = 0; k < nv; ++k) q[k] = 0.1 + 0.05 * k, v[k] = 0.2 - 0.03 * k, a[k] = 0.3 + 0.02 * k;
    pinocchio::rnea(model, data, q, v, a);
    double x, worst = 0.0;
    int k = 0;
    while (check >> x && k < nv) worst = std::max(worst, std::abs(x - data.tau[k++]));
    if (k != nv || worst > 1e-10) {
      std::printf("model check FAILED (%d values, max difference %.3e)\n", k, worst);
      return 1;
    }
  }
  const auto tool = model.getFrameId(frame);
  std::mt19937_64 gen(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::VectorXd> qs(n, Eigen::VectorXd(nv)), vs(qs), as(qs), ts(qs);
  for (long i = 0; i < n; ++i)
    for (int k = 0; k < nv; ++k) {
      const double lo = model.lowerPositionLimit[k], hi = model.upperPositionLimit[k];
      qs[i][k] = lo + (hi - lo) * u(gen);
      vs[i][k] = 2.0 * u(gen) - 1.0;
      as[i][k] = 2.0 * u(gen) - 1.0;
      ts[i][k] = 20.0 * u(gen) - 10.0;
    }
  double sink = 0.0;
  Eigen::Matrix<double, 6, Eigen::Dynamic> j6(6, nv);
  auto time = [&](const char* name, auto&& f) {
    for (long i = 0; i < std::min(n, 20000L); ++i) f(i);  // warm-up
    std::vector<double> per;
    for (int r = 0; r < runs; ++r) {
      const auto t0 = Clock::now();
      for (long i = 0; i < n; ++i) f(i);
      per.push_back(std::chrono::duration<double, std::nano>(Clock::now() - t0).count() / n);
    }
    std::sort(per.begin(), per.end());
    std::printf("%s %.1f %.1f\n", name, per.front(), per[per.size() / 2]);
    std::fflush(stdout);
  };
  time("rnea", [&](long i) { sink += pinocchio::rnea(model, data, qs[i], vs[i], as[i])[0]; });
  time("crba", [&](long i) { sink += pinocchio::crba(model, data, qs[i])(0, 0); });
  time("aba", [&](long i) { sink += pinocchio::aba(model, data, qs[i], vs[i], ts[i])[0]; });
  time("jacobian6", [&](long i) {
    pinocchio::computeJointJacobians(model, data, qs[i]);
    j6.setZero();
    pinocchio::getFrameJacobian(model, data, tool, pinocchio::LOCAL_WORLD_ALIGNED, j6);
    sink += j6(0, 0);
  });
  std::printf("checksum %.6e\n", sink);
  return 0;
}
