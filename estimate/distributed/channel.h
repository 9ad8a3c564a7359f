// The simulated channel between robot agents: agents of a distributed estimator talk only by
// sending message structs through it, and it counts, per sending robot, the messages and the
// numbers (doubles) they carry, so that communication claims can be measured (Knuth & Barooah
// Sec. 4.1). Delivery is reliable and synchronous within a step.
#pragma once

#include <map>
#include <utility>
#include <vector>

#include "estimate/common/check.h"
#include "estimate/estimator.h"

namespace mrloc {

// Message must have `int from, to;` and a free function `long NumbersIn(const Message&)`.
template <typename Message>
class SimulatedChannel {
 public:
  void Send(Message m) {
    MRLOC_CHECK(m.from != m.to, "robot " << m.from << " sending to itself");
    CommStats& c = sent_[m.from];
    ++c.messages;
    c.numbers += NumbersIn(m);
    const int to = m.to;
    inbox_[to].push_back(std::move(m));
  }
  // One transmission heard by every robot in `to` (a radio broadcast): counted once for the
  // sender, as the distributed MAP paper counts a broadcast (Nerurkar et al. 2009, Sec. V-B).
  // Each recipient receives a copy with `to` set to itself.
  void Broadcast(Message m, const std::vector<int>& to) {
    CommStats& c = sent_[m.from];
    ++c.messages;
    c.numbers += NumbersIn(m);
    for (int robot : to) {
      if (robot == m.from) continue;
      Message copy = m;
      copy.to = robot;
      inbox_[robot].push_back(std::move(copy));
    }
  }
  // Messages delivered to `robot` since the last call, in sending order.
  std::vector<Message> Receive(int robot) {
    auto it = inbox_.find(robot);
    if (it == inbox_.end()) return {};
    std::vector<Message> out = std::move(it->second);
    inbox_.erase(it);
    return out;
  }
  // Per-sender totals since the last call; resets them.
  std::map<int, CommStats> TakeStats() { return std::exchange(sent_, {}); }
  bool Empty() const { return inbox_.empty(); }

 private:
  std::map<int, std::vector<Message>> inbox_;
  std::map<int, CommStats> sent_;
};

// Numbers needed to send one measurement: pose 6 (3 + 3), orientation 3, position 3, bearing 2
// (a unit vector), distance 1 — the accounting of Knuth & Barooah Sec. 4.1.
inline long NumbersIn(const Measurement& z) {
  switch (TypeOf(z)) {
    case MeasurementType::kPose: return 6;
    case MeasurementType::kOrientation: return 3;
    case MeasurementType::kPosition: return 3;
    case MeasurementType::kBearing: return 2;
    case MeasurementType::kDistance: return 1;
  }
  return 0;
}

}  // namespace mrloc
