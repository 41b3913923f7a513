#include "fbd/train/distributed.h"

#include <c10/util/Exception.h>
#include <netdb.h>
#include <sys/socket.h>
#include <torch/nn/module.h>
#include <unistd.h>
#include <torch/csrc/distributed/c10d/PrefixStore.hpp>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <initializer_list>
#include <map>
#include <optional>
#include <sstream>
#include <utility>

#include "fbd/core/error.h"

namespace fbd::train {
namespace {

constexpr const char* kWorldFlag = "--world-size";
constexpr const char* kRankFlag = "--rank";
constexpr const char* kMasterFlag = "--master";

std::optional<std::string> environment(const char* name) {
  const char* value = std::getenv(name);
  if (!value || !*value) return std::nullopt;
  return std::string(value);
}

// The whole string must be the number: "4x" from a typo must not pass as 4.
std::optional<long> whole_number(const std::string& text) {
  long value = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end) return std::nullopt;
  return value;
}

// The first of the variables that is set, as a number; flag names the error.
std::optional<int> number_from_environment(std::initializer_list<const char*> names,
                                           const char* flag) {
  for (const char* name : names) {
    const auto text = environment(name);
    if (!text) continue;
    const auto value = whole_number(*text);
    if (!value || *value < INT32_MIN || *value > INT32_MAX)
      throw_input_error(flag, std::string(name) + "=\"" + *text + "\" is not a whole number");
    return static_cast<int>(*value);
  }
  return std::nullopt;
}

struct Endpoint {
  std::string host;
  uint16_t port = 0;
};

// "host:port", "[v6-address]:port" too; the last colon splits so a bare IPv6 address
// without brackets is refused rather than misread.
Endpoint parse_master(const std::string& master) {
  const auto bad = [&](const std::string& why) -> Endpoint {
    throw_input_error(kMasterFlag, "\"" + master + "\" " + why + " (expected host:port)");
  };
  const auto colon = master.rfind(':');
  if (colon == std::string::npos) return bad("has no port");
  std::string host = master.substr(0, colon);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']')
    host = host.substr(1, host.size() - 2);
  else if (host.find(':') != std::string::npos)
    return bad("is an IPv6 address without [brackets]");
  if (host.empty()) return bad("has no host");
  if (std::any_of(host.begin(), host.end(), [](char c) { return std::isspace(uint8_t(c)); }))
    return bad("has a space in the host");
  const auto port = whole_number(master.substr(colon + 1));
  if (!port || *port < 1 || *port > 65535) return bad("has no port in [1, 65535]");
  return {host, static_cast<uint16_t>(*port)};
}

// What the constructor needs beyond distributed_from_environment's checks.
void check(const DistributedOptions& options) {
  if (options.world_size < 1)
    throw_input_error(kWorldFlag, std::to_string(options.world_size) + " is below 1");
  if (options.rank < 0 || options.rank >= options.world_size)
    throw_input_error(kRankFlag, std::to_string(options.rank) + " is outside [0, " +
                                     std::to_string(options.world_size) + ")");
  if (options.world_size > 1) {
    if (options.master.empty())
      throw_input_error(kMasterFlag,
                        "needed with more than one rank (or MASTER_ADDR and MASTER_PORT)");
    parse_master(options.master);
  }
  if (!(options.timeout_s > 0)) throw_input_error("--timeout", "must be positive");
}

// The message without the C++ backtrace c10::Error appends to what().
std::string message_of(const std::exception& e) {
  if (const auto* c10_error = dynamic_cast<const c10::Error*>(&e))
    return c10_error->what_without_backtrace();
  return e.what();
}

// The local address whose route reaches the master: connecting a UDP socket sends
// nothing but makes the kernel pick the source address. Gloo's default device binds to
// whatever the machine's hostname resolves to instead, which in containers and on
// clusters is often an address the other ranks cannot reach. Empty when unknown.
std::string local_address_towards(const Endpoint& master) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* found = nullptr;
  if (getaddrinfo(master.host.c_str(), std::to_string(master.port).c_str(), &hints, &found) != 0)
    return {};
  std::string address;
  for (const addrinfo* a = found; a && address.empty(); a = a->ai_next) {
    const int fd = ::socket(a->ai_family, a->ai_socktype, a->ai_protocol);
    if (fd < 0) continue;
    sockaddr_storage local{};
    socklen_t length = sizeof(local);
    char text[NI_MAXHOST];
    if (::connect(fd, a->ai_addr, a->ai_addrlen) == 0 &&
        ::getsockname(fd, reinterpret_cast<sockaddr*>(&local), &length) == 0 &&
        getnameinfo(reinterpret_cast<sockaddr*>(&local), length, text, sizeof(text), nullptr, 0,
                    NI_NUMERICHOST) == 0)
      address = text;
    ::close(fd);
  }
  freeaddrinfo(found);
  return address;
}

