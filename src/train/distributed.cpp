/// @file
/// @brief c10d + Gloo process group for data-parallel training.
#include "gears/train/distributed.hpp"

#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include <chrono>
#include <cstdlib>

#include "gears/core/error.hpp"

namespace gears {

DistributedOptions DistributedOptions::from_env() {
  DistributedOptions o;
  auto env_int = [](const char* name, int def) {
    const char* v = std::getenv(name);
    if (!v || !*v) return def;
    char* end = nullptr;
    const long x = std::strtol(v, &end, 10);
    GEARS_CHECK(end && *end == '\0', "environment variable ", name, "='", v, "' is not an integer");
    return static_cast<int>(x);
  };
  o.rank = env_int("RANK", o.rank);
  o.world_size = env_int("WORLD_SIZE", o.world_size);
  o.master_port = env_int("MASTER_PORT", o.master_port);
  if (const char* a = std::getenv("MASTER_ADDR"); a && *a) o.master_addr = a;
  return o;
}

struct Distributed::Impl {
  c10::intrusive_ptr<c10d::ProcessGroupGloo> group;
};

Distributed::Distributed(const DistributedOptions& options) : m_options(options) {
  GEARS_CHECK(options.world_size >= 1 && options.rank >= 0 && options.rank < options.world_size,
              "bad distributed setup: rank ", options.rank, " of world size ", options.world_size);
  if (!options.enabled()) return;
  c10d::TCPStoreOptions store_options;
  store_options.port = static_cast<std::uint16_t>(options.master_port);
  store_options.isServer = options.rank == 0;
  store_options.numWorkers = options.world_size;
  store_options.timeout = std::chrono::minutes(5);
  auto store = c10::make_intrusive<c10d::TCPStore>(options.master_addr, store_options);
  auto gloo = c10d::ProcessGroupGloo::Options::create();
  gloo->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname(options.master_addr));
  m_impl = std::make_unique<Impl>();
  m_impl->group =
      c10::make_intrusive<c10d::ProcessGroupGloo>(store, options.rank, options.world_size, gloo);
}

Distributed::~Distributed() = default;

void Distributed::average_gradients(const std::vector<torch::Tensor>& parameters) {
  if (!m_impl) return;
  std::vector<torch::Tensor> grads;
  for (const torch::Tensor& p : parameters)
    grads.push_back(p.grad().defined() ? p.grad().reshape(-1)
                                       : torch::zeros({p.numel()}, p.options()));
  std::vector<torch::Tensor> flat{torch::cat(grads).cpu()};
  m_impl->group->allreduce(flat)->wait();
  flat[0].div_(m_options.world_size);
  int64_t offset = 0;
  for (const torch::Tensor& p : parameters) {
    const int64_t n = p.numel();
    if (p.grad().defined()) p.mutable_grad().copy_(flat[0].narrow(0, offset, n).view_as(p));
    offset += n;
  }
}

double Distributed::sum(double value) {
  if (!m_impl) return value;
  std::vector<torch::Tensor> t{torch::full({1}, value, torch::kDouble)};
  m_impl->group->allreduce(t)->wait();
  return t[0].item<double>();
}

void Distributed::broadcast_parameters(const std::vector<torch::Tensor>& parameters) {
  if (!m_impl) return;
  torch::NoGradGuard no_grad;
  for (const torch::Tensor& p : parameters) {
    std::vector<torch::Tensor> t{p.detach().cpu().contiguous()};
    m_impl->group->broadcast(t)->wait();
    p.copy_(t[0]);
  }
}

void Distributed::barrier() {
  if (m_impl) m_impl->group->barrier()->wait();
}

}  // namespace gears
