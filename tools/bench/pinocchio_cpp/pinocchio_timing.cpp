// Times Pinocchio's dynamics algorithms in C++, on the state the Rust benchmark times, for `cargo xtask bench`.
//
//     pinocchio_timing STATE_FILE [--quick]
//     pinocchio_timing STATE_FILE --serve
//     pinocchio_timing STATE_FILE --count CALLS
//
// STATE_FILE is written by `crates/mrqp-urdf/benches/algorithms.rs` when MRQP_BENCH_STATE_DIR is set (one file per
// model, `<model>.state`). It names the model (a URDF loaded with a free-flyer root, as
// `pinocchio::urdf::buildModel(path, JointModelFreeFlyer(), model)`, or the tree itself, joint by joint: placement
// in the parent joint, spatial inertia, body name) and holds the exact q, v, a, tau the Rust side times, the
// frame of the frame-Jacobian benchmark and mrqp's RNEA torques on that state.
//
// Before timing, the program runs RNEA on the state and compares it with mrqp's torques (|x - ref| / max(1, |ref|));
// the JSON reports that error, and the program exits 1 when it exceeds 1e-9 (then both sides do not time the same
// computation). Each algorithm is timed as the Python script `tools/bench/pinocchio_timing.py` does: `repeat`
// batches of `number` calls, the median batch time per call, in microseconds. Prints on stdout:
//
//     {"pinocchio": "4.1.0", "model": "jvrc1", "nq": 51, "nv": 50, "repeat": 31, "number": 1000,
//      "rnea_check": {"max_rel_error": 1e-15, "tolerance": 1e-9}, "results_us": {"rnea/jvrc1": 7.9, ...},
//      "results_min_us": {"rnea/jvrc1": 7.7, ...}}
//
// (`results_min_us`: the fastest batch of each, less sensitive to the load of a shared machine.)
//
// `--serve` is the C++ half of `cargo xtask bench --paired N`: after the RNEA check the program prints one line
// `{"pinocchio": ..., "model": ..., "rnea_check": {...}}` and then answers each line `ID REPEAT NUMBER` of its
// standard input (ID an algorithm of the list below, without the model) with one line `MEDIAN_US MIN_US`, the
// same timing as above, so that the Rust and C++ timings of one algorithm can alternate within one run; an
// unknown ID is answered `error unknown algorithm ID`. It exits 0 at the end of its input.
//
// `--count CALLS` is the C++ half of the instruction counts (`valgrind --tool=callgrind
// --collect-atstart=no --toggle-collect='*counted_calls*' --dump-after='*counted_calls(*'`): after one warm-up
// call of each algorithm, every algorithm in the order below runs CALLS times inside the non-inlined
// `counted_calls`, so callgrind writes one dump per algorithm holding CALLS calls and nothing else. Prints
// the order of the algorithms, one id a line.
//
// The keys of `results_us` are the criterion benchmark ids of `crates/mrqp-urdf/benches/algorithms.rs`, each the
// Pinocchio call computing what the Rust function of that id computes:
//   rnea                      rnea(q, v, a)                         mrqp_dynamics::rnea
//   nle                       nonLinearEffects(q, v)                nonlinear_effects
//   crba                      crba(q) (WORLD convention)            crba
//   aba                       aba(q, v, tau)                        aba
//   joint_jacobians           computeJointJacobians(q)              compute_joint_jacobians
//   com_jacobian              jacobianCenterOfMass(q) (it also      jacobian_center_of_mass (also the CoM)
//                             computes the CoM and subtree CoMs)
//   forward_kinematics        forwardKinematics(q, v, a)            forward_kinematics_acceleration
//   frames_forward_kinematics framesForwardKinematics(q)            forward_kinematics + update_frame_placements
//   ccrba                     ccrba(q, v)                           ccrba
//   centroidal_rate           computeCentroidalMomentumTimeVariation(q, v, a)
//                                                                   centroidal_momentum_time_variation
//   frame_jacobian            getFrameJacobian(frame, LOCAL_WORLD_ALIGNED), after computeJointJacobians
//                                                                   frame_jacobian
//   integrate                 integrate(q, v)                       integrate
//
// Built by `cargo xtask bench` (xtask/src/bench.rs) with g++ -O3 -DNDEBUG against the headers of the `pin` wheel
// (the algorithms instantiated from the headers, as Pinocchio's own benchmarks are built; the URDF parser from
// libpinocchio_parsers.so), for the generic x86-64 CPU as the Rust side is built.

#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/algorithm/centroidal.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>
#include <pinocchio/parsers/urdf.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace pin = pinocchio;

