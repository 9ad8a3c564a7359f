// The processes of one MPI launch (`mpirun -np N mrloc batch ...`, docs/performance.md,
// "Batches on a cluster"), or this process alone. batch and reproduce share their runs out over
// the ranks by index (run i on rank i mod N); rank 0 alone writes everything that is not one
// run's output, after every rank is done, so the outputs are the bytes of a one-process run.
// Built without MPI (MRLOC_WITH_MPI off, or no MPI found), there is one rank.
#pragma once

#include <string>
#include <vector>

namespace mrloc {

class Cluster {
 public:
  int rank() const { return rank_; }
  int size() const { return size_; }
  bool root() const { return rank_ == 0; }
  // Whether index i is this rank's share.
  bool Mine(long i) const { return i % size_ == rank_; }
  void Barrier() const;
  // Rank 0's s, on every rank.
  std::string Broadcast(const std::string& s) const;
  // Every rank's s, in rank order, on rank 0; empty elsewhere.
  std::vector<std::string> Gather(const std::string& s) const;
  // Rank 0's list, on every rank.
  std::vector<std::string> BroadcastList(const std::vector<std::string>& items) const;
  // Every rank's items, concatenated in rank order, on rank 0; empty elsewhere.
  std::vector<std::string> GatherList(const std::vector<std::string>& items) const;
  // The sum over the ranks, on every rank.
  long Sum(long v) const;
  // Under MPI, ends every rank of the launch with this exit status (MPI_Abort), so that no rank
  // waits for one that failed; nothing with one rank. For main's top level only.
  void AbortLaunch(int code) const;

 private:
  friend void JoinCluster(int* argc, char*** argv);
  friend void LeaveCluster();
  int rank_ = 0;
  int size_ = 1;
  bool mpi_ = false;
};

// This process's cluster: one rank unless JoinCluster joined an MPI launch.
const Cluster& ThisCluster();
// Called by main before anything else: under mpirun or srun (OMPI_COMM_WORLD_SIZE, PMI_SIZE or
// PMIX_RANK set) and built with MPI, MPI_Init; otherwise nothing, so a plain run never touches MPI.
void JoinCluster(int* argc, char*** argv);
// MPI_Finalize, if joined. Called by main before it returns.
void LeaveCluster();
// Whether this binary was built with MPI.
bool BuiltWithMpi();

}  // namespace mrloc
