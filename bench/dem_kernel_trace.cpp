// bench_dem_kernel_trace: runs the DEM engine for a few hundred steps on a packing and writes what
// the force routine produced (per-particle force and torque, per-pair force, tangential history,
// the contact stress of every step) to a binary file; with --compare A B, prints the largest
// relative difference between two such files. It is how a change of the force kernel's
// arithmetic (operation order, SIMD lanes) is checked against the kernel before it: build the
// old and the new library, trace both, compare.
//
//   bench_dem_kernel_trace CHECKPOINT --steps 300 [--mu 0.4] [--shear-rate 0] --out FILE
//   bench_dem_kernel_trace --compare A B
//
// Relative differences are per array: max |a - b| / max |a| over the array (so a component that
// is zero in one and 1e-30 in the other does not read as 100 %).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "libdem/io/checkpoint.hpp"
#include "libdem/engine/engine.hpp"

namespace {

struct Trace {
  std::vector<std::string> names;
  std::vector<std::vector<double>> arrays;
  void add(const std::string& name, const std::vector<double>& a) {
    names.push_back(name);
    arrays.push_back(a);
  }
};

std::vector<double> flatten(const std::vector<dem::Vec3>& v) {
  std::vector<double> out;
  out.reserve(3 * v.size());
  for (const auto& x : v) out.insert(out.end(), {x.x(), x.y(), x.z()});
  return out;
}

void write_trace(const std::string& path, const Trace& t) {
  std::ofstream f(path, std::ios::binary);
  const std::uint64_t n = t.names.size();
  f.write(reinterpret_cast<const char*>(&n), sizeof n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint64_t len = t.names[i].size(), m = t.arrays[i].size();
    f.write(reinterpret_cast<const char*>(&len), sizeof len);
    f.write(t.names[i].data(), static_cast<std::streamsize>(len));
    f.write(reinterpret_cast<const char*>(&m), sizeof m);
    f.write(reinterpret_cast<const char*>(t.arrays[i].data()), static_cast<std::streamsize>(m * sizeof(double)));
  }
}

Trace read_trace(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error("cannot read " + path);
  Trace t;
  std::uint64_t n = 0;
  f.read(reinterpret_cast<char*>(&n), sizeof n);
  for (std::uint64_t i = 0; i < n; ++i) {
    std::uint64_t len = 0, m = 0;
    f.read(reinterpret_cast<char*>(&len), sizeof len);
    std::string name(len, ' ');
    f.read(name.data(), static_cast<std::streamsize>(len));
    f.read(reinterpret_cast<char*>(&m), sizeof m);
    std::vector<double> a(m);
    f.read(reinterpret_cast<char*>(a.data()), static_cast<std::streamsize>(m * sizeof(double)));
    t.add(name, a);
  }
  return t;
}

int compare(const std::string& a_path, const std::string& b_path) {
  const Trace a = read_trace(a_path), b = read_trace(b_path);
  double worst = 0;
  for (std::size_t i = 0; i < a.names.size() && i < b.names.size(); ++i) {
    const auto& x = a.arrays[i];
    const auto& y = b.arrays[i];
    if (x.size() != y.size()) {
      std::printf("%-28s sizes differ: %zu vs %zu\n", a.names[i].c_str(), x.size(), y.size());
      worst = INFINITY;
      continue;
    }
    double scale = 0, diff = 0;
    std::size_t differing = 0;
    for (std::size_t k = 0; k < x.size(); ++k) {
      scale = std::max(scale, std::abs(x[k]));
      diff = std::max(diff, std::abs(x[k] - y[k]));
      differing += x[k] != y[k];
    }
    const double rel = scale > 0 ? diff / scale : diff;
    worst = std::max(worst, rel);
    std::printf("%-28s max |a-b| / max |a| = %.3e  (%zu of %zu values differ)\n", a.names[i].c_str(), rel,
                differing, x.size());
  }
  std::printf("largest relative difference: %.3e\n", worst);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"DEM force-kernel trace: run steps, dump forces; or compare two dumps"};
  std::string checkpoint, out;
  std::vector<std::string> compare_files;
  std::int64_t steps = 300;
  double mu = -1, shear_rate = 0;
  app.add_option("checkpoint", checkpoint, "packing to start from");
  app.add_option("--steps", steps, "steps to run");
  app.add_option("--mu", mu, "friction (default: the checkpoint's)");
  app.add_option("--shear-rate", shear_rate, "cell shear rate L_xy, 1/s (0: the cell held still)");
  app.add_option("--out", out, "trace file to write");
  app.add_option("--compare", compare_files, "two trace files to compare")->expected(2);
  CLI11_PARSE(app, argc, argv);
  if (!compare_files.empty()) return compare(compare_files[0], compare_files[1]);
  if (checkpoint.empty() || out.empty()) {
    std::cerr << "need CHECKPOINT and --out (or --compare A B)\n";
    return 2;
  }
  dem::Checkpoint c = dem::read_checkpoint(checkpoint);
  dem::EngineSettings settings;
  settings.material = c.meta.material;
  double d = 0;
  for (double r : c.state.particles.radius) d += 2.0 * r;
  settings.skin = 0.1 * d / static_cast<double>(c.state.particles.size());
  settings.relaxation = dem::Relaxation::local_damping;
  settings.damping = 0.0;
  settings.fixed_time_step = 2e-8;
  const double friction = mu >= 0 ? mu : c.state.friction;
  c.state.pairs.position_at_build.clear();  // a list of this build_pairs (as bench_dem_throughput)
  dem::Engine engine(settings, std::move(c.state));
  engine.set_friction(friction);
  engine.initialise_forces();
  dem::Mat3 L = dem::Mat3::Zero();
  L(0, 1) = shear_rate;
  Trace t;
  std::vector<double> stress;
  for (std::int64_t k = 0; k < steps; ++k) {
    engine.step(L);
    const dem::Mat3& s = engine.stress();
    stress.insert(stress.end(), s.data(), s.data() + 9);
  }
  const dem::State& s = engine.state();
  t.add("stress (every step)", stress);
  t.add("particle force", flatten(s.particles.force));
  t.add("particle torque", flatten(s.particles.torque));
  t.add("particle velocity", flatten(s.particles.velocity));
  t.add("pair force", flatten(s.pair_forces.force));
  t.add("pair normal", flatten(s.pair_forces.normal));
  t.add("pair normal_force", s.pair_forces.normal_force);
  t.add("pair overlap", s.pair_forces.overlap);
  t.add("history tangential_force", flatten(s.history.tangential_force));
  std::vector<double> sliding(s.history.sliding.begin(), s.history.sliding.end());
  t.add("history sliding", sliding);
  write_trace(out, t);
  std::cout << "wrote " << out << " after " << steps << " steps, " << engine.rebuilds() << " rebuilds\n";
  return 0;
}
