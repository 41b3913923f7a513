#pragma once
// Data-parallel training over PyTorch's own c10d Gloo process group (CPU, TCP):
// every rank holds the whole model, rank 0's weights are broadcast once, and
// after each backward the gradients are averaged so every rank takes the same
// step. c10d and Gloo stay inside the .cc: their headers need libgloo-dev and a
// USE_C10D_GLOO define that callers should not have to know about.
#include <memory>
#include <string>
#include <vector>

namespace torch::nn {
class Module;
}

namespace fbd::train {

struct DistributedOptions {
  int world_size = 1;  // 1: no process group at all
  int rank = 0;
  std::string master;  // "host:port" of rank 0's store; empty -> from the environment
  double timeout_s = 300;
};

// Fills what the flags left at their defaults from WORLD_SIZE, RANK, MASTER_ADDR, MASTER_PORT
// (torchrun/srun style; SLURM_PROCID/SLURM_NTASKS as a fallback). Flags win; a flag
// given at its default value (--world-size 1, --rank 0) cannot be told apart from an
// absent one, so the environment fills it. Throws fbd::Error (kInput, subject
// "--world-size"/"--rank"/"--master") for rank outside [0, world), world < 1, a missing
// or malformed master when world > 1 (malformed environment values included).
DistributedOptions distributed_from_environment(DistributedOptions given);

class Distributed {
 public:
  // Connects when world > 1: rank 0 hosts a TCPStore on the master's port, every rank
  // meets there and Gloo then wires a full TCP mesh. Throws fbd::Error: kInput for
  // options distributed_from_environment would reject, kInternal when the group cannot
  // form within timeout_s.
  explicit Distributed(const DistributedOptions& options);
  ~Distributed();
  Distributed(const Distributed&) = delete;
  Distributed& operator=(const Distributed&) = delete;

  int rank() const;
  int world_size() const;
  bool is_main() const { return rank() == 0; }

  // Every rank must call these in the same order with models of the same layout
  // (collectives are matched by order, not by name).

  // Parameters AND buffers (BatchNorm's running statistics) from rank 0. Checks first
  // that every rank's model has the same layout, since a mismatch would otherwise hang.
  void broadcast_parameters(torch::nn::Module& module);
  // All-reduce, divide by world. Parameters that do not require grad are skipped; one
  // that requires grad but got none on this rank counts as zero, so every rank sends
  // the same layout. It gets the average if any rank had a grad and stays undefined
  // otherwise.
  void average_gradients(torch::nn::Module& module);
  // All-reduce of a few scalars (metric sums); with world 1 the input itself.
  std::vector<double> sum(const std::vector<double>& values);
  void barrier();

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace fbd::train
