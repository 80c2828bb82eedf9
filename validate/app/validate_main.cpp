// `validate`: compare simulated and real footage, metric by metric
#include "core/cli.hpp"
#include "core/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"validate: compare simulated and real footage, metric by metric", "validate"};
  gd::CommonOptions common;
  gd::add_common_options(app, common, "validate sim_out/ real_out/ -o report/");
  return gd::run_cli("validate", app, argc, argv,
                     [] { throw gd::Error("validate", "not implemented yet in this build"); });
}
