// The filter session's reorder buffer: stamp order with the IMU first on ties, a
// window of hold, late messages dropped and counted.
#include "estimator/reorder_buffer.h"

#include <gtest/gtest.h>

namespace murk::estimator {
namespace {

SensorMessage Imu(std::int64_t t) {
  ImuSample s;
  s.t_ns = t;
  return s;
}
SensorMessage Img(std::int64_t t) {
  Image im;
  im.t_ns = t;
  return im;
}

TEST(ReorderBuffer, ReleasesInSourceOrderAfterTheWindow) {
  ReorderBuffer b(10);
  b.Push(Imu(0));
  b.Push(Imu(5));
  b.Push(Img(5));  // after the IMU sample of its stamp …
  b.Push(Img(3));  // … and before a later one, although it came later
  EXPECT_FALSE(b.Pop());  // nothing is 10 older than the newest (5)
  b.Push(Imu(14));  // releases what is at least 10 older: 0, 3
  std::vector<std::pair<std::int64_t, std::size_t>> order;  // stamp, 0 IMU / 1 image
  while (auto m = b.Pop()) order.emplace_back(StampOf(*m), m->index());
  EXPECT_EQ(order, (std::vector<std::pair<std::int64_t, std::size_t>>{{0, 0}, {3, 1}}));
  b.Push(Imu(20));
  order.clear();
  while (auto m = b.Pop()) order.emplace_back(StampOf(*m), m->index());
  EXPECT_EQ(order, (std::vector<std::pair<std::int64_t, std::size_t>>{{5, 0}, {5, 1}}));
  order.clear();
  while (auto m = b.Pop(true)) order.emplace_back(StampOf(*m), m->index());
  EXPECT_EQ(order, (std::vector<std::pair<std::int64_t, std::size_t>>{{14, 0}, {20, 0}}));
  b.Push(Img(19));  // before the last released: too late
  b.Push(Imu(20));  // a repeat
  b.Push(Img(20));  // an image on the last IMU stamp still fits
  EXPECT_EQ(b.dropped(), 2);
  ASSERT_TRUE(b.Pop(true));
}

}  // namespace
}  // namespace murk::estimator