std::shared_ptr<::gloo::transport::Device> gloo_device(const Endpoint& master) {
  // The variable PyTorch honours, for machines where the route-based choice is wrong.
  if (const auto interface = environment("GLOO_SOCKET_IFNAME"))
    return ::c10d::ProcessGroupGloo::createDeviceForInterface(*interface);
  const std::string address = local_address_towards(master);
  if (address.empty()) return ::c10d::ProcessGroupGloo::createDefaultDevice();
  return ::c10d::ProcessGroupGloo::createDeviceForHostname(address);
}

// Applies `collective` to one flat CPU buffer per dtype holding all of `tensors`, then
// copies the result back unless copy_back is false: one collective per dtype (in
// practice one or two) instead of one per tensor, which is what makes small layers cheap.
template <class Collective>
void flattened(std::vector<torch::Tensor>& tensors, bool copy_back, Collective&& collective) {
  std::map<int, std::vector<size_t>> by_dtype;  // ordered, so every rank goes the same way
  for (size_t i = 0; i < tensors.size(); ++i)
    by_dtype[static_cast<int>(tensors[i].scalar_type())].push_back(i);
  torch::NoGradGuard no_grad;
  for (const auto& [dtype, members] : by_dtype) {
    std::vector<torch::Tensor> parts;
    parts.reserve(members.size());
    for (size_t i : members) parts.push_back(tensors[i].detach().to(torch::kCPU).reshape({-1}));
    torch::Tensor flat = torch::cat(parts);  // always a fresh contiguous buffer
    collective(flat);
    if (!copy_back) continue;
    int64_t offset = 0;
    for (size_t i : members) {
      torch::Tensor& t = tensors[i];
      const int64_t n = t.numel();
      t.copy_(flat.slice(0, offset, offset + n).view(t.sizes()));
      offset += n;
    }
  }
}

// "300 s", "1.5 s": to_string's six decimals read like a precision we do not have.
std::string seconds(double s) {
  std::ostringstream out;
  out << s << " s";
  return out.str();
}

}  // namespace

DistributedOptions distributed_from_environment(DistributedOptions given) {
  if (given.world_size == 1) {
    if (const auto world = number_from_environment({"WORLD_SIZE", "SLURM_NTASKS"}, kWorldFlag))
      given.world_size = *world;
  }
  if (given.rank == 0) {
    if (const auto rank = number_from_environment({"RANK", "SLURM_PROCID"}, kRankFlag))
      given.rank = *rank;
  }
  if (given.master.empty()) {
    const auto address = environment("MASTER_ADDR");
    const auto port = environment("MASTER_PORT");
    if (address && port) {
      // Brackets keep an IPv6 address apart from the port.
      const bool v6 = address->find(':') != std::string::npos && address->front() != '[';
      given.master = (v6 ? "[" + *address + "]" : *address) + ":" + *port;
    } else if (given.world_size > 1 && (address || port)) {
      throw_input_error(kMasterFlag, std::string("MASTER_ADDR and MASTER_PORT must both be set (") +
                                         (address ? "MASTER_PORT" : "MASTER_ADDR") +
                                         " is missing)");
    }
  }
  check(given);
  return given;
}

struct Distributed::State {
  int rank = 0;
  int world_size = 1;
  std::string master;
  double timeout_s = 0;
  c10::intrusive_ptr<::c10d::Store> store;
  c10::intrusive_ptr<::c10d::ProcessGroupGloo> group;  // null with world 1

  // Waits for one collective; Gloo and c10d throw their own types (with a C++
  // backtrace in what()), callers catch fbd::Error.
  void wait(const char* what, const c10::intrusive_ptr<::c10d::Work>& work) {
    try {
      work->wait();
    } catch (const std::exception& e) {
      throw Error(ErrorKind::kInternal, "distributed " + std::string(what),
                  "rank " + std::to_string(rank) + " of " + std::to_string(world_size) +
                      " failed (a rank died, timed out after " + seconds(timeout_s) +
                      ", or called the collectives in another order): " + message_of(e));
    }
  }
  void allreduce(const char* what, torch::Tensor& tensor,
                 ::c10d::ReduceOp op = ::c10d::ReduceOp::SUM) {
    std::vector<torch::Tensor> tensors{tensor};
    ::c10d::AllreduceOptions options;
    options.reduceOp = op;
    wait(what, group->allreduce(tensors, options));
  }
};

