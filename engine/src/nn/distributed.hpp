#pragma once
// Data-parallel training on PyTorch's own distributed engine: a c10d::TCPStore for the rendezvous
// and a c10d::ProcessGroupGloo for the collectives (Debian's libtorch_cpu exports both). Ranks
// exchange nothing but c10d collectives; this file only decides what to reduce and when.
#include <ATen/ATen.h>
#include <torch/nn/module.h>

#include <memory>
#include <string>
#include <vector>

#include "demea/nn/training.hpp"

namespace c10d {
class ProcessGroup;
class Work;
}  // namespace c10d

namespace demea::nn {

// One rank's connection to the others. With world_size 1 every collective returns its input and
// no socket is opened. Every failure of a peer (connection reset, timeout) becomes a demea::Error
// naming this rank and the master address.
class Communicator {
 public:
  // Rendezvous at options.master_addr:master_port (rank 0 hosts the store). Waits at most
  // options.timeout_s for the other ranks.
  explicit Communicator(const DistributedOptions& options);
  ~Communicator();
  Communicator(const Communicator&) = delete;
  Communicator& operator=(const Communicator&) = delete;

  int rank() const { return options_.rank; }
  int world_size() const { return options_.world_size; }
  bool is_root() const { return options_.rank == 0; }

  // In place: every rank ends with rank 0's values.
  void broadcast(std::vector<at::Tensor>& tensors);
  // In place sums; min and max element-wise.
  void sum(at::Tensor& tensor);
  void min(at::Tensor& tensor);
  void max(at::Tensor& tensor);
  double sum(double value);
  // Starts an in-place sum and returns without waiting; wait_all() waits for every pending one.
  void sum_async(at::Tensor& tensor);
  void wait_all();

  // Turns a c10d/Gloo failure into an Error that says which rank lost whom.
  [[noreturn]] void fail(const std::string& during, const std::exception& e) const;

 private:
  void reduce(at::Tensor& tensor, int op);
  DistributedOptions options_;
  c10::intrusive_ptr<c10d::ProcessGroup> group_;
  std::vector<c10::intrusive_ptr<c10d::Work>> pending_;
};

// Rank 0's parameters and buffers overwrite every other rank's (the first thing a run does, also
// after a resume, so that only rank 0 needs the checkpoint file).
void broadcast_module(Communicator& communicator, torch::nn::Module& module);

// Averages gradients over the ranks while the backward pass runs. Parameters are grouped, in the
// reverse of their registration order (the order in which backward produces them), into buckets
// of about bucket_bytes; a bucket's sum starts as soon as its last gradient has arrived, so
// communication overlaps the rest of the backward pass, as in PyTorch's DistributedDataParallel.
// (Its c10d::Reducer cannot be used here: reducer.hpp includes distributed-autograd headers that
// Debian's libtorch-dev does not ship.)
class GradientAverager {
 public:
  GradientAverager(Communicator& communicator, torch::nn::Module& module, int64_t bucket_bytes = 1 << 20);
  ~GradientAverager();
  GradientAverager(const GradientAverager&) = delete;
  GradientAverager& operator=(const GradientAverager&) = delete;
  // Before backward: this rank's gradients are scaled by `weight` before the sum. With weight =
  // local samples / samples over all ranks, the sum is the gradient of the whole batch's mean
  // loss, also when the last batch splits unevenly.
  void begin(double weight);
  // After backward: waits for every bucket and writes the averaged gradients into .grad.
  void finish();

  int buckets() const { return static_cast<int>(buckets_.size()); }

 private:
  struct Bucket {
    std::vector<size_t> parameters;  // indices into parameters_
    std::vector<int64_t> offsets;    // of each parameter in `flat`
    at::Tensor flat;
    size_t arrived = 0;
    bool started = false;
  };
  void on_gradient(size_t parameter, const at::Tensor& gradient);
  void start(Bucket& bucket);

  Communicator& communicator_;
  std::vector<at::Tensor> parameters_;
  std::vector<Bucket> buckets_;
  std::vector<size_t> bucket_of_;
  std::vector<unsigned> hooks_;
  double weight_ = 1.0;
  bool active_ = false;
};

}  // namespace demea::nn
