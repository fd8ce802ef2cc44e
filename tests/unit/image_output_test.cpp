// A render's image files and its per-pixel state: the files read back to
// the pixels written, the temporaries are gone, the sRGB curve is the
// standard's; the state saves, restores and joins from shards exactly.
#include "run/image_output.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "render/image_reduction.hpp"
#include "strata/job.hpp"

namespace strata {
namespace {

namespace fs = std::filesystem;

TEST(ImageOutput, FilesReadBackToTheirPixelsAndLeaveNoTemporaries) {
  const fs::path dir = fs::path(::testing::TempDir()) / "strata_image_output";
  fs::remove_all(dir);
  Job job;
  job.name = "img";
  job.type = "render";
  Render r;
  r.width = 3;
  r.height = 2;
  r.exposure = 1;
  job.kind = r;
  job.target_rel = 0.1;
  Image img;
  img.width = 3;
  img.height = 2;
  for (int i = 0; i < 18; ++i) {
    img.mean.push_back(0.1f * static_cast<float>(i));
    img.variance.push_back(0.01f * static_cast<float>(i));
  }
  img.spp = {1, 2, 3, 4, 5, 6};
  write_image_outputs(dir, job, img);
  const RgbImage mean = read_rgb_image(dir / "img.exr");
  EXPECT_EQ(mean.width, 3);
  EXPECT_EQ(mean.height, 2);
  EXPECT_EQ(mean.rgb, img.mean);
  EXPECT_EQ(read_rgb_image(dir / "img.variance.exr").rgb, img.variance);
  EXPECT_TRUE(fs::exists(dir / "img.png"));
  EXPECT_TRUE(fs::exists(dir / "img.spp.exr"));
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    ++files;
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  }
  EXPECT_EQ(files, 4);
  EXPECT_THROW(read_rgb_image(dir / "missing.exr"), std::runtime_error);
  fs::remove_all(dir);
}

TEST(ImageOutput, SrgbIsTheStandardCurve) {
  EXPECT_EQ(srgb8(0), 0);
  EXPECT_EQ(srgb8(-1), 0);
  EXPECT_EQ(srgb8(1), 255);
  EXPECT_EQ(srgb8(7), 255);
  EXPECT_EQ(srgb8(0.001f), 3);  // the linear toe: 12.92 v 255 = 3.29
  EXPECT_EQ(srgb8(0.2f), 124);  // (1.055 v^(1/2.4) - 0.055) 255 = 123.55
}

TEST(ImageReduction, SavesRestoresAndJoinsExactly) {
  ImageReduction a(4, 0), b(2, 4);
  for (std::size_t i = 0; i < a.state().size(); ++i) a.state()[i] = 1.0 / (3.0 + i);
  for (std::size_t i = 0; i < b.state().size(); ++i) b.state()[i] = -1.0 / (7.0 + i);
  a.set_merged(5);
  b.set_merged(5);
  const ImageReduction back = ImageReduction::restore(a.save(), 4, 0);
  EXPECT_EQ(back.state(), a.state());
  EXPECT_EQ(back.merged(), 5u);
  EXPECT_THROW(ImageReduction::restore(a.save(), 5, 0), std::runtime_error);
  EXPECT_THROW(ImageReduction::restore(b.save(), 2, 0), std::runtime_error);
  const ImageReduction joined = ImageReduction::join({a.save(), b.save()}, 6, 5);
  ASSERT_EQ(joined.pixels(), 6u);
  for (std::size_t i = 0; i < a.state().size(); ++i) EXPECT_EQ(joined.state()[i], a.state()[i]);
  for (std::size_t i = 0; i < b.state().size(); ++i)
    EXPECT_EQ(joined.state()[a.state().size() + i], b.state()[i]);
  EXPECT_THROW(ImageReduction::join({b.save(), a.save()}, 6, 5), std::runtime_error);
  EXPECT_THROW(ImageReduction::join({a.save()}, 6, 5), std::runtime_error);
  nlohmann::json bad = a.save();
  bad["state"] = "zz";
  EXPECT_THROW(ImageReduction::restore(bad, 4, 0), std::runtime_error);
}

}  // namespace
}  // namespace strata
