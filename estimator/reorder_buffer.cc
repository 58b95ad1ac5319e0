#include "estimator/reorder_buffer.h"

#include <algorithm>

namespace murk::estimator {
namespace {

// std::push_heap keeps the largest first; the earliest message is wanted.
bool Later(const SensorMessage& a, const SensorMessage& b) {
  return std::make_pair(StampOf(a), a.index()) > std::make_pair(StampOf(b), b.index());
}

}  // namespace

void ReorderBuffer::Push(SensorMessage message) {
  if (last_released_ && KeyOf(message) <= *last_released_) {
    ++dropped_;
    return;
  }
  newest_ns_ = std::max(newest_ns_, StampOf(message));
  held_.push_back(std::move(message));
  std::push_heap(held_.begin(), held_.end(), Later);
}

std::optional<SensorMessage> ReorderBuffer::Pop(bool flush) {
  if (held_.empty()) return std::nullopt;
  if (!flush && StampOf(held_.front()) > newest_ns_ - window_ns_) return std::nullopt;
  std::pop_heap(held_.begin(), held_.end(), Later);
  SensorMessage m = std::move(held_.back());
  held_.pop_back();
  last_released_ = KeyOf(m);
  return m;
}

}  // namespace murk::estimator
