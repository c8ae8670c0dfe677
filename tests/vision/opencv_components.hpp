#pragma once
// The vision tests' reference for components: OpenCV's connectedComponentsWithStats
// (the stock chain's label step). Shared by components_test.cpp and
// fused_label_test.cpp so that both labelling paths meet the same check.

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "tgboa/bench/stock_chain.hpp"
#include "tgboa/vision/components.hpp"

namespace tgboa::testing {

// set (our labelling of mask, non-zero = object) against OpenCV's on mask:
// same count, the same pixels under a one-to-one label map, and identical
// statistics and centroids.
inline void expect_set_same_as_opencv(const cv::Mat& mask, const vision::ComponentSet& set, const std::string& what) {
  bench::StockChain chain;
  const int cv_n = chain.label(mask);
  const cv::Mat& cv_labels = chain.labels();
  const cv::Mat& cv_stats = chain.stats();
  const cv::Mat& cv_centroids = chain.centroids();
  ASSERT_EQ(static_cast<int>(set.objects.size()), cv_n) << what;

  std::vector<int> to_cv(set.objects.size() + 1, -1);
  std::vector<int> from_cv(static_cast<std::size_t>(cv_n) + 1, -1);
  std::size_t painted = 0;
  for (const vision::Run& r : set.runs) {
    ASSERT_GE(r.label, 1);
    for (int x = r.x_begin; x < r.x_end; ++x) {
      const int l = cv_labels.at<int>(r.y, x);
      ASSERT_GT(l, 0) << what << " pixel " << x << "," << r.y << " is background for OpenCV";
      auto& a = to_cv[static_cast<std::size_t>(r.label)];
      auto& b = from_cv[static_cast<std::size_t>(l)];
      if (a < 0) a = l;
      if (b < 0) b = r.label;
      ASSERT_EQ(a, l) << what << ": our object " << r.label << " spans two OpenCV labels";
      ASSERT_EQ(b, r.label) << what << ": OpenCV label " << l << " spans two of our objects";
      ++painted;
    }
  }
  ASSERT_EQ(painted, static_cast<std::size_t>(cv::countNonZero(mask))) << what;
  for (std::size_t i = 0; i < set.objects.size(); ++i) {
    const vision::ObjectStats& o = set.objects[i];
    const int l = to_cv[i + 1];
    ASSERT_GT(l, 0);
    EXPECT_EQ(o.area_px, cv_stats.at<int>(l, cv::CC_STAT_AREA)) << what;
    EXPECT_EQ(o.left_px, cv_stats.at<int>(l, cv::CC_STAT_LEFT)) << what;
    EXPECT_EQ(o.top_px, cv_stats.at<int>(l, cv::CC_STAT_TOP)) << what;
    EXPECT_EQ(o.width_px, cv_stats.at<int>(l, cv::CC_STAT_WIDTH)) << what;
    EXPECT_EQ(o.height_px, cv_stats.at<int>(l, cv::CC_STAT_HEIGHT)) << what;
    EXPECT_NEAR(o.centroid_u_px, cv_centroids.at<double>(l, 0), 1e-9) << what;
    EXPECT_NEAR(o.centroid_v_px, cv_centroids.at<double>(l, 1), 1e-9) << what;
  }
}

}  // namespace tgboa::testing
