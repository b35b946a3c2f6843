// granstiff inspect CHECKPOINT [--json]
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "apps/commands.hpp"
#include "libdem/io/checkpoint.hpp"
#include "libstiff/solve/report.hpp"

namespace granstiff {

namespace {

// The documented, stable object of `inspect --json` (docs/cli.md).
nlohmann::json inspect_json(const dem::Checkpoint& c) {
  const dem::Observables& o = c.observables;
  nlohmann::json j;
  j["file_schema_version"] = c.schema_version;
  j["label"] = c.meta.label;
  j["n_particles"] = c.state.particles.size();
  j["n_contacts"] = o.n_contacts;
  j["pressure"] = o.pressure;
  j["q"] = o.q;
  j["q_normal"] = o.q_normal;
  j["q_tangential"] = o.q_tangential;
  j["solid_fraction"] = o.solid_fraction;
  j["coordination"] = o.coordination;
  j["coordination_no_rattlers"] = o.coordination_no_rattlers;
  j["n_rattlers"] = o.n_rattlers;
  j["sliding_fraction"] = o.sliding_fraction;
  j["unbalanced_force_ratio"] = o.unbalanced_force_ratio;
  j["kinetic_energy"] = o.kinetic_energy;
  j["friction"] = c.state.friction;
  j["step"] = o.step;
  j["time"] = o.time;
  j["stress"] = stiff::matrix_json(o.stress);
  j["strain"] = stiff::matrix_json(o.strain);
  j["volume_strain"] = o.volume_strain;
  j["shear_strain"] = o.shear_strain;
  j["fabric"] = stiff::matrix_json(o.fabric);
  j["elastic_energy"] = o.elastic_energy;
  j["inertial_number"] = o.inertial_number;
  if (c.meta.star_point) {
    const auto& s = *c.meta.star_point;
    j["star_point"] = {{"index", s.index}, {"gamma", s.gamma}, {"gamma_over_phi0", s.gamma_over_phi0},
                       {"pressure", s.pressure}, {"q", s.q}, {"volume_strain", s.volume_strain},
                       {"phi0", s.phi0}, {"phi0_overlaps", s.phi0_overlaps}};
  }
  j["creator_version"] = c.creator_version;
  j["git_hash"] = c.git_hash;
  return j;
}

}  // namespace

void register_inspect(CLI::App& app) {
  auto* cmd = app.add_subcommand("inspect", "Summarise a checkpoint: N, contacts, p, q, phi, k, rattlers, "
                                            "sliding fraction, unbalanced force ratio.");
  auto path = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  cmd->add_option("checkpoint", *path, "Checkpoint file (.h5)")->required();
  cmd->add_flag("--json", *json, "Print one JSON object (fields in docs/cli.md)");
  cmd->callback([path, json] {
    const dem::Checkpoint c = dem::read_checkpoint(*path);
    if (*json) {
      std::cout << inspect_json(c).dump(2) << "\n";
      return;
    }
    const dem::Observables& o = c.observables;
    std::printf("%s (%s, step %lld, t = %.4g s)\n", path->c_str(), c.meta.label.c_str(),
                static_cast<long long>(o.step), o.time);
    std::printf("  particles            %zu\n", c.state.particles.size());
    std::printf("  contacts             %lld\n", static_cast<long long>(o.n_contacts));
    std::printf("  pressure p           %.2f kPa\n", o.pressure / 1e3);
    std::printf("  deviator q           %.3f kPa (normal %.3f, tangential %.3f)\n", o.q / 1e3,
                o.q_normal / 1e3, o.q_tangential / 1e3);
    std::printf("  solid fraction       %.4f\n", o.solid_fraction);
    std::printf("  coordination k       %.3f (rattlers excluded: %.3f, %lld rattlers)\n", o.coordination,
                o.coordination_no_rattlers, static_cast<long long>(o.n_rattlers));
    std::printf("  friction mu          %.3g, sliding fraction %.4f\n", c.state.friction, o.sliding_fraction);
    std::printf("  unbalanced force     %.3e (mean |net force| / mean |contact force|)\n",
                o.unbalanced_force_ratio);
    if (c.meta.star_point)
      std::printf("  star point           #%lld, gamma/Phi0 = %.4g\n",
                  static_cast<long long>(c.meta.star_point->index), c.meta.star_point->gamma_over_phi0);
  });
}

}  // namespace granstiff
