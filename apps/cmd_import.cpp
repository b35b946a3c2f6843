// granstiff import arrays|lammps INPUT --out CK.h5 [material] [--friction MU]: a packing made by
// another program as a full checkpoint (libdem/protocol/import_packing.hpp, docs/import.md).
#include <toml++/toml.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "apps/commands.hpp"
#include "libdem/io/checkpoint.hpp"
#include "libdem/io/packing_arrays.hpp"
#include "libdem/io/packing_lammps.hpp"
#include "libdem/io/text_file.hpp"

namespace granstiff {

namespace {

struct ImportArgs {
  std::string format, input, out, material_file, label = "imported", contacts;
  double shear_modulus = 0, poisson = 0, density = 0, friction = 0, max_overlap = 0.05;
  bool force = false;
};

// The [material] table of a TOML file (a scene file has one), each value checked as a scene's is.
dem::Material material_from_file(const std::string& path) {
  toml::table root;
  try {
    root = toml::parse(dem::read_text(path), path);
  } catch (const toml::parse_error& e) {
    std::ostringstream m;
    m << "--material " << path << ":" << e.source().begin.line << ": " << e.description();
    throw std::runtime_error(m.str());
  }
  const toml::table* t = root["material"].as_table();
  if (!t) throw std::runtime_error("--material " + path + ": no [material] table");
  dem::Material m;
  const auto get = [&](const char* key) {
    const auto v = (*t)[key].value<double>();
    if (!v) throw std::runtime_error("--material " + path + ": [material] " + key + " is missing or not a number");
    return *v;
  };
  m.shear_modulus = get("shear_modulus");
  m.poisson = get("poisson");
  m.density = get("density");
  return m;
}

void check_material(const dem::Material& m, const std::string& where) {
  if (!(m.shear_modulus > 0) || !std::isfinite(m.shear_modulus))
    throw std::runtime_error(where + "shear_modulus " + std::to_string(m.shear_modulus) + " must be > 0 (Pa)");
  if (!(m.poisson > -1 && m.poisson < 0.5))
    throw std::runtime_error(where + "poisson " + std::to_string(m.poisson) + " must be in (-1, 0.5)");
  if (!(m.density > 0) || !std::isfinite(m.density))
    throw std::runtime_error(where + "density " + std::to_string(m.density) + " must be > 0 (kg/m^3)");
}

}  // namespace

void register_import(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "import", "Make a checkpoint of another program's packing: arrays (an HDF5 file of positions, radii, cell "
                "and optionally contacts with their tangential forces), lammps or liggghts (a data file or a dump's last frame, "
                "with --contacts a local dump of the contacts).");
  auto a = std::make_shared<ImportArgs>();
  cmd->add_option("format", a->format, "arrays, lammps or liggghts")->required()->check(CLI::IsMember({"arrays", "lammps", "liggghts"}));
  cmd->add_option("input", a->input, "The file to read")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", a->out, "The checkpoint to write (.h5); an existing file is kept unless --force")->required();
  cmd->add_option("--material", a->material_file, "A TOML file with a [material] table (shear_modulus, poisson, "
                                                  "density; a scene file will do)");
  const std::vector<CLI::Option*> by_flags = {
      cmd->add_option("--shear-modulus", a->shear_modulus, "G of the particles, Pa (instead of --material)"),
      cmd->add_option("--poisson", a->poisson, "Poisson's ratio of the particles (instead of --material)"),
      cmd->add_option("--density", a->density, "density of the particles, kg/m^3 (instead of --material)")};
  cmd->add_option("--friction", a->friction, "mu of the state (default 0: frictionless, tangential forces dropped)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--max-overlap", a->max_overlap, "refuse overlaps above this fraction of the smaller radius "
                                                   "(default 0.05)")->check(CLI::PositiveNumber);
  cmd->add_option("--contacts", a->contacts, "lammps, liggghts: a `dump local` of the contacts with their tangential "
                                             "forces (the columns docs/import.md gives; its last frame, of the atoms' "
                                             "timestep)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--label", a->label, "the checkpoint's label (default imported)");
  cmd->add_flag("--force", a->force, "overwrite --out if it exists");
  cmd->callback([a, by_flags] {
    std::size_t flags = 0;
    for (const CLI::Option* o : by_flags) flags += o->count() > 0;
    if (a->material_file.empty() ? flags != by_flags.size() : flags != 0)
      throw std::runtime_error("import: give the material either as --material FILE.toml or as all of --shear-modulus, "
                               "--poisson and --density");
    dem::ImportSettings s;
    s.material = a->material_file.empty() ? dem::Material{a->shear_modulus, a->poisson, a->density}
                                          : material_from_file(a->material_file);
    check_material(s.material, a->material_file.empty() ? "import: --" : "--material " + a->material_file + ": ");
    s.friction = a->friction;
    s.max_overlap = a->max_overlap;
    s.label = a->label;
    if (std::filesystem::exists(a->out) && !a->force)
      throw std::runtime_error("import: --out " + a->out + " exists (pass --force to overwrite it)");
    dem::ForeignPacking packing;
    dem::ImportReport r;
    dem::Checkpoint c;
    try {
      if (!a->contacts.empty() && a->format == "arrays")
        throw std::invalid_argument("--contacts is for the lammps and liggghts formats (an arrays file holds its own /contacts)");
      packing = a->format == "arrays" ? dem::read_packing_arrays(a->input) : dem::read_lammps_packing(a->input);
      if (!a->contacts.empty()) {
        // A dump's contacts must be of its last frame's timestep (a data file has none to check).
        const long long step = dem::is_lammps_dump(a->input) ? dem::lammps_dump_timestep(a->input) : -1;
        if (a->format == "lammps") dem::read_lammps_contacts(a->contacts, packing, step);
        else dem::read_liggghts_contacts(a->contacts, packing, step);
      }
      c = dem::import_packing(packing, s, &r);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(std::string("import ") + a->format + ": " + e.what());
    }
    dem::write_checkpoint(a->out, c.state, c.observables, c.meta);
    std::printf("%s: %zu particles, %zu touching pairs (largest overlap %.3g of the smaller radius), p = %.4g kPa\n",
                a->out.c_str(), c.state.particles.size(), r.n_touching, r.max_overlap_fraction,
                c.observables.pressure / 1e3);
    if (s.friction > 0) {
      if (!packing.has_contacts)
        std::printf("  mu = %g: the file gives no tangential forces, every contact starts with f_T = 0\n", s.friction);
      else
        std::printf("  mu = %g: %zu contacts given a tangential force, %zu listed contacts not touching dropped, "
                    "%zu at the Coulomb limit (capped, sliding)\n",
                    s.friction, r.n_history, r.n_dropped_gaps, r.n_capped);
    }
  });
}

}  // namespace granstiff
