#include "render/png_writer.h"

#include <png.h>

#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace skyprune::render {

void writePng(const std::filesystem::path& path, const cv::Mat& bgr) {
  CV_Assert(bgr.type() == CV_8UC3);
  const std::string name = path.string();
  std::unique_ptr<FILE, int (*)(FILE*)> file(std::fopen(name.c_str(), "wb"), &std::fclose);
  if (!file) throw std::runtime_error(name + ": cannot create the file");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png != nullptr ? png_create_info_struct(png) : nullptr;
  if (info == nullptr) {
    png_destroy_write_struct(&png, nullptr);
    throw std::runtime_error(name + ": out of memory for libpng");
  }
  // libpng reports errors by longjmp: nothing with a destructor lives between here and the end.
  std::vector<png_bytep> rows(static_cast<std::size_t>(bgr.rows));
  for (int y = 0; y < bgr.rows; ++y) rows[static_cast<std::size_t>(y)] = const_cast<png_bytep>(bgr.ptr<png_byte>(y));
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw std::runtime_error(name + ": cannot write the PNG");
  }
  png_init_io(png, file.get());
  png_set_IHDR(png, info, static_cast<png_uint_32>(bgr.cols), static_cast<png_uint_32>(bgr.rows), 8, PNG_COLOR_TYPE_RGB,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, 3);  // OpenCV's imwrite default: fast, a little larger
  png_write_info(png, info);
  png_set_bgr(png);  // the pixels are BGR in memory
  png_write_image(png, rows.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  if (std::fflush(file.get()) != 0) throw std::runtime_error(name + ": cannot write the PNG");
}

}  // namespace skyprune::render
