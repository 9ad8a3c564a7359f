#include "estimate/distributed/team.h"

#include <algorithm>

namespace mrloc {

Team::Team(std::vector<int> robots) : robots_(std::move(robots)) {
  std::sort(robots_.begin(), robots_.end());
  MRLOC_CHECK(!robots_.empty(), "an empty team");
  for (std::size_t r = 0; r < robots_.size(); ++r) rank_[robots_[r]] = static_cast<int>(r);
}

int Team::Rank(int robot) const {
  const auto it = rank_.find(robot);
  MRLOC_CHECK(it != rank_.end(), "robot " << robot << " is not in the team");
  return it->second;
}

std::vector<double> Team::TreeSum(std::vector<std::vector<double>> partial, bool broadcast) {
  const int n = size();
  MRLOC_CHECK(static_cast<int>(partial.size()) == n, "one partial per robot");
  for (int stride = 1; stride < n; stride *= 2) {
    for (int r = stride; r < n; r += 2 * stride) channel_.Send({robots_[r], robots_[r - stride], partial[r]});
    for (int r = 0; r + stride < n; r += 2 * stride) {
      for (const TeamMessage& m : channel_.Receive(robots_[r])) {
        MRLOC_CHECK(m.values.size() == partial[r].size(), "partial sums of different lengths");
        for (std::size_t j = 0; j < m.values.size(); ++j) partial[r][j] += m.values[j];
        Count(robots_[r], static_cast<long>(m.values.size()));
      }
    }
  }
  if (broadcast && n > 1) BroadcastFromRoot(partial[0]);
  return partial[0];
}

std::vector<double> Team::BroadcastFromRoot(std::vector<double> values) {
  if (size() == 1) return values;
  channel_.Broadcast({Root(), 0, values}, robots_);
  std::vector<double> received;
  for (int robot : robots_) {
    if (robot == Root()) continue;
    std::vector<TeamMessage> in = channel_.Receive(robot);
    MRLOC_CHECK(in.size() == 1, "robot " << robot << " received " << in.size() << " broadcasts");
    received = std::move(in[0].values);
  }
  return received;
}

}  // namespace mrloc
