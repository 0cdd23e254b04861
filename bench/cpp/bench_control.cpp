// Closed-loop benchmark of the control step from C++: one robot tracking a moving end-effector target for
// `steps` cycles, timing the solve, the kinematics + task update and the whole step (target + update +
// solve) separately, with the tracking error and the limit activity of the run. "phases_us" splits one step
// (medians): kinematics (forward kinematics), tasks (every task's error, Jacobian and velocity rows),
// assembly (the rest of target + ControlStep::update: the pose target, the rows and the limits written into
// the hqp::Problem) and solve. kinematics and tasks are timed on a probe Data at the same zeta and target right after the step (they
// repeat the update's work): assembly = update - kinematics - tasks of the same step. The robot comes as an
// aeroqp-chain file, the problem (start, limits, gains, the target of every step) as a text file, both
// written by bench/control.py from the peer benchmark's problem definition (aeroqp.benchmarks.problem), so
// every number of the problem lives in one place.
//
// usage: bench_control CHAIN_FILE PROBLEM_FILE [--repeats R]
// Problem file, one record per line: "ee_frame NAME", "dt S", "gains EE YAW POSTURE", "position_gain G",
// "rotation_scale S", "q0 ...", "q_min ...", "q_max ...", "v_max ..." (n_actuated values each, actuated
// order), then one "target T00 .. T33" line per step (row-major).
//
// Hierarchies (printed as one JSON object each):
//   equality       EE pose > vehicle yaw > arm posture > vehicle position (4 equality levels, no limits)
//   limits_level   actuation limits (inequality) > EE pose > vehicle yaw > arm posture (4 levels)
//   limits_bounds  actuation limits as variable bounds; EE pose > vehicle yaw > arm posture (3 levels)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "aeroqp/control/control_step.hpp"
#include "aeroqp/kinematics/chain_io.hpp"
#include "aeroqp/kinematics/kinematics.hpp"

using namespace aeroqp;
using Eigen::VectorXd;
using Clock = std::chrono::steady_clock;

namespace {

struct BenchProblem {
  std::string ee_frame = "ee";
  double dt = 0.01, gain_ee = 1.0, gain_yaw = 1.0, gain_posture = 1.0, position_gain = 50.0, rotation_scale = 1.0;
  VectorXd q0, q_min, q_max, v_max;
  std::vector<Eigen::Matrix4d> targets;
};

VectorXd read_values(std::istream& in) {
  std::vector<double> v;
  std::string s;
  while (in >> s) v.push_back(std::stod(s));  // accepts "inf" / "-inf"
  return Eigen::Map<VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

BenchProblem load_problem(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw std::runtime_error("cannot open " + path);
  BenchProblem p;
  std::string line;
  while (std::getline(file, line)) {
    std::istringstream in(line);
    std::string key;
    in >> key;
    if (key == "ee_frame") {
      in >> p.ee_frame;
    } else if (key == "dt") {
      in >> p.dt;
    } else if (key == "gains") {
      in >> p.gain_ee >> p.gain_yaw >> p.gain_posture;
    } else if (key == "position_gain") {
      in >> p.position_gain;
    } else if (key == "rotation_scale") {
      in >> p.rotation_scale;
    } else if (key == "q0") {
      p.q0 = read_values(in);
    } else if (key == "q_min") {
      p.q_min = read_values(in);
    } else if (key == "q_max") {
      p.q_max = read_values(in);
    } else if (key == "v_max") {
      p.v_max = read_values(in);
    } else if (key == "target") {
      const VectorXd v = read_values(in);
      p.targets.push_back(Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(v.data()));
    }
  }
  return p;
}

struct Stats {
  double median = 0.0, p99 = 0.0;
};

Stats stats(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const auto at = [&](double q) { return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))]; };
  return {at(0.5), at(0.99)};
}

double ns(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::nano>(b - a).count(); }

constexpr int kWarmupSteps = 100;  // left out of the timings of every run, as in aeroqp.benchmarks.harness

