// Test helper: writes a simulator-like recording (sim_bag.h) into RUN/input/ for script tests.
//   make_sim_bag RUN [--seed N] [--seconds S] [--nan-points N] [--raw-image ENCODING] [--no-camera]
#include <cstdlib>
#include <cstring>
#include <iostream>

#include "sim_bag.h"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: make_sim_bag RUN [--seed N] [--seconds S] [--nan-points N] [--raw-image ENCODING] [--no-camera]\n";
    return 2;
  }
  metroloc::test::SimBagOptions o;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> const char* {
      if (i + 1 >= argc) std::exit(2);
      return argv[++i];
    };
    if (a == "--seed") o.seed = static_cast<unsigned>(std::atoi(next()));
    else if (a == "--seconds") o.duration_s = std::atof(next());
    else if (a == "--nan-points") o.nan_points_per_frame = std::atoi(next());
    else if (a == "--raw-image") o.raw_image_encoding = next();
    else if (a == "--no-camera") o.camera = false;
    else {
      std::cerr << "make_sim_bag: unknown option " << a << "\n";
      return 2;
    }
  }
  const std::filesystem::path run = argv[1];
  std::filesystem::create_directories(run / "input");
  metroloc::test::writeSimBag(run / "input" / "recording.bag", o);
  metroloc::test::writeText(run / "input" / "rig.yaml", metroloc::test::simRigYaml(o));
  return 0;
}
