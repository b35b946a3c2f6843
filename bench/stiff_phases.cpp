// Phases of the static solve beside a bare CHOLMOD factor-and-solve of the same matrix, in the
// same run (issue 3). Usage: bench_stiff_phases [CHECKPOINT] [--cells N]
// Without a checkpoint: a disordered periodic FCC packing of 4 N^3 spheres (Hertz–Mindlin glass,
// mu = 0.4, overlaps ~4e-3 R), frozen, prestress terms off so K is symmetric (CHOLMOD).
#include <chrono>
#include <cstdio>
#include <random>
#include <string>

#include "libdem/forces.hpp"
#include "libdem/neighbours.hpp"
#include "libstiff/assembly.hpp"
#include "libstiff/network.hpp"
#include "libstiff/rattlers.hpp"
#include "libstiff/solvers.hpp"
#include "libstiff/static_solve.hpp"

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

stiff::ContactNetwork disordered_fcc(int cells, const dem::HertzMindlin& law) {
  const double R = 1e-4, d = 2 * R * (1 - 2e-3), a = d * std::sqrt(2.0);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  dem::State s;
  s.cell.H = a * cells * dem::Mat3::Identity();
  const dem::Vec3 basis[4] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  auto& p = s.particles;
  for (int i = 0; i < cells; ++i)
    for (int j = 0; j < cells; ++j)
      for (int k = 0; k < cells; ++k)
        for (const auto& b : basis) {
          const dem::Vec3 x = a * (dem::Vec3(i, j, k) + b + dem::Vec3::Constant(0.25)) +
                              2e-4 * d * dem::Vec3(u(rng), u(rng), u(rng));
          p.position.push_back(s.cell.H.inverse() * x);
          p.radius.push_back(R * (1 + 1e-3 * u(rng)));
        }
  const std::size_t n = p.radius.size();
  p.image.assign(n, dem::Int3::Zero());
  p.velocity.assign(n, dem::Vec3::Zero());
  p.angular_velocity.assign(n, dem::Vec3::Zero());
  p.mass.assign(n, 1.0);
  p.inertia.assign(n, 1.0);
  p.id.resize(n);
  s.pairs = dem::build_pairs(p, s.cell, 0.05 * R);
  dem::evaluate_forces(law, dem::Mat3::Zero(), 0.0, s);
  // Some tangential history, so that the network is frictional in earnest.
  std::vector<dem::Vec3> du(n), dt(n);
  for (std::size_t k = 0; k < n; ++k) {
    du[k] = 2e-4 * R * dem::Vec3(u(rng), u(rng), u(rng));
    dt[k] = 2e-4 * dem::Vec3(u(rng), u(rng), u(rng));
  }
  return stiff::network_from_state(dem::apply_increment(s, law, du, dt, dem::Mat3::Zero()), law);
}

}  // namespace

int main(int argc, char** argv) {
  std::string checkpoint;
  int cells = 14;  // 10,976 spheres
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--cells" && k + 1 < argc) cells = std::stoi(argv[++k]);
    else checkpoint = a;
  }
  auto t0 = Clock::now();
  const stiff::ContactNetwork net =
      checkpoint.empty() ? disordered_fcc(cells, dem::HertzMindlin::of(dem::Material{}, 0.4)) : stiff::read_network(checkpoint);
  const double t_read = since(t0);
  stiff::SolveOptions o;
  o.geometric = false;
  t0 = Clock::now();
  const stiff::StaticSolveResult r = stiff::static_solve(net, o);
  const double t_solve = since(t0);

  // Bare: the same K and L, straight into CHOLMOD (analyse + factorise + 6 solves).
  const stiff::RattlerRemoval rat = stiff::remove_rattlers(net);
  stiff::AssemblyOptions ao;
  ao.geometric = false;
  ao.contact_active = rat.active_contact;
  const stiff::Assembly as = stiff::assemble(net, r.dofs, ao);
  t0 = Clock::now();
  const stiff::Solution bare = stiff::solve(as.K, as.load, stiff::Backend::cholmod, true);
  const double t_bare = since(t0);

  std::printf("%s: %zu particles, %zu contacts, %zu unknowns, K nnz %ld\n",
              checkpoint.empty() ? "disordered FCC" : checkpoint.c_str(), r.n_particles, r.n_contacts, r.n_unknowns,
              static_cast<long>(as.K.nonZeros()));
  std::printf("phases (s): %s %.3f | rattlers %.3f | assembly %.3f | floppy %.3f | ordering %.3f | factorisation %.3f"
              " | solves %.3f | tensor %.3f | static_solve total %.3f\n",
              checkpoint.empty() ? "build" : "read", t_read, r.timings.rattlers, r.timings.assembly, r.timings.floppy,
              r.timings.analyse, r.timings.factorise, r.timings.solve, r.timings.tensor, t_solve);
  std::printf("bare CHOLMOD (%s, %s): analyse %.3f factorise %.3f solve %.3f total %.3f; factor nnz %.3g, %.3g flops\n",
              bare.report.method.c_str(), bare.report.ordering.c_str(), bare.report.analyse_seconds,
              bare.report.factorise_seconds, bare.report.solve_seconds, t_bare, bare.report.factor_nonzeros,
              bare.report.flops);
  std::printf("ratio static_solve / bare CHOLMOD = %.2f (goal <= 1.2); residual %.2e, rcond %.2e\n", t_solve / t_bare,
              r.residual, r.solver.rcond);
  return 0;
}
