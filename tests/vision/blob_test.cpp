// The hand region: components, moments and contour against OpenCV's own.

#include "vision/blob.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>
#include <set>

using namespace lippmann::vision;

namespace {

Mask random_blobs(int w, int h, unsigned seed) {
  std::mt19937 rng(seed);
  cv::Mat m = cv::Mat::zeros(h, w, CV_8UC1);
  for (int i = 0; i < 12; ++i)
    cv::ellipse(m, cv::Point(int(rng() % unsigned(w)), int(rng() % unsigned(h))),
                cv::Size(int(2 + rng() % 30), int(2 + rng() % 20)), double(rng() % 180), 0, 360, 1, -1);
  for (int i = 0; i < 200; ++i) m.at<std::uint8_t>(int(rng() % unsigned(h)), int(rng() % unsigned(w))) = 1;
  Mask out;
  out.resize(w, h);
  std::copy(m.data, m.data + std::size_t(w) * std::size_t(h), out.data.begin());
  return out;
}

}  // namespace

TEST(Blob, LargestComponentMatchesOpenCv) {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const Mask mask = random_blobs(160, 120, seed);
    BlobWorkspace ws;
    const auto blob = largest_component(mask, 1, ws);
    cv::Mat src(120, 160, CV_8UC1, const_cast<std::uint8_t*>(mask.data.data())), labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(src, labels, stats, centroids, 8);
    int best = -1;
    for (int i = 1; i < n; ++i)
      if (best < 0 || stats.at<int>(i, cv::CC_STAT_AREA) > stats.at<int>(best, cv::CC_STAT_AREA)) best = i;
    ASSERT_TRUE(blob.has_value());
    ASSERT_GT(best, 0);
    EXPECT_EQ(blob->area_px, stats.at<int>(best, cv::CC_STAT_AREA));
    EXPECT_NEAR(blob->centroid.x, centroids.at<double>(best, 0), 1e-9);
    EXPECT_NEAR(blob->centroid.y, centroids.at<double>(best, 1), 1e-9);
    EXPECT_EQ(blob->bbox.x0, stats.at<int>(best, cv::CC_STAT_LEFT));
    EXPECT_EQ(blob->bbox.width(), stats.at<int>(best, cv::CC_STAT_WIDTH));
    EXPECT_EQ(blob->bbox.height(), stats.at<int>(best, cv::CC_STAT_HEIGHT));

    // Its outer contour visits the same pixels as findContours' outer border.
    std::vector<Vec2> contour;
    trace_outer_contour(mask, int(blob->start.x), int(blob->start.y), contour);
    cv::Mat only = (labels == best) / 255;
    std::vector<std::vector<cv::Point>> cv_contours;
    cv::findContours(only, cv_contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    ASSERT_EQ(cv_contours.size(), 1u);
    std::set<std::pair<int, int>> ours, theirs;
    for (const Vec2& p : contour) ours.insert({int(p.x), int(p.y)});
    for (const cv::Point& p : cv_contours[0]) theirs.insert({p.x, p.y});
    EXPECT_EQ(ours, theirs) << "seed " << seed;
    // One step per point, 8-connected.
    for (std::size_t i = 0; i + 1 < contour.size(); ++i) {
      EXPECT_LE(std::abs(contour[i + 1].x - contour[i].x), 1);
      EXPECT_LE(std::abs(contour[i + 1].y - contour[i].y), 1);
    }
  }
}

TEST(Blob, MinimumAreaAndEmptyMasks) {
  Mask m;
  m.resize(20, 10);
  BlobWorkspace ws;
  EXPECT_FALSE(largest_component(m, 1, ws).has_value());
  m.row(3)[4] = 1;
  m.row(4)[5] = 1;  // diagonal: one 8-connected component of 2
  auto b = largest_component(m, 2, ws);
  ASSERT_TRUE(b.has_value());
  EXPECT_EQ(b->area_px, 2);
  EXPECT_FALSE(largest_component(m, 3, ws).has_value());
  std::vector<Vec2> c;
  trace_outer_contour(m, 4, 3, c);
  EXPECT_EQ(c.size(), 2u);
  Mask one;
  one.resize(1, 1);
  one.data[0] = 1;
  trace_outer_contour(one, 0, 0, c);
  EXPECT_EQ(c.size(), 1u);
}
