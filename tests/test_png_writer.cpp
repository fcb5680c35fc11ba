// PNG writing: write with engine::writePng, read back with libpng's own simplified
// reader (an independent path) and compare every byte; frame naming and errors.

#include "engine/render/png_writer.hpp"

#include <png.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "test_support.hpp"

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace fbsim::engine {
namespace {

using fbsim::testing::TempDir;

// Reads an 8-bit RGB image with libpng's png_image API.
Image readPngWithLibpng(const std::filesystem::path& path) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  if (png_image_begin_read_from_file(&png, path.c_str()) == 0) {
    throw std::runtime_error("libpng cannot read " + path.string() + ": " + png.message);
  }
  png.format = PNG_FORMAT_RGB;
  Image image(static_cast<int>(png.width), static_cast<int>(png.height));
  if (png_image_finish_read(&png, nullptr, image.rgb.data(), 0, nullptr) == 0) {
    throw std::runtime_error("libpng cannot decode " + path.string() + ": " + png.message);
  }
  return image;
}

// An image whose every byte depends on x, y and channel, with both extremes 0 and 255,
// so that a swapped row, column or channel shows.
Image makePattern(int width, int height) {
  Image image(width, height);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      std::uint8_t* p = image.pixel(x, y);
      p[0] = static_cast<std::uint8_t>((x * 7 + y * 3) % 256);
      p[1] = static_cast<std::uint8_t>((x * y + 11) % 256);
      p[2] = static_cast<std::uint8_t>(x == 0 ? 255 : (y == 0 ? 0 : (x ^ y) % 256));
    }
  }
  return image;
}

TEST(PngWriter, WrittenPixelsReadBackIdentically) {
  const TempDir dir;
  const Image image = makePattern(37, 23);  // odd sizes: no row padding assumption
  const std::filesystem::path file = dir.path() / "pattern.png";
  writePng(file, image);
  const Image back = readPngWithLibpng(file);
  ASSERT_EQ(back.width, 37);
  ASSERT_EQ(back.height, 23);
  EXPECT_EQ(back.rgb, image.rgb);
}

TEST(PngWriter, UnwritablePathThrowsNamingIt) {
  const std::filesystem::path file = "/nonexistent_fbsim_dir/sub/frame.png";
  try {
    writePng(file, makePattern(4, 4));
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
  }
}

TEST(PngWriter, ImageWithWrongBufferSizeIsRejected) {
  Image image = makePattern(4, 4);
  image.rgb.pop_back();
  const TempDir dir;
  EXPECT_THROW(writePng(dir.path() / "x.png", image), std::invalid_argument);
  EXPECT_THROW(Image(0, 3), std::invalid_argument);
}

TEST(PngFrameSink, NamesFramesWithSixDigitsAndCreatesTheDirectory) {
  const TempDir dir;
  PngFrameSink sink(dir.path() / "a" / "b");
  EXPECT_TRUE(std::filesystem::is_directory(dir.path() / "a" / "b"));
  const auto path = sink.write(12, makePattern(8, 6));
  EXPECT_EQ(path, dir.path() / "a" / "b" / "frame_000012.png");
  EXPECT_TRUE(std::filesystem::exists(path));
  EXPECT_EQ(PngFrameSink::framePath("d", 0), std::filesystem::path("d") / "frame_000000.png");
  EXPECT_EQ(PngFrameSink::framePath("d", 999999), std::filesystem::path("d") / "frame_999999.png");
  EXPECT_THROW((void)PngFrameSink::framePath("d", 1000000), std::invalid_argument);
  EXPECT_THROW((void)PngFrameSink::framePath("d", -1), std::invalid_argument);
}

TEST(PngFrameSink, RemovesOnlyStaleFramesOfItsPattern) {
  const TempDir dir;
  PngFrameSink sink(dir.path());
  sink.write(0, makePattern(2, 2));
  sink.write(7, makePattern(2, 2));
  for (const char* keep : {"frame_1.png", "notes.txt", "frame_0000001.png"}) std::ofstream(dir.path() / keep) << "x";
  EXPECT_EQ(sink.removeStaleFrames(), 2);
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "frame_000000.png"));
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "frame_1.png"));
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "notes.txt"));
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "frame_0000001.png"));
}

TEST(PngFrameSink, RefusesAFileWhereTheDirectoryShouldBe) {
  const TempDir dir;
  std::ofstream(dir.path() / "file") << "x";
  EXPECT_THROW(PngFrameSink(dir.path() / "file"), std::runtime_error);
}

}  // namespace
}  // namespace fbsim::engine
