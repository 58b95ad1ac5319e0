#include "models/quantile.h"

#include <gtest/gtest.h>

namespace murk {
namespace {

TEST(Quantile, TheMedianOfAnEvenCountIsTheMeanOfTheMiddleTwo) {
  // mine_dust's ten final errors of one batch, unsorted.
  const std::vector<double> e{0.216, 0.101, 0.399, 0.284, 0.471, 0.404, 0.257, 0.291, 0.237, 0.289};
  EXPECT_DOUBLE_EQ(Quantile(e, 0.5), (0.284 + 0.289) / 2);
  EXPECT_DOUBLE_EQ(Quantile({3.0, 1.0, 2.0}, 0.5), 2.0);
}

TEST(Quantile, IsLinearBetweenOrderStatisticsAsNumpysDefault) {
  // numpy.quantile([1, 2, 4, 8, 16], q) for q = 0, 0.1, 0.9, 0.99, 1.
  const std::vector<double> x{16.0, 1.0, 8.0, 2.0, 4.0};
  EXPECT_DOUBLE_EQ(Quantile(x, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(Quantile(x, 0.1), 1.4);
  EXPECT_DOUBLE_EQ(Quantile(x, 0.9), 12.8);
  EXPECT_DOUBLE_EQ(Quantile(x, 0.99), 15.68);
  EXPECT_DOUBLE_EQ(Quantile(x, 1.0), 16.0);
  EXPECT_EQ(Quantile({}, 0.5), 0.0);
  EXPECT_EQ(Quantile({7.0}, 0.99), 7.0);
}

}  // namespace
}  // namespace murk
