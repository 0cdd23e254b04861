// Kinematics microbenchmark: forward kinematics of every frame + the end-effector Jacobian (w.r.t. zeta_dot)
// + its J_c / J_u split, per model; and forward kinematics + the update of a typical task set (end-effector
// configuration, vehicle yaw, joint limits, mechanical joint limits, manipulability). Models come from the text files written by bench/kinematics.py (the model
// parameters live in python/aeroqp/models only). Prints one JSON object per model to stdout.
//
// usage: bench_kinematics MODEL_FILE... [--batches N] [--batch-size K]
// Model file: "actuated f f f f f f", "vehicle NAME", "ee NAME", then one line per joint
// "joint NAME TYPE(R|P|F) ax ay az lower upper velocity T00 .. T33" and per frame "frame NAME JOINT T00 .. T33"
// (4 x 4 placements row-major).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "aeroqp/kinematics/kinematics.hpp"
#include "aeroqp/tasks/configuration.hpp"
#include "aeroqp/tasks/limits.hpp"
#include "aeroqp/tasks/manipulability.hpp"

using namespace aeroqp::kinematics;

namespace {

struct Loaded {
  std::string name, ee;
  std::vector<JointSpec> joints;
  std::vector<FrameSpec> frames;
  std::array<bool, kVehicleDof> actuated{};
  std::string vehicle = "vehicle";
};

Eigen::Matrix4d read_matrix(std::istream& in) {
  Eigen::Matrix4d T;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) in >> T(r, c);
  return T;
}

double read_limit(std::istream& in) {
  std::string s;
  in >> s;
  return std::stod(s);  // accepts "inf" / "-inf"
}

Loaded load(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw std::runtime_error("cannot open " + path);
  Loaded m;
  m.name = path.substr(path.find_last_of('/') + 1);
  m.name = m.name.substr(0, m.name.find('.'));
  std::string line;
  while (std::getline(file, line)) {
    std::istringstream in(line);
    std::string key;
    in >> key;
    if (key == "actuated") {
      for (auto& a : m.actuated) {
        int v = 0;
        in >> v;
        a = v != 0;
      }
    } else if (key == "vehicle") {
      in >> m.vehicle;
    } else if (key == "ee") {
      in >> m.ee;
    } else if (key == "joint") {
      JointSpec j;
      std::string type;
      in >> j.name >> type >> j.axis.x() >> j.axis.y() >> j.axis.z();
      j.type = type == "R" ? JointType::Revolute : type == "P" ? JointType::Prismatic : JointType::Fixed;
      j.lower = read_limit(in);
      j.upper = read_limit(in);
      j.velocity_limit = read_limit(in);
      j.T_parent_joint = read_matrix(in);
      m.joints.push_back(j);
    } else if (key == "frame") {
      FrameSpec f;
      in >> f.name >> f.joint;
      f.T_joint_frame = read_matrix(in);
      m.frames.push_back(f);
    }
  }
  return m;
}

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
}

// Per-call times (ns) of `body(i)`, in batches of batch_size calls, after batches / 10 warm-up batches.
template <class F>
std::vector<double> time_batches(int batches, int batch_size, F&& body) {
  std::vector<double> per_call_ns;
  per_call_ns.reserve(batches);
  const int warmup = batches / 10;
  for (int b = 0; b < batches + warmup; ++b) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < batch_size; ++i) body(i);
    const auto t1 = std::chrono::steady_clock::now();
    if (b >= warmup) per_call_ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / batch_size);
  }
  return per_call_ns;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> files;
  int batches = 2000, batch_size = 64;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--batches" && i + 1 < argc) {
      batches = std::stoi(argv[++i]);
    } else if (a == "--batch-size" && i + 1 < argc) {
      batch_size = std::stoi(argv[++i]);
    } else {
      files.push_back(a);
    }
  }
  std::cout << "[";
  for (std::size_t k = 0; k < files.size(); ++k) {
    const Loaded l = load(files[k]);
    const Model model(l.joints, l.frames, l.actuated, l.vehicle);
    Data data(model);
    const int ee = model.frame_id(l.ee);
    Eigen::VectorXd zeta = Eigen::VectorXd::LinSpaced(model.n_dof(), 0.1, 0.6);
    Eigen::MatrixXd J(6, model.n_dof()), J_c(6, model.n_actuated()), J_u(6, model.n_dof() - model.n_actuated());
    double sink = 0.0;
    const std::vector<double> kin_ns = time_batches(batches, batch_size, [&](int i) {
      zeta[i % model.n_dof()] += 1e-6;
      update(model, data, zeta);
      frame_jacobian(model, data, ee, J);
      split_columns(model, J, J_c, J_u);
      sink += J(0, 3);
    });
    aeroqp::tasks::EndEffectorConfiguration eec(model, ee);
    aeroqp::tasks::VehicleYaw yaw(model);
    aeroqp::tasks::JointLimits limits(model, 0.01, 0.02);
    aeroqp::tasks::MechanicalJointLimits mjl(model);
    aeroqp::tasks::Manipulability mom(model, ee, 0.0);
    aeroqp::tasks::Task* task_set[] = {&eec, &yaw, &limits, &mjl, &mom};
    const std::vector<double> task_ns = time_batches(batches, batch_size, [&](int i) {
      zeta[i % model.n_dof()] -= 1e-6;
      update(model, data, zeta);
      for (auto* t : task_set) t->update(data);
      sink += eec.target_velocity()[0];
    });
    std::printf(
        "%s{\"model\": \"%s\", \"n_dof\": %d, \"n_frames\": %d, \"what\": \"update + ee jacobian + split\", "
        "\"median_ns\": %.1f, \"p99_ns\": %.1f, \"tasks_what\": \"update + eec, yaw, joint limits, mjl, "
        "manipulability\", \"tasks_median_ns\": %.1f, \"tasks_p99_ns\": %.1f, \"batches\": %d, "
        "\"batch_size\": %d, \"checksum\": %.6g}",
        k ? ", " : "", l.name.c_str(), model.n_dof(), model.n_frames(), percentile(kin_ns, 0.5),
        percentile(kin_ns, 0.99), percentile(task_ns, 0.5), percentile(task_ns, 0.99), batches, batch_size, sink);
  }
  std::cout << "]" << std::endl;
  return 0;
}
