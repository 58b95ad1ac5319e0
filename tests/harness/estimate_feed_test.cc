#include "harness/estimate_feed.h"

#include <gtest/gtest.h>

#include <chrono>
#include <stdexcept>
#include <thread>

namespace murk {
namespace {

EstimateSnapshot WithResets(int resets) {
  EstimateSnapshot s;
  s.initialized = true;
  s.resets = resets;
  return s;
}

TEST(EstimateFeed, GivesTheLatestSnapshotAtOrBeforeTheStep) {
  EstimateFeed feed;
  EXPECT_FALSE(feed.At(-3).initialized);  // before the run: nothing yet
  feed.Publish(0, WithResets(0));
  feed.Publish(1, WithResets(1));
  feed.Publish(2, WithResets(2));
  EXPECT_EQ(feed.At(1).resets, 1);
  EXPECT_EQ(feed.At(2).resets, 2);
  feed.Publish(3, std::nullopt);  // a step that did not change the filter
  EXPECT_EQ(feed.At(3).resets, 2);
}

TEST(EstimateFeed, WaitsForTheConsumerToReachTheStep) {
  EstimateFeed feed;
  feed.Publish(0, WithResets(0));
  std::thread consumer([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    feed.Publish(1, WithResets(1));
    feed.Publish(2, WithResets(7));
  });
  EXPECT_EQ(feed.At(2).resets, 7);  // not step 0's, which was there at once
  consumer.join();
}

TEST(EstimateFeed, AStoppedConsumerMakesTheControllerThrowInsteadOfWaiting) {
  EstimateFeed feed;
  feed.Publish(0, WithResets(0));
  std::thread consumer([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    feed.Stop();
  });
  EXPECT_THROW(feed.At(5), std::runtime_error);
  consumer.join();
  EXPECT_EQ(feed.At(0).resets, 0);  // what was published is still there
}

}  // namespace
}  // namespace murk