Distributed::Distributed(const DistributedOptions& options) : state_(std::make_unique<State>()) {
  check(options);
  State& s = *state_;
  s.rank = options.rank;
  s.world_size = options.world_size;
  s.master = options.master;
  s.timeout_s = options.timeout_s;
  if (s.world_size == 1) return;

  const Endpoint master = parse_master(options.master);
  const auto timeout = std::chrono::milliseconds(static_cast<int64_t>(options.timeout_s * 1000));
  const std::string who = "rank " + std::to_string(s.rank) + " of " + std::to_string(s.world_size);
  const char* phase = "could not reach the store at";
  try {
    ::c10d::TCPStoreOptions store_options;
    store_options.port = master.port;
    store_options.isServer = s.rank == 0;
    store_options.numWorkers = static_cast<size_t>(s.world_size);
    store_options.waitWorkers = true;  // rank 0 returns once every rank has joined
    store_options.timeout = timeout;
    auto tcp = c10::make_intrusive<::c10d::TCPStore>(master.host, store_options);
    // Our own key space, so later users of the same store cannot collide with Gloo's.
    s.store = c10::make_intrusive<::c10d::PrefixStore>("fbd_gloo", tcp);

    phase = "could not form the Gloo group through";
    auto group_options = ::c10d::ProcessGroupGloo::Options::create(timeout);
    group_options->devices.push_back(gloo_device(master));
    s.group =
        c10::make_intrusive<::c10d::ProcessGroupGloo>(s.store, s.rank, s.world_size, group_options);
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(ErrorKind::kInternal, kMasterFlag,
                who + " " + phase + " " + options.master + " within " + seconds(options.timeout_s) +
                    " (is rank 0 running, is the port free " +
                    "on its machine and reachable from here?): " + message_of(e));
  }
}

Distributed::~Distributed() = default;

int Distributed::rank() const {
  return state_->rank;
}
int Distributed::world_size() const {
  return state_->world_size;
}

void Distributed::broadcast_parameters(torch::nn::Module& module) {
  if (!state_->group) return;
  std::vector<torch::Tensor> tensors = module.parameters();
  for (auto& buffer : module.buffers()) tensors.push_back(buffer);

  // A layout mismatch (another model or config on one rank) would make the broadcast
  // hang or scramble; max of (n, -n) tells every rank at once whether all agree.
  int64_t elements = 0;
  for (const auto& t : tensors) elements += t.numel();
  const auto count = static_cast<int64_t>(tensors.size());
  torch::Tensor layout = torch::tensor({count, -count, elements, -elements}, torch::kInt64);
  state_->allreduce("broadcast_parameters", layout, ::c10d::ReduceOp::MAX);
  const auto agreed = layout.accessor<int64_t, 1>();
  if (agreed[0] != -agreed[1] || agreed[2] != -agreed[3])
    throw Error(ErrorKind::kInternal, "distributed broadcast_parameters",
                "the ranks' models differ (this rank: " + std::to_string(count) + " tensors, " +
                    std::to_string(elements) + " values; largest: " + std::to_string(agreed[0]) +
                    " tensors, " + std::to_string(agreed[2]) + " values)");
  if (tensors.empty()) return;

  const bool receiver = state_->rank != 0;  // rank 0 keeps its own values untouched
  flattened(tensors, receiver, [&](torch::Tensor& flat) {
    std::vector<torch::Tensor> one{flat};
    ::c10d::BroadcastOptions options;
    options.rootRank = 0;
    state_->wait("broadcast_parameters", state_->group->broadcast(one, options));
  });
}

void Distributed::average_gradients(torch::nn::Module& module) {
  if (!state_->group) return;
  std::vector<torch::Tensor> parameters;
  for (auto& p : module.parameters())
    if (p.requires_grad()) parameters.push_back(p);
  if (parameters.empty()) return;

  // Which ranks had a grad, reduced along with the grads (same float buffer, no extra
  // round trip): a parameter nobody touched must stay without grad, since optimizers
  // skip those but would step a zero grad through their momentum.
  std::vector<torch::Tensor> grads;
  std::vector<float> had(parameters.size(), 0.0f);
  for (size_t i = 0; i < parameters.size(); ++i) {
    const torch::Tensor& grad = parameters[i].grad();
    if (grad.defined() && grad.is_sparse())
      throw Error(ErrorKind::kInternal, "distributed average_gradients",
                  "sparse gradients are not supported");
    had[i] = grad.defined() ? 1.0f : 0.0f;
    grads.push_back(grad.defined() ? grad : torch::zeros_like(parameters[i]));
  }
  grads.push_back(torch::tensor(had, torch::kFloat32));

  const double world = state_->world_size;
  flattened(grads, /*copy_back=*/true, [&](torch::Tensor& flat) {
    state_->allreduce("average_gradients", flat);
    flat.div_(world);  // the flags too: only > 0 matters for them
  });

  const auto any = grads.back().accessor<float, 1>();
  for (size_t i = 0; i < parameters.size(); ++i)
    if (!parameters[i].grad().defined() && any[i] > 0) parameters[i].mutable_grad() = grads[i];
}

std::vector<double> Distributed::sum(const std::vector<double>& values) {
  if (!state_->group || values.empty()) return values;
  torch::Tensor total = torch::tensor(values, torch::kFloat64);
  state_->allreduce("sum", total);
  const double* data = total.data_ptr<double>();
  return {data, data + values.size()};
}

void Distributed::barrier() {
  if (!state_->group) return;
  state_->wait("barrier", state_->group->barrier());
}

}  // namespace fbd::train
