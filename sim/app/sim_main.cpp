// `sim`: CFD-DEM simulator of the vibro-fluidized bed
#include "core/cli.hpp"
#include "core/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"sim: CFD-DEM simulator of the vibro-fluidized bed"};
  gd::CommonOptions common;
  gd::add_common_options(app, common, "sim run scenario.toml -o run.h5");
  return gd::run_cli("sim", app, argc, argv,
                     [] { throw gd::Error("sim", "not implemented yet in this build"); });
}
