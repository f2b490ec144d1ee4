// The scheme on a Franka Panda through libfranka's torque interface (a sketch for a lab's own
// loop; not run here: no robot). Each 1 ms callback: read q, dq and the external wrench
// estimate, measure the tool with the arm's model, step the supervised cascade, map its task
// force to joint torques (the null-space posture task and the scenario's drive limits
// included) and return them; libfranka adds gravity and limits the torque rate.
//
// A pose scenario (with [pose], six axes: beyond the paper) controls the whole pose: the
// tool's rotation is read from O_T_EE and turned into the controller's coordinates by
// hri_controller_pose_coordinates, its rate is [v; ω] = J6 dq, the human's torque about the
// tool comes with the force from O_F_ext_hat_K, and the command is a wrench mapped through J6.
//
// The human's force comes from libfranka's own estimate O_F_ext_hat_K by default; with a third
// argument `observer` it is the library's momentum observer's instead (beyond the paper: fed
// with the joints' measured torques tau_J, q and dq at every sample, K_O = 50/s, the force
// through the tool's damped pseudo-inverse and zero where the Jacobian is near singular).
//
//   franka_torque ROBOT_IP SCENARIO.toml [observer]
//       (e.g. crates/hri-arm/scenarios/panda-adaptive.toml
//        or crates/hri-arm/scenarios/panda-pose-adaptive.toml)
//
// Build (with libfranka installed):
//   g++ -std=c++17 -Icrates/hri-c/include franka_torque.cpp -lfranka
//       crates/hri-c/target/release/libhri.a -lpthread -ldl -lm
#include <franka/exception.h>
#include <franka/robot.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "hri.h"

