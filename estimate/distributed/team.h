// A team of robot agents that compute together over the simulated channel (channel.h), with the
// per-robot operation counts that the distributed MAP paper's complexity tables are about
// (Nerurkar, Roumeliotis & Martinelli 2009, Sec. V, Tables I–II). Used by the distributed
// conjugate gradient (dcg.h), the distributed Gauss–Jordan elimination (gauss_jordan.h) and
// dmap (estimators/dmap.h).
//
// Operations are floating-point multiplications, additions, subtractions and divisions of the
// linear algebra, counted where a robot performs them; a multiply-add counts 2.
#pragma once

#include <map>
#include <utility>
#include <vector>

#include "estimate/distributed/channel.h"

namespace mrloc {

// A message between team members: a vector of numbers (partial sums, scalars, rows, blocks).
struct TeamMessage {
  int from = 0;
  int to = 0;
  std::vector<double> values;
};
inline long NumbersIn(const TeamMessage& m) { return static_cast<long>(m.values.size()); }

class Team {
 public:
  // `robots`: the members' ids; a robot's rank is its position in ascending id order.
  explicit Team(std::vector<int> robots);

  const std::vector<int>& robots() const { return robots_; }
  int size() const { return static_cast<int>(robots_.size()); }
  int Rank(int robot) const;
  int Root() const { return robots_.front(); }  // rank 0: where reductions end
  SimulatedChannel<TeamMessage>& channel() { return channel_; }

  // Counts `operations` performed by `robot`.
  void Count(int robot, long operations) { operations_[robot] += operations; }
  // Per-robot operations and channel totals since the last call; resets them.
  std::map<int, long> TakeOperations() { return std::exchange(operations_, {}); }
  std::map<int, CommStats> TakeSent() { return channel_.TakeStats(); }

  // Σ over the robots of partial[rank] (each of the same length), by a binary tree over the
  // ranks (Bertsekas & Tsitsiklis 1989, Sec. 1.2.3): in round s = 1, 2, 4, ... the robot of rank
  // r with r mod 2s = s sends its running sum to rank r − s, which adds it. ⌈log₂ N⌉ rounds; one
  // message per robot but the root. With `broadcast`, the root then broadcasts the total (one
  // message). Returns the total (held by the root, and by everyone if broadcast).
  std::vector<double> TreeSum(std::vector<std::vector<double>> partial, bool broadcast);
  // The root sends `values` to every other robot in one broadcast; returns what they received.
  std::vector<double> BroadcastFromRoot(std::vector<double> values);

 private:
  std::vector<int> robots_;
  std::map<int, int> rank_;
  SimulatedChannel<TeamMessage> channel_;
  std::map<int, long> operations_;
};

}  // namespace mrloc
