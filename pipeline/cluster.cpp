#include "pipeline/cluster.h"

#include <cstdlib>
#include <string>

#ifdef MRLOC_HAVE_MPI
#include <mpi.h>
#endif

#include "estimate/common/check.h"

namespace mrloc {
namespace {
Cluster& Mutable() {
  static Cluster c;
  return c;
}

// "a\0b\0" and back: a list as one message.
std::string Join(const std::vector<std::string>& items) {
  std::string s;
  for (const auto& i : items) s += i + '\0';
  return s;
}
std::vector<std::string> Split(const std::string& s) {
  std::vector<std::string> items;
  for (std::size_t a = 0, b; (b = s.find('\0', a)) != std::string::npos; a = b + 1) items.push_back(s.substr(a, b - a));
  return items;
}

}  // namespace

const Cluster& ThisCluster() { return Mutable(); }

std::vector<std::string> Cluster::BroadcastList(const std::vector<std::string>& items) const {
  return Split(Broadcast(Join(items)));
}

std::vector<std::string> Cluster::GatherList(const std::vector<std::string>& items) const {
  std::vector<std::string> all;
  for (const std::string& from : Gather(Join(items)))
    for (std::string& i : Split(from)) all.push_back(std::move(i));
  return all;
}

bool BuiltWithMpi() {
#ifdef MRLOC_HAVE_MPI
  return true;
#else
  return false;
#endif
}

#ifdef MRLOC_HAVE_MPI

void JoinCluster(int* argc, char*** argv) {
  if (!std::getenv("OMPI_COMM_WORLD_SIZE") && !std::getenv("PMI_SIZE") && !std::getenv("PMIX_RANK")) return;
  MPI_Init(argc, argv);
  Cluster& c = Mutable();
  MPI_Comm_rank(MPI_COMM_WORLD, &c.rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &c.size_);
  c.mpi_ = true;
}

void LeaveCluster() {
  if (ThisCluster().mpi_) MPI_Finalize();
}

void Cluster::Barrier() const {
  if (mpi_) MPI_Barrier(MPI_COMM_WORLD);
}

std::string Cluster::Broadcast(const std::string& s) const {
  if (!mpi_) return s;
  long n = static_cast<long>(s.size());
  MPI_Bcast(&n, 1, MPI_LONG, 0, MPI_COMM_WORLD);
  std::string out = root() ? s : std::string(static_cast<std::size_t>(n), '\0');
  MRLOC_CHECK(n < (1L << 31), "a broadcast over 2 GB");
  MPI_Bcast(out.data(), static_cast<int>(n), MPI_CHAR, 0, MPI_COMM_WORLD);
  return out;
}

std::vector<std::string> Cluster::Gather(const std::string& s) const {
  if (!mpi_) return {s};
  MRLOC_CHECK(s.size() < (1UL << 31), "a gather over 2 GB");
  int n = static_cast<int>(s.size());
  std::vector<int> sizes(static_cast<std::size_t>(size_)), offsets(static_cast<std::size_t>(size_));
  MPI_Gather(&n, 1, MPI_INT, sizes.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  long total = 0;
  for (int r = 0; r < size_; ++r) {
    offsets[static_cast<std::size_t>(r)] = static_cast<int>(total);
    total += sizes[static_cast<std::size_t>(r)];
  }
  MRLOC_CHECK(total < (1L << 31), "a gather over 2 GB");
  std::string all(root() ? static_cast<std::size_t>(total) : 0, '\0');
  MPI_Gatherv(s.data(), n, MPI_CHAR, all.data(), sizes.data(), offsets.data(), MPI_CHAR, 0, MPI_COMM_WORLD);
  std::vector<std::string> out;
  if (root())
    for (int r = 0; r < size_; ++r)
      out.push_back(all.substr(static_cast<std::size_t>(offsets[static_cast<std::size_t>(r)]),
                               static_cast<std::size_t>(sizes[static_cast<std::size_t>(r)])));
  return out;
}

long Cluster::Sum(long v) const {
  if (!mpi_) return v;
  long out = 0;
  MPI_Allreduce(&v, &out, 1, MPI_LONG, MPI_SUM, MPI_COMM_WORLD);
  return out;
}

void Cluster::AbortLaunch(int code) const {
  if (mpi_ && size_ > 1) MPI_Abort(MPI_COMM_WORLD, code);
}

#else  // one rank

void JoinCluster(int*, char***) {}
void LeaveCluster() {}
void Cluster::Barrier() const {}
std::string Cluster::Broadcast(const std::string& s) const { return s; }
std::vector<std::string> Cluster::Gather(const std::string& s) const { return {s}; }
long Cluster::Sum(long v) const { return v; }
void Cluster::AbortLaunch(int) const {}

#endif

}  // namespace mrloc
