#pragma once
// A plain-text description of a kinematics Model, so that a robot described once (URDF, DH table, or an
// aeroqp.models entry in Python) can be loaded by C++ programs that embed the kernel without Python:
//
//   aeroqp-chain 1
//   vehicle_frame <name>
//   actuated <x> <y> <z> <yaw> <pitch> <roll>              (0 or 1 each)
//   joint <name> <revolute|prismatic|fixed> <T_parent_joint: 16 numbers, row-major>
//         <axis: 3 numbers> <lower> <upper> <velocity_limit>   (rad, rad/s or m, m/s; "inf" allowed)
//   frame <name> <joint index, -1 = vehicle> <T_joint_frame: 16 numbers, row-major>
//
// One record per line, in chain order; blank lines and lines starting with '#' are ignored.
// Numbers are written with 17 significant digits, so a write/read round trip is exact.
#include <iosfwd>
#include <string>

#include "aeroqp/kinematics/model.hpp"

namespace aeroqp::kinematics {

/// Writes `model` in the aeroqp-chain format.
void write_chain(const Model& model, std::ostream& out);

/// Reads a Model; throws ModelError naming the line on malformed input (and the Model's own errors).
Model read_chain(std::istream& in);

/// File versions of write_chain / read_chain; throw ModelError if the file cannot be opened.
void save_chain(const Model& model, const std::string& path);
Model load_chain(const std::string& path);

}  // namespace aeroqp::kinematics
