// The scheme as a ros2_control controller for ROS 2 Jazzy and later (a sketch for a lab's stack;
// not built here: no ROS 2 in this project's machines, see docs/c-abi.md). `update()` is the real-time part: it reads the
// joints' positions and velocities and a force-torque sensor's force at the tool (base frame),
// steps the supervised cascade, and writes joint efforts, without allocating or locking (the
// C ABI's contract). Everything that allocates (the scenario, the handles) happens in
// on_configure().
#include <controller_interface/controller_interface.hpp>
#include <rclcpp/rclcpp.hpp>

#include <array>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "hri.h"

namespace hri_control {

class ImpedanceController : public controller_interface::ControllerInterface {
 public:
  controller_interface::CallbackReturn on_init() override {
    auto_declare<std::string>("scenario_file", "");
    auto_declare<std::vector<std::string>>("joints", {});
    auto_declare<std::string>("force_sensor", "tool_ft");
    return controller_interface::CallbackReturn::SUCCESS;
  }

  controller_interface::InterfaceConfiguration command_interface_configuration() const override {
    controller_interface::InterfaceConfiguration c{controller_interface::interface_configuration_type::INDIVIDUAL, {}};
    for (const auto& j : joints_) c.names.push_back(j + "/effort");
    return c;
  }

  controller_interface::InterfaceConfiguration state_interface_configuration() const override {
    controller_interface::InterfaceConfiguration c{controller_interface::interface_configuration_type::INDIVIDUAL, {}};
    for (const auto& j : joints_) c.names.push_back(j + "/position");
    for (const auto& j : joints_) c.names.push_back(j + "/velocity");
    for (const char* axis : {"force.x", "force.y", "force.z"}) c.names.push_back(sensor_ + "/" + axis);
    return c;
  }

  controller_interface::CallbackReturn on_configure(const rclcpp_lifecycle::State&) override {
    joints_ = get_node()->get_parameter("joints").as_string_array();
    sensor_ = get_node()->get_parameter("force_sensor").as_string();
    std::ifstream f(get_node()->get_parameter("scenario_file").as_string());
    std::stringstream text;
    text << f.rdbuf();
    char err[512] = {0};
    if (hri_controller_new(text.str().c_str(), 1e-3, 3.0, nullptr, 0, &controller_, err, sizeof err) != HRI_STATUS_OK ||
        hri_arm_new_from_scenario(text.str().c_str(), nullptr, &arm_, err, sizeof err) != HRI_STATUS_OK) {
      RCLCPP_ERROR(get_node()->get_logger(), "%s", err);
      return controller_interface::CallbackReturn::ERROR;
    }
    size_t n = 0;
    hri_arm_joints(arm_, &n);
    if (n != joints_.size()) return controller_interface::CallbackReturn::ERROR;
    q_.resize(n);
    dq_.resize(n);
    torque_.resize(n);
    total_.assign(n, 0.0);
    j_.resize(3 * n);
    return controller_interface::CallbackReturn::SUCCESS;
  }

  controller_interface::CallbackReturn on_activate(const rclcpp_lifecycle::State&) override {
    // A new control run: the controller manager's time goes on, but a re-activated controller
    // must not be refused as "not later" or held to the last run's command.
    hri_controller_reset(controller_, HRI_RESET_CLOCK);
    first_ = true;
    have_plan_ = false;
    return controller_interface::CallbackReturn::SUCCESS;
  }

  controller_interface::return_type update(const rclcpp::Time& time, const rclcpp::Duration& period) override {
    const size_t n = q_.size();
    // The accessors of ros2_control's Jazzy and later (get_value() is deprecated in Jazzy and
    // gone in Kilted): an interface that gives no value this cycle skips the cycle.
    for (size_t i = 0; i < n; i++) {
      const auto q = state_interfaces_[i].get_optional();
      const auto dq = state_interfaces_[n + i].get_optional();
      if (!q || !dq) return controller_interface::return_type::OK;
      q_[i] = *q;
      dq_[i] = *dq;
    }
    std::array<double, 3> x{}, x_dot{}, f_h{}, tau{}, zero{};
    for (size_t r = 0; r < 3; r++) {
      const auto f = state_interfaces_[2 * n + r].get_optional();
      if (!f) return controller_interface::return_type::OK;
      f_h[r] = *f;
    }
    hri_arm_tool_position(arm_, q_.data(), n, x.data(), 3);
    hri_arm_jacobian(arm_, q_.data(), n, j_.data(), j_.size());
    for (size_t r = 0; r < 3; r++)
      for (size_t c = 0; c < n; c++) x_dot[r] += j_[r * n + c] * dq_[c];
    if (!have_plan_) {  // hold the start (a lab supplies its own plan x_d(t))
      x_d_ = x;
      have_plan_ = true;
    }
    // A finite command always: the cascade's, or on a fault the watchdog's safe one. A call
    // that is wrong (a NULL, a length, a handle, another thread) is an error of this code.
    const HriStatus s = hri_controller_step(controller_, time.seconds(), x.data(), x_dot.data(), x_d_.data(),
                                            zero.data(), zero.data(), f_h.data(), 3, tau.data());
    if (s != HRI_STATUS_OK && (s < HRI_STATUS_FAULT_NOT_LATER || s > HRI_STATUS_FAULT_OUTER_NON_FINITE))
      return controller_interface::return_type::ERROR;
    if (s != HRI_STATUS_OK) faults_++;  // named by the status; the safe command is in tau
    // The drives' rate limit over the period that actually passed.
    const double dt = period.seconds() > 0.0 ? period.seconds() : 1e-3;
    if (hri_arm_joint_torques(arm_, q_.data(), dq_.data(), n, tau.data(), first_ ? nullptr : total_.data(), dt,
                              torque_.data(), total_.data(), n) != HRI_STATUS_OK)
      std::fill(torque_.begin(), torque_.end(), 0.0);
    for (size_t i = 0; i < n; i++) {
      if (!command_interfaces_[i].set_value(torque_[i])) return controller_interface::return_type::ERROR;
    }
    first_ = false;
    return controller_interface::return_type::OK;
  }

  ~ImpedanceController() override {
    hri_controller_destroy(controller_);
    hri_arm_destroy(arm_);
  }

 private:
  std::vector<std::string> joints_;
  std::string sensor_;
  uint64_t controller_ = 0, arm_ = 0;
  std::vector<double> q_, dq_, torque_, total_, j_;
  bool first_ = true;
  unsigned long faults_ = 0;
  std::array<double, 3> x_d_{};
  bool have_plan_ = false;
};

}  // namespace hri_control

#include <pluginlib/class_list_macros.hpp>
PLUGINLIB_EXPORT_CLASS(hri_control::ImpedanceController, controller_interface::ControllerInterface)
