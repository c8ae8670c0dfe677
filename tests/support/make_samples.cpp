// Writes the bundled sample frames pipelines/samples/paper_exp{1,2,3}.png:
// objects in exactly the regions of the paper's three experiments, on the
// seeded synthetic background. Run by hand (never by a test) when the
// generator changes: build/release/tests/tgboa_make_samples pipelines/samples

#include <opencv2/imgcodecs.hpp>
#include <cstdio>
#include <string>

#include "support/synthetic_frames.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: tgboa_make_samples OUT_DIR\n");
    return 2;
  }
  const tgboa::vision::RegionGrid grid(640, 480, 4, 4);
  for (int e = 1; e <= 3; ++e) {
    const cv::Mat f = tgboa::testing::frame_with_objects_in(grid, tgboa::testing::paper_experiment_blocked(e),
                                                            2023u + static_cast<unsigned>(e));
    const std::string path = std::string(argv[1]) + "/paper_exp" + std::to_string(e) + ".png";
    if (!cv::imwrite(path, f)) {
      std::fprintf(stderr, "tgboa_make_samples: cannot write %s\n", path.c_str());
      return 1;
    }
    std::printf("%s\n", path.c_str());
  }
  return 0;
}