namespace {

// RNEA agreement required between mrqp and Pinocchio on the timed state (the golden fixtures' tolerance).
constexpr double kRneaTolerance = 1e-9;

struct State {
  std::string name;
  std::string urdf;  // empty for an inline tree
  std::string frame;
  int nq = 0, nv = 0;
  Eigen::VectorXd q, v, a, tau, rnea;
  pin::Model model;
};

[[noreturn]] void fail(const std::string &file, int line, const std::string &what) {
  throw std::runtime_error(file + ":" + std::to_string(line) + ": " + what);
}

Eigen::VectorXd read_vector(std::istringstream &in, int n, const std::string &file, int line, const char *key) {
  Eigen::VectorXd x(n);
  for (int k = 0; k < n; ++k) {
    if (!(in >> x[k])) fail(file, line, std::string("`") + key + "` needs " + std::to_string(n) + " numbers");
  }
  return x;
}

// One line of an inline tree:
//   joint NAME PARENT TYPE [AX AY AZ] R00 R01 R02 R10 R11 R12 R20 R21 R22 TX TY TZ
//         MASS CX CY CZ IXX IXY IXZ IYY IYZ IZZ BODY
// TYPE is freeflyer, spherical, revolute, continuous or prismatic (the last three with a unit axis); the
// placement is the joint's frame in its parent joint's frame (rotation row by row, translation in m); the
// inertia is the body's, in the joint frame: mass (kg), centre of mass (m), rotational inertia about it (kg m²).
void add_joint(pin::Model &model, std::istringstream &in, const std::string &file, int line) {
  std::string name, type;
  long parent = -1;
  if (!(in >> name >> parent >> type)) fail(file, line, "`joint` needs NAME PARENT TYPE");
  if (parent < 0 || parent >= static_cast<long>(model.njoints))
    fail(file, line, "joint `" + name + "`: parent " + std::to_string(parent) + " is not an earlier joint");
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();
  bool has_axis = type == "revolute" || type == "continuous" || type == "prismatic";
  if (has_axis && !(in >> axis[0] >> axis[1] >> axis[2])) fail(file, line, "joint `" + name + "`: axis needed");
  double n[22];
  for (double &x : n) {
    if (!(in >> x)) fail(file, line, "joint `" + name + "`: placement and inertia need 22 numbers");
  }
  std::string body;
  if (!(in >> body)) fail(file, line, "joint `" + name + "`: body name missing");
  Eigen::Matrix3d r;
  r << n[0], n[1], n[2], n[3], n[4], n[5], n[6], n[7], n[8];
  pin::SE3 placement(r, Eigen::Vector3d(n[9], n[10], n[11]));
  Eigen::Matrix3d ic;
  ic << n[16], n[17], n[18], n[17], n[19], n[20], n[18], n[20], n[21];
  pin::Inertia inertia(n[12], Eigen::Vector3d(n[13], n[14], n[15]), ic);
  pin::JointIndex id;
  auto pid = static_cast<pin::JointIndex>(parent);
  if (type == "freeflyer") {
    id = model.addJoint(pid, pin::JointModelFreeFlyer(), placement, name);
  } else if (type == "spherical") {
    id = model.addJoint(pid, pin::JointModelSpherical(), placement, name);
  } else if (type == "revolute") {
    if (axis == Eigen::Vector3d::UnitX()) {
      id = model.addJoint(pid, pin::JointModelRX(), placement, name);
    } else if (axis == Eigen::Vector3d::UnitY()) {
      id = model.addJoint(pid, pin::JointModelRY(), placement, name);
    } else if (axis == Eigen::Vector3d::UnitZ()) {
      id = model.addJoint(pid, pin::JointModelRZ(), placement, name);
    } else {
      id = model.addJoint(pid, pin::JointModelRevoluteUnaligned(axis), placement, name);
    }
  } else if (type == "continuous") {
    id = model.addJoint(pid, pin::JointModelRevoluteUnboundedUnaligned(axis), placement, name);
  } else if (type == "prismatic") {
    id = model.addJoint(pid, pin::JointModelPrismaticUnaligned(axis), placement, name);
  } else {
    fail(file, line, "joint `" + name + "`: unknown type `" + type +
                         "` (freeflyer, spherical, revolute, continuous, prismatic)");
  }
  model.addJointFrame(id);
  model.appendBodyToJoint(id, inertia, pin::SE3::Identity());
  model.addBodyFrame(body, id);
}

State read_state(const std::string &file) {
  std::ifstream f(file);
  if (!f) throw std::runtime_error(file + ": cannot be read (written by the Rust bench under MRQP_BENCH_STATE_DIR)");
  State s;
  std::string text;
  int line = 0;
  bool inline_tree = false;
  std::map<std::string, Eigen::VectorXd *> vectors = {
      {"q", &s.q}, {"v", &s.v}, {"a", &s.a}, {"tau", &s.tau}, {"rnea", &s.rnea}};
  while (std::getline(f, text)) {
    ++line;
    std::istringstream in(text);
    std::string key;
    if (!(in >> key) || key[0] == '#') continue;
    if (line == 1) {
      std::string version;
      in >> version;
      if (key != "mrqp-bench-state" || version != "1")
        fail(file, line, "not an mrqp bench state (expected `mrqp-bench-state 1`)");
    } else if (key == "name") {
      in >> s.name;
    } else if (key == "urdf") {
      std::getline(in >> std::ws, s.urdf);
      pin::urdf::buildModel(s.urdf, pin::JointModelFreeFlyer(), s.model);
    } else if (key == "tree") {
      inline_tree = true;
    } else if (key == "joint") {
      if (!inline_tree) fail(file, line, "`joint` lines need a `tree` line before them");
      add_joint(s.model, in, file, line);
    } else if (key == "frame") {
      in >> s.frame;
    } else if (key == "nq") {
      in >> s.nq;
    } else if (key == "nv") {
      in >> s.nv;
    } else if (vectors.count(key)) {
      int n = key == "q" ? s.nq : s.nv;
      if (n <= 0) fail(file, line, "`nq` and `nv` must come before `" + key + "`");
      *vectors[key] = read_vector(in, n, file, line, key.c_str());
    } else {
      fail(file, line, "unknown key `" + key + "`");
    }
  }
  if (s.name.empty()) fail(file, line, "no `name` line");
  if (s.model.nq != s.nq || s.model.nv != s.nv)
    fail(file, line, "the model has nq " + std::to_string(s.model.nq) + ", nv " + std::to_string(s.model.nv) +
                         " but the state has nq " + std::to_string(s.nq) + ", nv " + std::to_string(s.nv));
  for (auto &[key, x] : vectors) {
    if (x->size() == 0) fail(file, line, "no `" + key + "` line");
  }
  if (!s.model.existFrame(s.frame)) fail(file, line, "frame `" + s.frame + "` is not in the model");
  return s;
}

double median(std::vector<double> x) {
  std::sort(x.begin(), x.end());
  size_t n = x.size();
  return n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
}

// Median and minimum over `repeat` batches of `number` calls of the time per call (µs).
std::pair<double, double> time_us(const std::function<void()> &f, int repeat, int number) {
  f();  // warm up
  std::vector<double> batches;
  batches.reserve(repeat);
  for (int r = 0; r < repeat; ++r) {
    auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < number; ++k) f();
    auto t1 = std::chrono::steady_clock::now();
    batches.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count() / number);
  }
  return {median(batches), *std::min_element(batches.begin(), batches.end())};
}

