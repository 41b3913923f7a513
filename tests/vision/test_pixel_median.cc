// The segmentation's medians against the plain selection they replace, and
// the object functions' scans limited to a mask's bound.
#include <gtest/gtest.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "fbd/vision/object_track.h"
#include "fbd/vision/pixel_median.h"
#include "fbd/vision/untouched_zeros.h"

namespace fbd::vision {
namespace {

uint8_t selected(std::vector<uint8_t> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// Odd and even counts, a single frame, more frames than a byte counts, and
// values that pile up at the ends of the range.
TEST(PixelMedian, EqualsTheSelectionAtEveryPixel) {
  cv::RNG rng(7);
  for (int n : {1, 2, 3, 8, 61, 300}) {
    std::vector<cv::Mat> frames;
    for (int k = 0; k < n; ++k) {
      cv::Mat f(9, 37, CV_8UC1);
      rng.fill(f, cv::RNG::UNIFORM, 0, 256);
      f.row(0).setTo(k % 2 ? 255 : 0);
      f.row(1).setTo(static_cast<int>(rng.uniform(250, 256)));
      frames.push_back(f);
    }
    const cv::Mat m = median_of_frames(frames);
    ASSERT_EQ(m.type(), CV_8UC1);
    ASSERT_EQ(m.size(), frames[0].size());
    for (int y = 0; y < m.rows; ++y)
      for (int x = 0; x < m.cols; ++x) {
        std::vector<uint8_t> v;
        for (const cv::Mat& f : frames) v.push_back(f.at<uint8_t>(y, x));
        ASSERT_EQ(m.at<uint8_t>(y, x), selected(v)) << "n " << n << " at " << x << "," << y;
      }
  }
}

TEST(PixelMedian, ValueOfAnImageEqualsTheSelection) {
  cv::RNG rng(3);
  for (int cols : {1, 2, 5, 640}) {
    cv::Mat img(3, cols, CV_8UC1);
    rng.fill(img, cv::RNG::NORMAL, 20, 15);
    std::vector<uint8_t> v(img.begin<uint8_t>(), img.end<uint8_t>());
    EXPECT_EQ(median_value(img), selected(v)) << cols;
    // A view into a larger image (not continuous) reads only its own pixels.
    cv::Mat big(10, cols + 4, CV_8UC1, cv::Scalar(255));
    img.copyTo(big(cv::Rect(2, 3, cols, 3)));
    EXPECT_EQ(median_value(big(cv::Rect(2, 3, cols, 3))), selected(v)) << cols;
  }
  cv::Mat f(1, 4, CV_32F);
  f.at<float>(0) = 3, f.at<float>(1) = 1, f.at<float>(2) = 4, f.at<float>(3) = 2;
  EXPECT_EQ(median_value(f), 3.0);
}

TEST(PixelMedian, ObjectFunctionsGiveTheSameWithAMaskBound) {
  ObjectFrame f;
  f.bgr = cv::Mat::zeros(90, 160, CV_8UC3);
  f.mask = cv::Mat::zeros(90, 160, CV_8UC1);
  cv::ellipse(f.mask, {71, 40}, {9, 5}, 30, 0, 360, 255, cv::FILLED);
  ObjectFrame bounded = f;
  bounded.mask_bound = cv::Rect(55, 28, 40, 30);  // loose, as a hand box is
  EXPECT_EQ(object_bbox(bounded), object_bbox(f));
  EXPECT_EQ(object_in_view(bounded, 12), object_in_view(f, 12));
  EXPECT_NEAR(object_centroid(bounded).x, object_centroid(f).x, 1e-9);
  EXPECT_NEAR(object_centroid(bounded).y, object_centroid(f).y, 1e-9);
  EXPECT_NEAR(object_centroid(f).x, 71.0, 0.1);
  // A bound reaching past the frame is clipped to it.
  bounded.mask_bound = cv::Rect(-20, -20, 400, 400);
  EXPECT_EQ(object_bbox(bounded), object_bbox(f));
}

// Pages of the image that hold no written pixel stay unmapped (what the
// source-resolution masks are made with), and it reads as zeros throughout.
TEST(UntouchedZeros, IsZeroAndMapsOnlyThePagesWritten) {
  const long page = sysconf(_SC_PAGESIZE);
  cv::Mat m = untouched_zeros({1280, 720}, CV_8UC1);
  ASSERT_EQ(m.size(), cv::Size(1280, 720));
  ASSERT_EQ(m.type(), CV_8UC1);
  ASSERT_TRUE(m.isContinuous());
  m(cv::Rect(600, 300, 40, 30)).setTo(255);
  const auto start = reinterpret_cast<uintptr_t>(m.data) / page * page;
  const size_t pages = (reinterpret_cast<uintptr_t>(m.data) + m.total() - start + page - 1) / page;
  std::vector<unsigned char> resident(pages);
  ASSERT_EQ(mincore(reinterpret_cast<void*>(start), pages * page, resident.data()), 0);
  size_t mapped = 0;
  for (unsigned char r : resident) mapped += r & 1;
  EXPECT_GE(mapped, 1u);
  EXPECT_LE(mapped, 12u) << "of " << pages << " pages";  // 30 rows of 1280 bytes
  EXPECT_EQ(cv::countNonZero(m), 40 * 30);
  EXPECT_EQ(cv::boundingRect(m), cv::Rect(600, 300, 40, 30));
  // Shared, cloned and released like any image; a small one comes from the heap.
  cv::Mat shared = m;
  m.release();
  EXPECT_EQ(cv::countNonZero(shared.clone()), 40 * 30);
  const cv::Mat small = untouched_zeros({8, 8}, CV_32FC1);
  EXPECT_EQ(small.type(), CV_32FC1);
  EXPECT_EQ(cv::countNonZero(small), 0);
}

}  // namespace
}  // namespace fbd::vision