void run(const std::shared_ptr<const kinematics::Model>& model, const BenchProblem& p, const std::string& hierarchy,
         int repeats, bool first) {
  control::ControlStep step(model);
  step.limits().set_position_gain(p.position_gain);
  step.limits().set_position_limits(p.q_min, p.q_max);
  step.limits().set_velocity_limits(p.v_max);
  if (hierarchy == "limits_level") step.add_limits(step.add_level());
  if (hierarchy == "limits_bounds") step.limits_as_bounds();
  auto& ee = step.emplace_task<tasks::EndEffectorConfiguration>(step.add_level(), model->frame_id(p.ee_frame),
                                                                p.gain_ee);
  auto& yaw = step.emplace_task<tasks::VehicleYaw>(step.add_level(), p.gain_yaw);
  auto& posture = step.emplace_task<tasks::ArmPosture>(step.add_level(), p.gain_posture);
  std::vector<tasks::Task*> all_tasks = {&ee, &yaw, &posture};
  if (hierarchy == "equality") {  // holds the start position
    all_tasks.push_back(&step.emplace_task<tasks::VehiclePosition>(step.add_level(), p.gain_yaw));
  }
  kinematics::Data probe(*model);
  VectorXd scale = VectorXd::Ones(6);
  scale.tail(3).setConstant(p.rotation_scale);
  step.set_gain_scale(ee, scale);

  const std::vector<int>& act = model->actuated_indices();
  VectorXd zeta0 = VectorXd::Zero(model->n_dof());
  for (int j = 0; j < step.n(); ++j) zeta0[act[static_cast<std::size_t>(j)]] = p.q0[j];
  step.set_reference(yaw, zeta0.segment(3, 1));
  step.set_reference(posture, zeta0.tail(model->n_arm()));
  const int frame = model->frame_id(p.ee_frame);
  const int steps = static_cast<int>(p.targets.size());

  std::vector<double> solve_ns, update_ns, step_ns, kinematics_ns, tasks_ns, assembly_ns;
  double pos2 = 0.0, rot2 = 0.0, pos_max = 0.0, rot_max = 0.0, iterations = 0.0;
  int at_limit = 0, violations = 0;
  for (int r = 0; r <= repeats; ++r) {  // run 0 warms up (caches, allocator, the first sizing)
    VectorXd zeta = zeta0;
    step.reset();
    pos2 = rot2 = pos_max = rot_max = iterations = 0.0;
    at_limit = violations = 0;
    for (int k = 0; k < steps; ++k) {
      const auto t0 = Clock::now();
      step.set_pose_target(ee, p.targets[static_cast<std::size_t>(k)]);
      step.update(zeta);
      const auto t1 = Clock::now();
      const hqp::Results& res = step.solve();
      const auto t2 = Clock::now();
      const auto p0 = Clock::now();
      kinematics::update(*model, probe, zeta);
      const auto p1 = Clock::now();
      for (tasks::Task* t : all_tasks) t->update(probe);
      const auto p2 = Clock::now();
      if (r > 0 && k >= kWarmupSteps) {
        update_ns.push_back(ns(t0, t1));
        solve_ns.push_back(ns(t1, t2));
        step_ns.push_back(ns(t0, t2));
        kinematics_ns.push_back(ns(p0, p1));
        tasks_ns.push_back(ns(p1, p2));
        assembly_ns.push_back(ns(t0, t1) - ns(p0, p2));
      }
      // Tracking error at the configuration of this step (before moving), as the peer harness measures it.
      const kinematics::Transform& T = step.data().T_world_frame[static_cast<std::size_t>(frame)];
      const Eigen::Matrix4d& Tt = p.targets[static_cast<std::size_t>(k)];
      const double e_p = (Tt.topRightCorner<3, 1>() - T.p).norm();
      const double e_r = Eigen::AngleAxisd(Tt.topLeftCorner<3, 3>() * T.R.transpose()).angle();
      pos2 += e_p * e_p;
      rot2 += e_r * e_r;
      pos_max = std::max(pos_max, e_p);
      rot_max = std::max(rot_max, e_r);
      iterations += res.iterations;
      zeta += p.dt * step.zeta_dot();
      bool on = false;
      for (int j = 0; j < step.n(); ++j) {
        const double q = zeta[act[static_cast<std::size_t>(j)]];
        violations += (q < p.q_min[j] - 1e-6 || q > p.q_max[j] + 1e-6) || std::abs(res.x[j]) > p.v_max[j] * (1 + 1e-6);
        if (act[static_cast<std::size_t>(j)] >= kinematics::kVehicleDof) {
          on = on || q < p.q_min[j] + 1e-3 || q > p.q_max[j] - 1e-3;
        }
      }
      at_limit += on;
    }
  }
  const Stats s = stats(solve_ns), u = stats(update_ns), w = stats(step_ns);
  const Stats pk = stats(kinematics_ns), pt = stats(tasks_ns), pa = stats(assembly_ns);
  std::printf("%s{\"hierarchy\": \"%s\", \"levels\": %d, \"n\": %d, \"steps\": %d, \"repeats\": %d, "
              "\"solve_us\": {\"median\": %.4f, \"p99\": %.4f}, \"update_us\": {\"median\": %.4f, \"p99\": %.4f}, "
              "\"step_us\": {\"median\": %.4f, \"p99\": %.4f}, \"phases_us\": {\"kinematics\": %.4f, \"tasks\": %.4f, "
              "\"assembly\": %.4f, \"solve\": %.4f}, \"ee_pos_rms_m\": %.6g, \"ee_pos_max_m\": %.6g, "
              "\"ee_rot_rms_rad\": %.6g, \"ee_rot_max_rad\": %.6g, \"at_limit_fraction\": %.4f, "
              "\"violations\": %d, \"mean_iterations\": %.3f}",
              first ? "" : ", ", hierarchy.c_str(), step.num_levels(), step.n(), steps, repeats, s.median / 1e3,
              s.p99 / 1e3, u.median / 1e3, u.p99 / 1e3, w.median / 1e3, w.p99 / 1e3, pk.median / 1e3, pt.median / 1e3, pa.median / 1e3,
              s.median / 1e3, std::sqrt(pos2 / steps),
              pos_max, std::sqrt(rot2 / steps), rot_max, static_cast<double>(at_limit) / steps, violations,
              iterations / steps);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: bench_control CHAIN_FILE PROBLEM_FILE [--repeats R] [--hierarchies a,b]\n");
    return 2;
  }
  int repeats = 3;
  std::vector<std::string> hierarchies = {"equality", "limits_level", "limits_bounds"};
  for (int i = 3; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--repeats" && i + 1 < argc) {
      repeats = std::stoi(argv[++i]);
    } else if (a == "--hierarchies" && i + 1 < argc) {
      hierarchies.clear();
      std::stringstream list(argv[++i]);
      for (std::string h; std::getline(list, h, ',');) hierarchies.push_back(h);
    }
  }
  const auto model = std::make_shared<const kinematics::Model>(kinematics::load_chain(argv[1]));
  const BenchProblem problem = load_problem(argv[2]);
  std::cout << "[";
  for (std::size_t h = 0; h < hierarchies.size(); ++h) run(model, problem, hierarchies[h], repeats, h == 0);
  std::cout << "]\n";
  return 0;
}
