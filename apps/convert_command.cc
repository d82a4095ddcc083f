// `sceneglue convert`: reference models from other formats into COLMAP's.
#include <memory>

#include "apps/commands.h"
#include "apps/option_registrars.h"
#include "pipelines/convert.h"

namespace sceneglue {

void RegisterConvertCommand(CLI::App& app) {
  auto* convert = app.add_subcommand("convert", "Convert reference models into COLMAP models");
  convert->require_subcommand(1);
  auto nvm = std::make_shared<ConvertOptions>();
  auto* n = convert->add_subcommand("nvm", "VisualSfM NVM_V3 (Aachen v1.0's aachen_cvpr2018_db.nvm) + intrinsics list");
  n->add_option("--nvm", nvm->input, "NVM file")->required()->check(CLI::ExistingFile);
  AddIntrinsicsOption(n, nvm->intrinsics, "Intrinsics list of the NVM images")->required();
  n->add_option("--out", nvm->out, "Output model folder")->required();
  AddModelFormatOption(n, nvm->format);
  n->callback([nvm] { RunConvertNvm(*nvm); });
  auto strecha = std::make_shared<ConvertOptions>();
  auto* s = convert->add_subcommand("strecha", "Strecha <image>.camera files (fountain-P11, Herz-Jesu, ...)");
  s->add_option("--cameras", strecha->input, "Folder of .camera files")->required()->check(CLI::ExistingDirectory);
  s->add_option("--out", strecha->out, "Output model folder")->required();
  AddModelFormatOption(s, strecha->format);
  s->callback([strecha] { RunConvertStrecha(*strecha); });
  auto nerf = std::make_shared<ConvertOptions>();
  auto* f = convert->add_subcommand("nerf", "NeRF / instant-ngp transforms.json (OpenGL camera axes)");
  f->add_option("--transforms", nerf->input, "transforms.json")->required()->check(CLI::ExistingFile);
  f->add_option("--images", nerf->image_root,
                "Folder the image names are relative to (default: the transforms file's folder)");
  f->add_option("--out", nerf->out, "Output model folder")->required();
  AddModelFormatOption(f, nerf->format);
  f->callback([nerf] { RunConvertNerf(*nerf); });
}

}  // namespace sceneglue
