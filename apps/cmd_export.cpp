// granstiff export vtk CHECKPOINT --out DIR: a checkpoint for ParaView / VTK (libdem/io/export_vtkhdf.hpp).
#include <cstdio>
#include <memory>

#include "apps/commands.hpp"
#include "libdem/io/checkpoint.hpp"
#include "libdem/io/export_vtkhdf.hpp"

namespace granstiff {

void register_export(CLI::App& app) {
  auto* cmd = app.add_subcommand("export", "Write a checkpoint for other tools: vtk (VTKHDF files ParaView and VTK open: "
                                           "the spheres, the contact network, the cell).");
  struct Args {
    std::string format, checkpoint, out;
    bool force = false;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("format", a->format, "vtk")->required()->check(CLI::IsMember({"vtk"}));
  cmd->add_option("checkpoint", a->checkpoint, "Checkpoint file (.h5)")->required();
  cmd->add_option("--out", a->out, "Folder for grains.vtkhdf, contacts.vtkhdf and cell.vtkhdf")->required();
  cmd->add_flag("--force", a->force, "overwrite those files if they exist");
  cmd->callback([a] {
    const dem::Checkpoint c = dem::read_checkpoint(a->checkpoint);
    for (const auto& p : dem::export_vtkhdf(c, a->out, a->force)) std::printf("%s\n", p.c_str());
  });
}

}  // namespace granstiff
