// granstiff export vtk|lammps CHECKPOINT --out DIR: a checkpoint for ParaView / VTK
// (libdem/io/export_vtkhdf.hpp) or as LAMMPS input (libdem/io/export_lammps.hpp).
#include <cstdio>
#include <memory>

#include "apps/commands.hpp"
#include "libdem/io/checkpoint.hpp"
#include "libdem/io/export_h5md.hpp"
#include "libdem/io/export_lammps.hpp"
#include "libdem/io/export_vtkhdf.hpp"

namespace granstiff {

void register_export(CLI::App& app) {
  auto* cmd = app.add_subcommand("export", "Write a checkpoint for other tools: vtk (VTKHDF files ParaView and VTK open: "
                                           "the spheres, the contact network, the cell), lammps (a data file and an "
                                           "input deck with the same contact law) or h5md (the particles for MDAnalysis "
                                           "and VMD, lengths in nm).");
  struct Args {
    std::string format, checkpoint, out;
    bool force = false;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("format", a->format, "vtk, lammps or h5md")->required()->check(CLI::IsMember({"vtk", "lammps", "h5md"}));
  cmd->add_option("checkpoint", a->checkpoint, "Checkpoint file (.h5)")->required();
  cmd->add_option("--out", a->out, "Folder for grains.vtkhdf, contacts.vtkhdf and cell.vtkhdf (vtk) or "
                                   "packing.data and in.granstiff (lammps); h5md: the file to write")->required();
  cmd->add_flag("--force", a->force, "overwrite those files if they exist");
  cmd->callback([a] {
    const dem::Checkpoint c = dem::read_checkpoint(a->checkpoint);
    if (a->format == "vtk") {
      for (const auto& p : dem::export_vtkhdf(c, a->out, a->force)) std::printf("%s\n", p.c_str());
    } else if (a->format == "h5md") {
      dem::export_h5md(c, a->out, a->force);
      std::printf("%s\n", a->out.c_str());
    } else {
      const auto [data, deck] = dem::export_lammps(c, a->checkpoint, a->out, a->force);
      std::printf("%s\n%s\n", data.c_str(), deck.c_str());
    }
  });
}

}  // namespace granstiff
