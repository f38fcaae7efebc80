// image_diff A.png B.png MAX_MEAN MAX_SHARE [DIFF.png]: compares two images of the same size by
// their mean absolute difference per channel (0-255) and the share of pixels where some channel
// differs by more than 40; exit 0 when both are within their bounds, 1 when not, 2 when an image
// cannot be read or the sizes differ. Screenshot tests compare by tolerance with it: a browser's
// software rasteriser or a compiler's rounding moves edges by a pixel, not the scene.
#include <cstdio>
#include <cstdlib>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: image_diff A.png B.png MAX_MEAN MAX_SHARE [DIFF.png]\n");
    return 2;
  }
  const cv::Mat a = cv::imread(argv[1], cv::IMREAD_COLOR), b = cv::imread(argv[2], cv::IMREAD_COLOR);
  if (a.empty() || b.empty()) {
    std::fprintf(stderr, "image_diff: cannot read %s\n", a.empty() ? argv[1] : argv[2]);
    return 2;
  }
  if (a.size() != b.size()) {
    std::fprintf(stderr, "image_diff: %s is %dx%d, %s is %dx%d\n", argv[1], a.cols, a.rows, argv[2], b.cols, b.rows);
    return 2;
  }
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  const cv::Scalar mean = cv::mean(diff);
  const double mean_all = (mean[0] + mean[1] + mean[2]) / 3.0;
  std::vector<cv::Mat> channels;
  cv::split(diff, channels);
  cv::Mat worst = cv::max(cv::max(channels[0], channels[1]), channels[2]);
  const double share = static_cast<double>(cv::countNonZero(worst > 40)) / static_cast<double>(worst.total());
  if (argc > 5) cv::imwrite(argv[5], diff * 4);
  const double max_mean = std::atof(argv[3]), max_share = std::atof(argv[4]);
  std::printf("image_diff: mean difference %.3f (bound %.3f), pixels differing by > 40: %.4f%% (bound %.4f%%)\n",
              mean_all, max_mean, 100 * share, 100 * max_share);
  return mean_all <= max_mean && share <= max_share ? 0 : 1;
}
