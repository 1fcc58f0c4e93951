#include "nn/distributed.hpp"

#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include <chrono>
#include <cstdlib>

#include "demea/core/error.hpp"

namespace demea::nn {

namespace {

bool is_loopback(const std::string& address) {
  return address == "localhost" || address.rfind("127.", 0) == 0 || address == "::1";
}

// The network device Gloo binds to: loopback for a loopback master; the interface that
// GLOO_SOCKET_IFNAME names (as with PyTorch's own launchers); else the one the host name resolves to.
std::shared_ptr<::gloo::transport::Device> gloo_device(const std::string& master_addr) {
  if (is_loopback(master_addr)) return c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1");
  if (const char* interface = std::getenv("GLOO_SOCKET_IFNAME"); interface && *interface)
    return c10d::ProcessGroupGloo::createDeviceForInterface(interface);
  return c10d::ProcessGroupGloo::createDefaultDevice();
}

}  // namespace

Communicator::Communicator(const DistributedOptions& options) : options_(options) {
  options_.validate();
  if (options_.world_size == 1) return;
  const auto timeout = std::chrono::milliseconds(static_cast<int64_t>(options_.timeout_s) * 1000);
  try {
    c10d::TCPStoreOptions store_options;
    store_options.port = static_cast<std::uint16_t>(options_.master_port);
    store_options.isServer = options_.rank == 0;
    store_options.numWorkers = static_cast<size_t>(options_.world_size);
    store_options.timeout = timeout;
    auto store = c10::make_intrusive<c10d::TCPStore>(options_.master_addr, store_options);
    auto group_options = c10d::ProcessGroupGloo::Options::create(timeout);
    group_options->devices.push_back(gloo_device(options_.master_addr));
    group_ = c10::make_intrusive<c10d::ProcessGroupGloo>(store, options_.rank, options_.world_size, group_options);
  } catch (const std::exception& e) {
    fail("the rendezvous", e);
  }
}

Communicator::~Communicator() = default;

void Communicator::fail(const std::string& during, const std::exception& e) const {
  const auto* torch_error = dynamic_cast<const c10::Error*>(&e);
  const std::string what = torch_error ? torch_error->what_without_backtrace() : e.what();
  throw Error("distributed training, rank " + std::to_string(options_.rank) + " of " +
              std::to_string(options_.world_size) + " (master " + options_.master_addr + ":" +
              std::to_string(options_.master_port) + "): " + during +
              " failed; another rank stopped, was never started or cannot be reached: " + what);
}

void Communicator::broadcast(std::vector<at::Tensor>& tensors) {
  if (!group_) return;
  try {
    for (auto& t : tensors) {
      // Gloo has no bool type: such buffers travel as bytes.
      const bool as_bytes = t.scalar_type() == at::kBool;
      std::vector<at::Tensor> one{as_bytes ? t.to(at::kByte) : t};
      group_->broadcast(one)->wait();
      if (as_bytes) t.copy_(one[0]);
    }
  } catch (const std::exception& e) {
    fail("a broadcast from rank 0", e);
  }
}

void Communicator::reduce(at::Tensor& tensor, int op) {
  if (!group_) return;
  try {
    std::vector<at::Tensor> one{tensor};
    c10d::AllreduceOptions options;
    options.reduceOp = c10d::ReduceOp(static_cast<c10d::ReduceOp::RedOpType>(op));
    group_->allreduce(one, options)->wait();
  } catch (const std::exception& e) {
    fail("an allreduce", e);
  }
}

void Communicator::sum(at::Tensor& tensor) { reduce(tensor, c10d::ReduceOp::SUM); }
void Communicator::min(at::Tensor& tensor) { reduce(tensor, c10d::ReduceOp::MIN); }
void Communicator::max(at::Tensor& tensor) { reduce(tensor, c10d::ReduceOp::MAX); }

double Communicator::sum(double value) {
  auto t = at::full({1}, value, at::kDouble);
  sum(t);
  return t.item<double>();
}

void Communicator::sum_async(at::Tensor& tensor) {
  if (!group_) return;
  try {
    std::vector<at::Tensor> one{tensor};
    pending_.push_back(group_->allreduce(one));
  } catch (const std::exception& e) {
    pending_.clear();
    fail("an allreduce of gradients", e);
  }
}

void Communicator::wait_all() {
  auto pending = std::move(pending_);
  pending_.clear();
  try {
    for (auto& work : pending) work->wait();
  } catch (const std::exception& e) {
    fail("an allreduce of gradients", e);
  }
}

void broadcast_module(Communicator& communicator, torch::nn::Module& module) {
  if (communicator.world_size() == 1) return;
  at::NoGradGuard no_grad;
  std::vector<at::Tensor> tensors;
  for (auto& p : module.parameters()) tensors.push_back(p.detach());
  for (auto& b : module.buffers()) tensors.push_back(b);
  communicator.broadcast(tensors);
}

GradientAverager::GradientAverager(Communicator& communicator, torch::nn::Module& module, int64_t bucket_bytes)
    : communicator_(communicator), parameters_(module.parameters()) {
  if (communicator_.world_size() == 1) return;
  bucket_of_.resize(parameters_.size());
  Bucket current;
  int64_t bytes = 0;
  for (size_t k = parameters_.size(); k-- > 0;) {
    const auto& p = parameters_[k];
    current.offsets.push_back(bytes / static_cast<int64_t>(p.element_size()));
    current.parameters.push_back(k);
    bucket_of_[k] = buckets_.size();
    bytes += p.numel() * static_cast<int64_t>(p.element_size());
    if (bytes >= bucket_bytes || k == 0) {
      current.flat = at::zeros({bytes / static_cast<int64_t>(p.element_size())}, p.options());
      buckets_.push_back(std::move(current));
      current = Bucket{};
      bytes = 0;
    }
  }
  for (size_t k = 0; k < parameters_.size(); ++k)
    hooks_.push_back(parameters_[k].register_hook([this, k](const at::Tensor& gradient) {
      if (active_) on_gradient(k, gradient);
    }));
}

GradientAverager::~GradientAverager() {
  for (size_t k = 0; k < hooks_.size(); ++k) parameters_[k].remove_hook(hooks_[k]);
}

void GradientAverager::begin(double weight) {
  if (communicator_.world_size() == 1) return;
  weight_ = weight;
  for (auto& b : buckets_) {
    b.flat.zero_();  // what a parameter without a gradient this step contributes
    b.arrived = 0;
    b.started = false;
  }
  active_ = true;
}

void GradientAverager::on_gradient(size_t parameter, const at::Tensor& gradient) {
  Bucket& bucket = buckets_[bucket_of_[parameter]];
  size_t slot = 0;
  while (bucket.parameters[slot] != parameter) ++slot;
  auto slice = bucket.flat.narrow(0, bucket.offsets[slot], parameters_[parameter].numel());
  slice.copy_(gradient.reshape(-1));
  if (weight_ != 1.0) slice.mul_(weight_);
  ++bucket.arrived;
  // Buckets start in their fixed order on every rank: Gloo pairs collectives by their sequence.
  for (auto& b : buckets_) {
    if (b.started) continue;
    if (b.arrived < b.parameters.size()) break;
    start(b);
  }
}

void GradientAverager::start(Bucket& bucket) {
  bucket.started = true;
  communicator_.sum_async(bucket.flat);
}

void GradientAverager::finish() {
  if (communicator_.world_size() == 1) return;
  active_ = false;
  at::NoGradGuard no_grad;
  // Buckets with a parameter that got no gradient this step still start, so that every rank
  // reduces every bucket.
  for (auto& b : buckets_)
    if (!b.started) start(b);
  communicator_.wait_all();
  for (auto& b : buckets_)
    for (size_t slot = 0; slot < b.parameters.size(); ++slot) {
      auto& p = parameters_[b.parameters[slot]];
      auto averaged = b.flat.narrow(0, b.offsets[slot], p.numel()).view(p.sizes());
      if (p.grad().defined())
        p.mutable_grad().copy_(averaged);
      else
        p.mutable_grad() = averaged.clone();
    }
}

}  // namespace demea::nn
