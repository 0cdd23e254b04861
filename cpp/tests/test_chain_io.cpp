// aeroqp-chain round trip from C++: write, read back, identical kinematics.
#include <sstream>

#include "aeroqp/errors.hpp"
#include "aeroqp/kinematics/chain_io.hpp"
#include "aeroqp/kinematics/kinematics.hpp"
#include "check.hpp"

using namespace aeroqp::kinematics;

int main() {
  Eigen::MatrixXd dh(3, 4);
  dh << 0.1, M_PI / 2, 0.2, 0.0, 0.3, 0.0, 0.0, 0.1, 0.25, 0.0, 0.0, 0.0;
  DHOptions opt;
  opt.lower = Eigen::Vector3d(-1.0, -2.0, -3.0);
  opt.upper = Eigen::Vector3d(1.0, 2.0, 3.0);
  opt.joint_types = {JointType::Revolute, JointType::Prismatic, JointType::Revolute};
  const Model model = from_dh(dh, opt);
  std::stringstream text;
  write_chain(model, text);
  const Model again = read_chain(text);
  CHECK(again.n_dof() == model.n_dof());
  CHECK(again.frame_names() == model.frame_names());
  CHECK(again.lower() == model.lower());
  Data a(model), b(again);
  Eigen::VectorXd zeta = Eigen::VectorXd::LinSpaced(model.n_dof(), -0.7, 0.9);
  update(model, a, zeta);
  update(again, b, zeta);
  Eigen::MatrixXd Ja(6, model.n_dof()), Jb(6, model.n_dof());
  for (int f = 0; f < model.n_frames(); ++f) {
    CHECK((a.T_world_frame[f].matrix() - b.T_world_frame[f].matrix()).norm() == 0.0);
    frame_jacobian(model, a, f, Ja);
    frame_jacobian(again, b, f, Jb);
    CHECK((Ja - Jb).norm() == 0.0);
  }
  std::istringstream bad("aeroqp-chain 1\njoint j1 twisty 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1 0 0 1 -1 1 1\n");
  bool threw = false;
  try {
    read_chain(bad);
  } catch (const aeroqp::ModelError& e) {
    threw = std::string(e.what()).find("line 2") != std::string::npos;
  }
  CHECK(threw);
  return aeroqp_test::report("test_chain_io");
}
