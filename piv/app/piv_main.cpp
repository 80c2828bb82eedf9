// `piv`: particle image velocimetry (MATPIV multipass)
#include "core/cli.hpp"
#include "core/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"piv: particle image velocimetry (MATPIV multipass)"};
  gd::CommonOptions common;
  gd::add_common_options(app, common, "piv A.png B.png -o field.h5");
  return gd::run_cli("piv", app, argc, argv,
                     [] { throw gd::Error("piv", "not implemented yet in this build"); });
}