namespace {

constexpr size_t kJoints = 7;
constexpr size_t kMaxTask = 6;

// The tool's task coordinates and their rate at (q, dq): its point's (dim 3), or its whole
// pose's (dim 6): [p; log(R R_c^T)] from libfranka's O_T_EE (column-major 4x4), [v; ω].
bool measure(uint64_t arm, uint64_t controller, size_t dim, const franka::RobotState& s,
             std::array<double, kMaxTask>& x, std::array<double, kMaxTask>& x_dot) {
  std::array<double, kMaxTask * kJoints> j{};
  x_dot = {};
  if (dim == 6) {
    std::array<double, 3> p{s.O_T_EE[12], s.O_T_EE[13], s.O_T_EE[14]};
    std::array<double, 9> r{};
    for (size_t row = 0; row < 3; row++)
      for (size_t col = 0; col < 3; col++) r[row * 3 + col] = s.O_T_EE[col * 4 + row];
    if (hri_controller_pose_coordinates(controller, p.data(), r.data(), x.data()) != HRI_STATUS_OK)
      return false;
    if (hri_arm_jacobian6(arm, s.q.data(), kJoints, j.data(), 6 * kJoints) != HRI_STATUS_OK)
      return false;
  } else {
    if (hri_arm_tool_position(arm, s.q.data(), kJoints, x.data(), 3) != HRI_STATUS_OK) return false;
    if (hri_arm_jacobian(arm, s.q.data(), kJoints, j.data(), 3 * kJoints) != HRI_STATUS_OK)
      return false;
  }
  for (size_t r = 0; r < dim; r++)
    for (size_t c = 0; c < kJoints; c++) x_dot[r] += j[r * kJoints + c] * s.dq[c];
  return true;
}

std::string read_file(const char* path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace

int main(int argc, char** argv) {
  const bool observed = argc == 4 && std::string(argv[3]) == "observer";
  if (argc != 3 && !observed) {
    std::fprintf(stderr, "usage: %s ROBOT_IP SCENARIO.toml [observer]\n", argv[0]);
    return 2;
  }
  const std::string scenario = read_file(argv[2]);
  char err[512] = {0};
  uint64_t controller = 0, arm = 0;
  // The controller behind its watchdog (a gap of more than 3 periods: zero force) and the
  // arm's model with the scenario's posture task and drive limits.
  if (hri_controller_new(scenario.c_str(), 1e-3, 3.0, nullptr, 0, &controller, err, sizeof err) !=
          HRI_STATUS_OK ||
      hri_arm_new_from_scenario(scenario.c_str(), nullptr, &arm, err, sizeof err) != HRI_STATUS_OK) {
    std::fprintf(stderr, "%s\n", err);
    return 1;
  }
  // The observer of the arm's description with gravity: tau_J is the joints' total torque.
  uint64_t observer = 0;
  if (observed && hri_observer_new(arm, "gain_per_s = 50.0\nsingular_below = 0.01\n", &observer,
                                   err, sizeof err) != HRI_STATUS_OK) {
    std::fprintf(stderr, "%s\n", err);
    return 1;
  }
  try {
    size_t dim = 0;
    hri_controller_task_dim(controller, &dim);
    franka::Robot robot(argv[1]);
    const franka::RobotState start = robot.readOnce();
    // The plan: hold the tool where it starts (a lab replaces this with the motion the human
    // intends, x_d(t) and its two derivatives).
    std::array<double, kMaxTask> x_d{}, zero{}, unused{};
    if (!measure(arm, controller, dim, start, x_d, unused)) return 1;
    // What the drives delivered at the last sample (the rate limit's start); none before the
    // first.
    std::array<double, kJoints> total{};
    bool first = true;
    double t = 0.0;
    auto callback = [&](const franka::RobotState& s, franka::Duration period) -> franka::Torques {
      // The time of this sample: lost samples show as a longer period, which the watchdog
      // calls a gap beyond three periods.
      t += period.toSec();
      std::array<double, kMaxTask> x{}, x_dot{}, f_h{}, tau{};
      // libfranka: forces and torques applied by the environment on the robot are negative;
      // f_H is the human's wrench on the robot (its force, then on six axes its torque).
      for (size_t r = 0; r < dim; r++) f_h[r] = -s.O_F_ext_hat_K[r];
      if (observed) {
        // The external joint torques from the momentum they leave unexplained, then the
        // wrench (six axes) or the force (three) they stand for; none on a refused sample.
        std::array<double, kJoints> r_ext{};
        int singular = 0;
        if (hri_observer_step(observer, t, s.q.data(), s.dq.data(), s.tau_J.data(), kJoints,
                              r_ext.data()) != HRI_STATUS_OK ||
            hri_observer_wrench(observer, s.q.data(), r_ext.data(), kJoints, f_h.data(),
                                dim == 6 ? 6 : 3, &singular) != HRI_STATUS_OK) {
          f_h = {};
        }
      }
      std::array<double, kJoints> torque{};
      if (measure(arm, controller, dim, s, x, x_dot)) {
        // Always a finite command: the cascade's, or the watchdog's safe one (the status says
        // which fault); a fault is counted, not fatal here.
        HriStatus status = hri_controller_step(controller, t, x.data(), x_dot.data(), x_d.data(),
                                               zero.data(), zero.data(), f_h.data(), dim,
                                               tau.data());
        (void)status;
        // The joint torques to send (libfranka adds gravity itself); the drive limits bound
        // the total with that gravity, over the period that actually passed.
        const double dt = period.toSec() > 0 ? period.toSec() : 1e-3;
        const double* previous = first ? nullptr : total.data();
        HriStatus mapped =
            dim == 6 ? hri_arm_pose_joint_torques(arm, s.q.data(), s.dq.data(), kJoints, tau.data(),
                                                  previous, dt, torque.data(), total.data(), kJoints)
                     : hri_arm_joint_torques(arm, s.q.data(), s.dq.data(), kJoints, tau.data(),
                                             previous, dt, torque.data(), total.data(), kJoints);
        if (mapped != HRI_STATUS_OK) torque = {};  // a singular posture: no task force
      }
      first = false;
      return franka::Torques(torque);
    };
    robot.control(callback, /*limit_rate=*/true);
  } catch (const franka::Exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
  }
  hri_controller_destroy(controller);
  if (observed) hri_observer_destroy(observer);
  hri_arm_destroy(arm);
  return 0;
}
