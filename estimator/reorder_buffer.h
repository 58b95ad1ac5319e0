// Live sensor messages back into the order a SensorSource gives: topics
// arrive on their own connections, so an image may come after IMU samples
// stamped later than it.  The buffer holds each message for `window_ns` of
// the newest stamp seen and releases them in stamp order, IMU samples
// before images of the same stamp (SensorSource::Next's rule), so the
// filter is fed live as `murk replay` feeds it from a file.  A message
// stamped before one already released (later than the window) is dropped
// and counted.
#pragma once

#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "models/messages.h"

namespace murk::estimator {

class ReorderBuffer {
 public:
  explicit ReorderBuffer(std::int64_t window_ns) : window_ns_(window_ns) {}

  void Push(SensorMessage message);
  /// The next message whose stamp is at least window_ns older than the
  /// newest pushed, or every message left when `flush`; nullopt if none.
  std::optional<SensorMessage> Pop(bool flush = false);
  /// Messages dropped as too late so far.
  int dropped() const { return dropped_; }

 private:
  // (stamp, IMU first): the order of SensorSource::Next.
  using Key = std::pair<std::int64_t, std::size_t>;  // stamp, variant index (ImuSample 0)
  static Key KeyOf(const SensorMessage& m) { return {StampOf(m), m.index()}; }

  std::int64_t window_ns_;
  std::vector<SensorMessage> held_;  // a min-heap by Before
  std::int64_t newest_ns_{INT64_MIN};
  std::optional<Key> last_released_;
  int dropped_{0};
};

}  // namespace murk::estimator
