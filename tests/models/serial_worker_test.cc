#include "models/serial_worker.h"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace murk {
namespace {

TEST(SerialWorker, RunsTasksInTheOrderPostedOnItsOwnThread) {
  std::vector<int> order;
  std::thread::id ran_on;
  {
    SerialWorker worker(true, 4);  // a small capacity: Post blocks and resumes
    for (int i = 0; i < 200; ++i) worker.Post([&, i] {
      order.push_back(i);
      ran_on = std::this_thread::get_id();
    });
    worker.Finish();
  }
  ASSERT_EQ(order.size(), 200u);
  for (int i = 0; i < 200; ++i) EXPECT_EQ(order[static_cast<std::size_t>(i)], i);
  EXPECT_NE(ran_on, std::this_thread::get_id());
}

TEST(SerialWorker, NotConcurrentRunsEachTaskAtOnce) {
  SerialWorker worker(false);
  int ran = 0;
  worker.Post([&] { ++ran; });
  EXPECT_EQ(ran, 1);  // before Post returned
  EXPECT_THROW(worker.Post([] { throw std::runtime_error("task"); }), std::runtime_error);
}

TEST(SerialWorker, AFailedTaskStopsTheWorkAndIsRethrown) {
  SerialWorker worker(true);
  std::atomic<int> after{0};
  worker.Post([] { throw std::runtime_error("broken frame"); });
  // Later tasks never run; a Post after the failure, or Finish, rethrows it.
  bool rethrown = false;
  try {
    for (int i = 0; i < 100000; ++i) {
      worker.Post([&] { ++after; });
      std::this_thread::yield();
    }
  } catch (const std::runtime_error& e) {
    rethrown = std::string(e.what()) == "broken frame";
  }
  EXPECT_THROW(worker.Finish(), std::runtime_error);
  EXPECT_TRUE(rethrown);
  EXPECT_EQ(after.load(), 0);
}

}  // namespace
}  // namespace murk