// The region callgrind counts in `--count` mode: `calls` calls of `f`, not inlined into its caller.
__attribute__((noinline)) void counted_calls(const std::function<void()> &f, int calls) {
  for (int k = 0; k < calls; ++k) f();
}

void usage() {
  std::cerr << "usage: pinocchio_timing STATE_FILE [--quick | --serve | --count CALLS]\n";
}

}  // namespace

int main(int argc, char **argv) {
  std::string file;
  bool quick = false, serve = false;
  int count = 0;
  for (int k = 1; k < argc; ++k) {
    std::string arg = argv[k];
    if (arg == "--quick") {
      quick = true;
    } else if (arg == "--serve") {
      serve = true;
    } else if (arg == "--count" && k + 1 < argc) {
      count = std::atoi(argv[++k]);
      if (count < 1 || count > 1000000) {
        std::cerr << "pinocchio_timing: --count needs a number of calls in [1, 1000000], got `" << argv[k] << "`\n";
        return 2;
      }
    } else if (file.empty() && !arg.empty() && arg[0] != '-') {
      file = arg;
    } else {
      usage();
      return 2;
    }
  }
  if (file.empty() || (quick + serve + (count > 0)) > 1) {
    usage();
    return 2;
  }
  State s;
  try {
    s = read_state(file);
  } catch (const std::exception &e) {
    std::cerr << "pinocchio_timing: " << e.what() << "\n";
    return 1;
  }
  const pin::Model &model = s.model;
  pin::Data data(model);
  const Eigen::VectorXd &q = s.q, &v = s.v, &a = s.a, &tau = s.tau;

  pin::rnea(model, data, q, v, a);
  double err = 0.0;
  for (int k = 0; k < model.nv; ++k) {
    err = std::max(err, std::abs(data.tau[k] - s.rnea[k]) / std::max(1.0, std::abs(s.rnea[k])));
  }

  const pin::FrameIndex frame = model.getFrameId(s.frame);
  pin::Data::Matrix6x jac = pin::Data::Matrix6x::Zero(6, model.nv);
  Eigen::VectorXd qout(model.nq);
  std::vector<std::pair<std::string, std::function<void()>>> calls = {
      {"rnea", [&] { pin::rnea(model, data, q, v, a); }},
      {"nle", [&] { pin::nonLinearEffects(model, data, q, v); }},
      {"crba", [&] { pin::crba(model, data, q); }},
      {"aba", [&] { pin::aba(model, data, q, v, tau); }},
      {"joint_jacobians", [&] { pin::computeJointJacobians(model, data, q); }},
      {"com_jacobian", [&] { pin::jacobianCenterOfMass(model, data, q); }},
      {"forward_kinematics", [&] { pin::forwardKinematics(model, data, q, v, a); }},
      {"frames_forward_kinematics", [&] { pin::framesForwardKinematics(model, data, q); }},
      {"ccrba", [&] { pin::ccrba(model, data, q, v); }},
      {"centroidal_rate", [&] { pin::computeCentroidalMomentumTimeVariation(model, data, q, v, a); }},
      {"frame_jacobian", [&] { pin::getFrameJacobian(model, data, frame, pin::LOCAL_WORLD_ALIGNED, jac); }},
      {"integrate", [&] { pin::integrate(model, q, v, qout); }},
  };
  if (!(err <= kRneaTolerance)) {
    std::cerr << "pinocchio_timing: " << file << ": Pinocchio's RNEA differs from mrqp's by " << err
              << " (relative; tolerance " << kRneaTolerance
              << "): the two sides would not time the same model and state\n";
    if (serve || count > 0) return 1;
  }
  pin::computeJointJacobians(model, data, q);  // getFrameJacobian reads the joint Jacobians
  if (count > 0) {
    for (auto &c : calls) c.second();  // warm up, outside the counted region
    for (auto &c : calls) {
      counted_calls(c.second, count);
      std::printf("%s/%s\n", c.first.c_str(), s.name.c_str());
    }
    return 0;
  }
  if (serve) {
    std::printf("{\"pinocchio\": \"%s\", \"model\": \"%s\", \"nq\": %d, \"nv\": %d, "
                "\"rnea_check\": {\"max_rel_error\": %.3e, \"tolerance\": %.0e}}\n",
                PINOCCHIO_VERSION, s.name.c_str(), model.nq, model.nv, err, kRneaTolerance);
    std::fflush(stdout);
    std::string request;
    while (std::getline(std::cin, request)) {
      std::istringstream in(request);
      std::string id;
      int rep = 0, num = 0;
      if (!(in >> id >> rep >> num) || rep < 1 || num < 1) {
        std::printf("error expected `ID REPEAT NUMBER` with positive counts, got `%s`\n", request.c_str());
      } else {
        auto it = std::find_if(calls.begin(), calls.end(), [&](const auto &c) { return c.first == id; });
        if (it == calls.end()) {
          std::printf("error unknown algorithm %s\n", id.c_str());
        } else {
          auto [us, min_us] = time_us(it->second, rep, num);
          std::printf("%.6f %.6f\n", us, min_us);
        }
      }
      std::fflush(stdout);
    }
    return 0;
  }
  const int repeat = quick ? 11 : 31;
  const int number = quick ? 200 : 1000;
  std::printf("{\"pinocchio\": \"%s\", \"model\": \"%s\", \"nq\": %d, \"nv\": %d, \"repeat\": %d, \"number\": %d,\n",
              PINOCCHIO_VERSION, s.name.c_str(), model.nq, model.nv, repeat, number);
  std::printf(" \"rnea_check\": {\"max_rel_error\": %.3e, \"tolerance\": %.0e},\n \"results_us\": {", err,
              kRneaTolerance);
  if (!(err <= kRneaTolerance)) {
    std::printf("}}\n");
    return 1;
  }
  std::vector<double> minima;
  for (size_t k = 0; k < calls.size(); ++k) {
    auto [us, min_us] = time_us(calls[k].second, repeat, number);
    minima.push_back(min_us);
    std::printf("%s\"%s/%s\": %.4f", k ? ", " : "", calls[k].first.c_str(), s.name.c_str(), us);
  }
  // The fastest batch of each: less sensitive to the load of a shared machine than the median.
  std::printf("},\n \"results_min_us\": {");
  for (size_t k = 0; k < calls.size(); ++k) {
    std::printf("%s\"%s/%s\": %.4f", k ? ", " : "", calls[k].first.c_str(), s.name.c_str(), minima[k]);
  }
  std::printf("}}\n");
  return 0;
}
