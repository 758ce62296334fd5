#include <stdexcept>

#include <opencv2/imgcodecs.hpp>

#include "plot/figures.hpp"

namespace plot {

void writePng(const std::string& path, const cv::Mat& image) {
  bool ok = false;
  try {
    ok = cv::imwrite(path, image);
  } catch (const cv::Exception& e) {
    throw std::runtime_error(path + ": cannot write PNG: " + e.what());
  }
  if (!ok) throw std::runtime_error(path + ": cannot write PNG (missing folder or bad extension?)");
}

}  // namespace plot
