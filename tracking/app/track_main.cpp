// `track`: leading-edge tracker and splitting-angle fit
#include "core/cli.hpp"
#include "core/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"track: leading-edge tracker and splitting-angle fit"};
  gd::CommonOptions common;
  gd::add_common_options(app, common, "track video.avi --scale 0.39 --fps 50 -o out/");
  return gd::run_cli("track", app, argc, argv,
                     [] { throw gd::Error("track", "not implemented yet in this build"); });
}
