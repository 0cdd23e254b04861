#include "aeroqp/kinematics/chain_io.hpp"

#include <cctype>
#include <fstream>
#include <istream>
#include <limits>
#include <ostream>
#include <sstream>

#include "aeroqp/errors.hpp"

namespace aeroqp::kinematics {

namespace {

constexpr const char* kMagic = "aeroqp-chain";
constexpr int kFormatVersion = 1;

const char* type_name(JointType t) {
  switch (t) {
    case JointType::Revolute:
      return "revolute";
    case JointType::Prismatic:
      return "prismatic";
    case JointType::Fixed:
      return "fixed";
  }
  return "fixed";
}

const std::string& checked_name(const std::string& name) {
  for (char c : name) {
    if (std::isspace(static_cast<unsigned char>(c))) {
      throw ModelError("chain: name '" + name + "' holds whitespace and cannot be written");
    }
  }
  return name;
}

void write_matrix(std::ostream& out, const Eigen::Matrix4d& T) {
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) out << ' ' << T(r, c);
}

// One line of the file, split into words, with its line number for error messages.
struct Record {
  int line = 0;
  std::istringstream words;

  [[noreturn]] void fail(const std::string& what) const {
    throw ModelError("chain line " + std::to_string(line) + ": " + what);
  }
  std::string word(const char* what) {
    std::string w;
    if (!(words >> w)) fail(std::string("missing ") + what);
    return w;
  }
  double number(const char* what) {
    const std::string w = word(what);
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(w, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != w.size()) fail(std::string("expected a number for ") + what + ", got '" + w + "'");
    return v;
  }
  int integer(const char* what) {
    const double v = number(what);
    if (v != static_cast<int>(v)) fail(std::string(what) + " must be an integer");
    return static_cast<int>(v);
  }
  Eigen::Matrix4d matrix(const char* what) {
    Eigen::Matrix4d T;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) T(r, c) = number(what);
    return T;
  }
  void end() {
    std::string extra;
    if (words >> extra) fail("unexpected trailing '" + extra + "'");
  }
};

}  // namespace

void write_chain(const Model& model, std::ostream& out) {
  const auto precision = out.precision(17);
  out << kMagic << ' ' << kFormatVersion << '\n';
  out << "vehicle_frame " << checked_name(model.vehicle_frame()) << '\n';
  out << "actuated";
  for (bool a : model.actuated_vehicle()) out << ' ' << (a ? 1 : 0);
  out << '\n';
  for (int i = 0; i < model.n_joints(); ++i) {
    const JointSpec& j = model.joint(i);
    out << "joint " << checked_name(j.name) << ' ' << type_name(j.type);
    write_matrix(out, j.T_parent_joint);
    out << ' ' << j.axis.x() << ' ' << j.axis.y() << ' ' << j.axis.z() << ' ' << j.lower << ' ' << j.upper
        << ' ' << j.velocity_limit << '\n';
  }
  for (int f = 1; f < model.n_frames(); ++f) {
    out << "frame " << checked_name(model.frame_name(f)) << ' ' << model.frame_joint(f);
    write_matrix(out, model.frame_placement(f).matrix());
    out << '\n';
  }
  out.precision(precision);
}

Model read_chain(std::istream& in) {
  std::vector<JointSpec> joints;
  std::vector<FrameSpec> frames;
  std::array<bool, kVehicleDof> actuated{true, true, true, true, false, false};
  std::string vehicle_frame = "vehicle";
  bool header = false;
  std::string text;
  for (int line = 1; std::getline(in, text); ++line) {
    Record rec;
    rec.line = line;
    rec.words.str(text);
    std::string key;
    if (!(rec.words >> key) || key[0] == '#') continue;
    if (!header) {
      if (key != kMagic) rec.fail(std::string("not an aeroqp chain (expected '") + kMagic + " 1')");
      if (rec.integer("format version") != kFormatVersion) rec.fail("unsupported format version");
      rec.end();
      header = true;
    } else if (key == "vehicle_frame") {
      vehicle_frame = rec.word("vehicle frame name");
      rec.end();
    } else if (key == "actuated") {
      for (bool& a : actuated) {
        const int v = rec.integer("actuated flag");
        if (v != 0 && v != 1) rec.fail("actuated flags must be 0 or 1");
        a = v == 1;
      }
      rec.end();
    } else if (key == "joint") {
      JointSpec j;
      j.name = rec.word("joint name");
      const std::string type = rec.word("joint type");
      if (type == "revolute") {
        j.type = JointType::Revolute;
      } else if (type == "prismatic") {
        j.type = JointType::Prismatic;
      } else if (type == "fixed") {
        j.type = JointType::Fixed;
      } else {
        rec.fail("unknown joint type '" + type + "' (revolute, prismatic or fixed)");
      }
      j.T_parent_joint = rec.matrix("T_parent_joint");
      for (int k = 0; k < 3; ++k) j.axis[k] = rec.number("axis");
      j.lower = rec.number("lower");
      j.upper = rec.number("upper");
      j.velocity_limit = rec.number("velocity_limit");
      rec.end();
      joints.push_back(std::move(j));
    } else if (key == "frame") {
      FrameSpec f;
      f.name = rec.word("frame name");
      f.joint = rec.integer("frame joint index");
      f.T_joint_frame = rec.matrix("T_joint_frame");
      rec.end();
      frames.push_back(std::move(f));
    } else {
      rec.fail("unknown record '" + key + "'");
    }
  }
  if (!header) throw ModelError("chain: empty input (expected 'aeroqp-chain 1')");
  return Model(std::move(joints), std::move(frames), actuated, std::move(vehicle_frame));
}

void save_chain(const Model& model, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw ModelError("path: cannot write '" + path + "'");
  write_chain(model, out);
  if (!out) throw ModelError("path: write to '" + path + "' failed");
}

Model load_chain(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ModelError("path: cannot open '" + path + "'");
  return read_chain(in);
}

}  // namespace aeroqp::kinematics
