#include "evaluate/bootstrap.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <limits>

#include "estimate/common/check.h"

namespace mrloc {

namespace {

std::uint64_t Mix(std::uint64_t x) {  // SplitMix64 finaliser
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

}  // namespace

BootstrapStatistics::BootstrapStatistics(int replicates, std::uint64_t seed)
    : replicates_(replicates), seed_(seed) {
  MRLOC_CHECK(replicates >= 0, "replicates " << replicates);
}

int BootstrapStatistics::Weight(std::uint64_t seed, std::uint64_t trial, int replicate) {
  // Inverse-CDF Poisson(1) draw from one uniform.
  const std::uint64_t h = Mix(Mix(Mix(seed) ^ trial) ^ static_cast<std::uint64_t>(replicate));
  const double u = static_cast<double>(h >> 11) * 0x1.0p-53;
  double p = std::exp(-1.0), cdf = p;
  int k = 0;
  while (u > cdf && k < 20) {
    ++k;
    p /= k;
    cdf += p;
  }
  return k;
}

void BootstrapStatistics::AddTrial(std::uint64_t trial, const std::vector<PoseError>& errors) {
  point_.Add(errors);
  for (const PoseError& e : errors) {
    TeamPoint& t = team_point_[e.id.k];
    ++t.n;
    t.sq += e.e_t.squaredNorm();
    t.sr += e.e_rot * e.e_rot;
  }
  if (replicates_ == 0) return;
  // Without a branch on w = 0, so that the loops below vectorize: adding 0·x to a finite sum
  // leaves it bit-identical.
  std::vector<double> w(replicates_);
  for (int b = 0; b < replicates_; ++b) w[b] = Weight(seed_, trial, b);
  auto init = [&](Acc& a) {
    if (a.w.empty()) {
      for (auto* v : {&a.w, &a.sx, &a.sy, &a.sz, &a.sq, &a.sr}) v->assign(replicates_, 0.0);
    }
  };
  for (const PoseError& e : errors) {
    Acc& a = acc_[e.id];
    Acc& t = team_[e.id.k];
    init(a);
    init(t);
    const double sq = e.e_t.squaredNorm(), sr = e.e_rot * e.e_rot;
    const double ex = e.e_t.x(), ey = e.e_t.y(), ez = e.e_t.z();
    const double* wb = w.data();
    double *aw = a.w.data(), *ax = a.sx.data(), *ay = a.sy.data(), *az = a.sz.data(), *aq = a.sq.data(),
           *ar = a.sr.data(), *tw = t.w.data(), *tq = t.sq.data(), *tr = t.sr.data();
    for (int b = 0; b < replicates_; ++b) {
      aw[b] += wb[b];
      ax[b] += wb[b] * ex;
      ay[b] += wb[b] * ey;
      az[b] += wb[b] * ez;
      aq[b] += wb[b] * sq;
      ar[b] += wb[b] * sr;
      tw[b] += wb[b];
      tq[b] += wb[b] * sq;
      tr[b] += wb[b] * sr;
    }
  }
}

std::vector<BootstrapStatistics::TeamRow> BootstrapStatistics::TeamRows() const {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<TeamRow> rows;
  for (const auto& [k, p] : team_point_) {
    TeamRow r;
    r.k = k;
    r.n = p.n;
    r.rms = std::sqrt(p.sq / static_cast<double>(p.n));
    r.rot_rms = std::sqrt(p.sr / static_cast<double>(p.n));
    r.rms_lo = r.rms_hi = r.rot_rms_lo = r.rot_rms_hi = nan;
    const auto it = team_.find(k);
    if (it != team_.end()) {
      std::vector<double> rms, rot;
      for (int b = 0; b < replicates_; ++b) {
        const double W = it->second.w[b];
        if (W <= 0) continue;
        rms.push_back(std::sqrt(it->second.sq[b] / W));
        rot.push_back(std::sqrt(it->second.sr[b] / W));
      }
      r.rms_lo = Percentile(rms, 0.025), r.rms_hi = Percentile(rms, 0.975);
      r.rot_rms_lo = Percentile(rot, 0.025), r.rot_rms_hi = Percentile(rot, 0.975);
    }
    rows.push_back(r);
  }
  return rows;
}

std::vector<BootstrapStatistics::Row> BootstrapStatistics::Rows() const {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<Row> rows;
  for (const ErrorStatistics::Row& p : point_.Rows()) {
    Row r;
    r.point = p;
    r.bias_lo = r.bias_hi = r.std_lo = r.std_hi = r.rms_lo = r.rms_hi = r.rot_rms_lo = r.rot_rms_hi = nan;
    auto it = acc_.find(p.id);
    if (it != acc_.end()) {
      const Acc& a = it->second;
      std::vector<double> bias, std, rms, rot;
      for (int b = 0; b < replicates_; ++b) {
        const double W = a.w[b];
        if (W <= 0) continue;
        const Vec3 mean(a.sx[b] / W, a.sy[b] / W, a.sz[b] / W);
        bias.push_back(mean.norm());
        rms.push_back(std::sqrt(a.sq[b] / W));
        rot.push_back(std::sqrt(a.sr[b] / W));
        if (W > 1) std.push_back(std::sqrt(std::max(0.0, (a.sq[b] - W * mean.squaredNorm()) / (W - 1))));
      }
      r.bias_lo = Percentile(bias, 0.025), r.bias_hi = Percentile(bias, 0.975);
      r.std_lo = Percentile(std, 0.025), r.std_hi = Percentile(std, 0.975);
      r.rms_lo = Percentile(rms, 0.025), r.rms_hi = Percentile(rms, 0.975);
      r.rot_rms_lo = Percentile(rot, 0.025), r.rot_rms_hi = Percentile(rot, 0.975);
    }
    rows.push_back(r);
  }
  return rows;
}

double Percentile(std::vector<double>& v, double p) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const double pos = p * static_cast<double>(v.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}


std::vector<MeanInterval> BootstrapMeans(const std::vector<std::vector<double>>& columns, int replicates,
                                         std::uint64_t seed) {
  MRLOC_CHECK(replicates >= 0, "replicates " << replicates);
  std::vector<MeanInterval> out(columns.size());
  if (columns.empty()) return out;
  const std::size_t n = columns[0].size();
  for (const auto& c : columns) MRLOC_CHECK(c.size() == n, "columns of " << c.size() << " and " << n << " samples");
  auto mean_of = [&](const std::vector<double>& c, const std::vector<std::size_t>& idx) {
    double sum = 0;
    for (std::size_t i : idx) sum += c[i];
    return sum / static_cast<double>(idx.size());
  };
  std::vector<std::size_t> idx(n);
  for (std::size_t i = 0; i < n; ++i) idx[i] = i;
  for (std::size_t c = 0; c < columns.size(); ++c) out[c].mean = out[c].lo = out[c].hi = mean_of(columns[c], idx);
  if (replicates == 0 || n < 2) return out;
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::size_t> pick(0, n - 1);
  std::vector<std::vector<double>> means(columns.size());
  for (int b = 0; b < replicates; ++b) {
    for (std::size_t& i : idx) i = pick(rng);
    for (std::size_t c = 0; c < columns.size(); ++c) means[c].push_back(mean_of(columns[c], idx));
  }
  for (std::size_t c = 0; c < columns.size(); ++c) {
    out[c].lo = Percentile(means[c], 0.025);
    out[c].hi = Percentile(means[c], 0.975);
  }
  return out;
}

}  // namespace mrloc
