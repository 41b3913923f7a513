// The data-parallel wrapper: the environment's torchrun/srun variables against the
// flags, a real two-rank Gloo group on loopback (two threads of this process, each
// with its own store client and process group) and the world-1 no-op.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <torch/torch.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <exception>
#include <functional>
#include <iostream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "fbd/core/error.h"
#include "fbd/train/distributed.h"

namespace fbd::train {
namespace {

// ---------------------------------------------------------------- environment

const char* const kVariables[] = {"WORLD_SIZE",  "RANK",         "MASTER_ADDR",
                                  "MASTER_PORT", "SLURM_NTASKS", "SLURM_PROCID"};

// Each test starts from an environment without the variables and leaves the
// process's own values as they were (ctest may run under srun).
class DistributedEnvironment : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const char* name : kVariables) {
      const char* value = std::getenv(name);
      saved_.push_back(value ? std::optional<std::string>(value) : std::nullopt);
      ::unsetenv(name);
    }
  }
  void TearDown() override {
    for (size_t i = 0; i < saved_.size(); ++i) {
      if (saved_[i])
        ::setenv(kVariables[i], saved_[i]->c_str(), 1);
      else
        ::unsetenv(kVariables[i]);
    }
  }
  static void set(const char* name, const char* value) { ::setenv(name, value, 1); }

 private:
  std::vector<std::optional<std::string>> saved_;
};

void expect_rejected(const DistributedOptions& given, const std::string& subject) {
  try {
    const auto got = distributed_from_environment(given);
    ADD_FAILURE() << "accepted: world " << got.world_size << " rank " << got.rank << " master \""
                  << got.master << "\"; expected an error about " << subject;
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput) << e.what();
    EXPECT_EQ(e.subject(), subject) << e.what();
  }
}

DistributedOptions with(int world, int rank, std::string master = {}) {
  DistributedOptions options;
  options.world_size = world;
  options.rank = rank;
  options.master = std::move(master);
  return options;
}

TEST_F(DistributedEnvironment, NothingSetIsOneProcess) {
  const auto got = distributed_from_environment({});
  EXPECT_EQ(got.world_size, 1);
  EXPECT_EQ(got.rank, 0);
  EXPECT_EQ(got.master, "");
}

TEST_F(DistributedEnvironment, TorchrunVariablesFillTheDefaults) {
  set("WORLD_SIZE", "4");
  set("RANK", "2");
  set("MASTER_ADDR", "10.0.0.1");
  set("MASTER_PORT", "29500");
  const auto got = distributed_from_environment({});
  EXPECT_EQ(got.world_size, 4);
  EXPECT_EQ(got.rank, 2);
  EXPECT_EQ(got.master, "10.0.0.1:29500");
}

TEST_F(DistributedEnvironment, FlagsWin) {
  set("WORLD_SIZE", "4");
  set("RANK", "2");
  set("MASTER_ADDR", "10.0.0.1");
  set("MASTER_PORT", "29500");
  const auto got = distributed_from_environment(with(8, 3, "node7:1234"));
  EXPECT_EQ(got.world_size, 8);
  EXPECT_EQ(got.rank, 3);
  EXPECT_EQ(got.master, "node7:1234");
  // One flag given, the rest from the environment.
  const auto mixed = distributed_from_environment(with(1, 3));
  EXPECT_EQ(mixed.world_size, 4);
  EXPECT_EQ(mixed.rank, 3);
  EXPECT_EQ(mixed.master, "10.0.0.1:29500");
}

TEST_F(DistributedEnvironment, SlurmIsTheFallback) {
  set("SLURM_NTASKS", "3");
  set("SLURM_PROCID", "1");
  set("MASTER_ADDR", "node1");
  set("MASTER_PORT", "29500");
  auto got = distributed_from_environment({});
  EXPECT_EQ(got.world_size, 3);
  EXPECT_EQ(got.rank, 1);
  set("WORLD_SIZE", "2");
  set("RANK", "0");
  got = distributed_from_environment({});
  EXPECT_EQ(got.world_size, 2);
  EXPECT_EQ(got.rank, 0);
}

TEST_F(DistributedEnvironment, Ipv6MasterGetsBrackets) {
  set("WORLD_SIZE", "2");
  set("MASTER_ADDR", "::1");
  set("MASTER_PORT", "29500");
  EXPECT_EQ(distributed_from_environment({}).master, "[::1]:29500");
  EXPECT_EQ(distributed_from_environment(with(2, 1, "[fe80::1]:80")).master, "[fe80::1]:80");
}

TEST_F(DistributedEnvironment, BadWorldSizes) {
  expect_rejected(with(0, 0), "--world-size");
  expect_rejected(with(-2, 0), "--world-size");
  set("WORLD_SIZE", "0");
  expect_rejected({}, "--world-size");
  set("WORLD_SIZE", "four");
  expect_rejected({}, "--world-size");
  set("WORLD_SIZE", "4x");
  expect_rejected({}, "--world-size");
  ::unsetenv("WORLD_SIZE");
  set("SLURM_NTASKS", "");  // empty counts as unset
  EXPECT_EQ(distributed_from_environment({}).world_size, 1);
}

TEST_F(DistributedEnvironment, BadRanks) {
  expect_rejected(with(2, 2, "h:1"), "--rank");
  expect_rejected(with(2, -1, "h:1"), "--rank");
  expect_rejected(with(1, 1), "--rank");
  set("WORLD_SIZE", "4");
  set("MASTER_ADDR", "h");
  set("MASTER_PORT", "1");
  set("RANK", "4");
  expect_rejected({}, "--rank");
  set("RANK", "1.5");
  expect_rejected({}, "--rank");
}

TEST_F(DistributedEnvironment, BadOrMissingMasters) {
  expect_rejected(with(2, 0), "--master");
  for (const char* bad : {"node1", "node1:", ":29500", "node1:0", "node1:65536", "node1:29500x",
                          "::1:29500", "no de:1"})
    expect_rejected(with(2, 0, bad), "--master");
  set("WORLD_SIZE", "2");
  set("MASTER_ADDR", "node1");
  expect_rejected({}, "--master");  // no MASTER_PORT
  ::unsetenv("MASTER_ADDR");
  set("MASTER_PORT", "29500");
  expect_rejected({}, "--master");  // no MASTER_ADDR
  set("MASTER_ADDR", "node1");
  set("MASTER_PORT", "port");
  expect_rejected({}, "--master");
  // One process needs no master, so a stray or broken one is not an error.
  ::unsetenv("WORLD_SIZE");
  EXPECT_EQ(distributed_from_environment(with(1, 0, "garbage")).world_size, 1);
}

// ---------------------------------------------------------------- world 1

// A Linear (parameters), a BatchNorm (float and int64 buffers) and a frozen weight.
struct TinyNetImpl : torch::nn::Module {
  TinyNetImpl() {
    linear = register_module("linear", torch::nn::Linear(3, 2));
    norm = register_module("norm", torch::nn::BatchNorm1d(2));
    frozen = register_parameter("frozen", torch::zeros({2}), /*requires_grad=*/false);
    unused = register_parameter("unused", torch::zeros({4}));
  }
  torch::nn::Linear linear{nullptr};
  torch::nn::BatchNorm1d norm{nullptr};
  torch::Tensor frozen;
  torch::Tensor unused;  // requires grad but no rank gives it one
};
TORCH_MODULE(TinyNet);

// Values that differ between ranks in every parameter and buffer.
void fill_for_rank(TinyNetImpl& net, int rank) {
  torch::NoGradGuard no_grad;
  double v = 1 + 100 * rank;
  for (auto& p : net.parameters()) p.copy_(torch::arange(p.numel()).view(p.sizes()) + v++);
  for (auto& b : net.buffers()) b.fill_(static_cast<int64_t>(v++));
}

std::vector<torch::Tensor> snapshot(torch::nn::Module& net) {
  std::vector<torch::Tensor> all;
  for (auto& p : net.parameters()) all.push_back(p.detach().clone());
  for (auto& b : net.buffers()) all.push_back(b.clone());
  return all;
}

void expect_same(const std::vector<torch::Tensor>& a, const std::vector<torch::Tensor>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].scalar_type(), b[i].scalar_type()) << "tensor " << i;
    EXPECT_TRUE(torch::equal(a[i], b[i])) << "tensor " << i << ": " << a[i] << " vs " << b[i];
  }
}

TEST(DistributedWorldOne, EveryCallIsANoOp) {
  Distributed dist({});
  EXPECT_EQ(dist.rank(), 0);
  EXPECT_EQ(dist.world_size(), 1);
  EXPECT_TRUE(dist.is_main());
  TinyNet net;
  fill_for_rank(*net, 0);
  net->linear->weight.mutable_grad() = torch::full({2, 3}, 7.0);
  const auto before = snapshot(*net);
  dist.broadcast_parameters(*net);
  dist.average_gradients(*net);
  dist.barrier();
  expect_same(snapshot(*net), before);
  EXPECT_TRUE(torch::equal(net->linear->weight.grad(), torch::full({2, 3}, 7.0)));
  EXPECT_FALSE(net->linear->bias.grad().defined());
  EXPECT_EQ(dist.sum({1.5, -2}), (std::vector<double>{1.5, -2}));
}

TEST(DistributedWorldOne, BadOptionsAreInputErrors) {
  try {
    Distributed dist(with(2, 0));
    ADD_FAILURE() << "a world of 2 without a master was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    EXPECT_EQ(e.subject(), "--master");
  }
}

// ---------------------------------------------------------------- two ranks

// A port nobody listens on right now: the kernel's pick for port 0.
int free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  address.sin_port = 0;
  socklen_t length = sizeof(address);
  if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) != 0)
    throw std::runtime_error("free_port: no socket");
  ::close(fd);
  return ntohs(address.sin_port);
}

// Runs body(rank) for both ranks at once, each on its own thread; rethrows the first
// failure here, where GoogleTest can report it.
void run_two_ranks(const std::function<void(int)>& body) {
  std::exception_ptr failure[2];
  std::vector<std::thread> threads;
  for (int rank = 0; rank < 2; ++rank)
    threads.emplace_back([&, rank] {
      try {
        body(rank);
      } catch (...) {
        failure[rank] = std::current_exception();
      }
    });
  for (auto& t : threads) t.join();
  for (auto& f : failure)
    if (f) std::rethrow_exception(f);
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

TEST(DistributedTwoRanks, LoopbackCollectives) {
  const std::string master = "127.0.0.1:" + std::to_string(free_port());
  struct Result {
    std::vector<torch::Tensor> broadcast;
    torch::Tensor weight_grad, bias_grad, frozen_grad, unused_grad, norm_grad;
    std::vector<double> sums;
  } result[2];
  std::vector<torch::Tensor> rank0_before;

  const auto t0 = std::chrono::steady_clock::now();
  try {
    run_two_ranks([&](int rank) {
      DistributedOptions options = with(2, rank, master);
      options.timeout_s = 20;
      Distributed dist(options);
      if (dist.rank() != rank || dist.world_size() != 2 || dist.is_main() != (rank == 0))
        throw std::runtime_error("rank " + std::to_string(rank) + ": wrong rank or world");

      TinyNet net;
      fill_for_rank(*net, rank);
      if (rank == 0) rank0_before = snapshot(*net);
      dist.broadcast_parameters(*net);
      result[rank].broadcast = snapshot(*net);

      // Per-rank gradients: rank r gives (r + 1) * base to the weight, the bias only on
      // rank 1 (a branch one rank's batch did not reach), the norm weight from a real
      // backward on rank-dependent inputs.
      const torch::Tensor base = torch::arange(6, torch::kFloat32).view({2, 3});
      net->linear->weight.mutable_grad() = base * (rank + 1);
      if (rank == 1) net->linear->bias.mutable_grad() = torch::tensor({4.0f, -6.0f});
      net->norm->train();
      const torch::Tensor x = torch::ones({4, 2}) * (rank + 1) + torch::arange(8).view({4, 2});
      (net->norm->forward(x) * torch::tensor({1.0f, 2.0f}) * (rank + 1)).sum().backward();
      dist.average_gradients(*net);
      result[rank].weight_grad = net->linear->weight.grad().clone();
      result[rank].bias_grad =
          net->linear->bias.grad().defined() ? net->linear->bias.grad().clone() : torch::Tensor();
      result[rank].frozen_grad = net->frozen.grad();
      result[rank].unused_grad = net->unused.grad();
      result[rank].norm_grad = net->norm->bias.grad().clone();

      result[rank].sums =
          dist.sum(rank == 0 ? std::vector<double>{1, 2.5, -3} : std::vector<double>{10, 0.5, 3});
      dist.barrier();
    });
  } catch (const Error& e) {
    FAIL() << e.what();
  }
  const double elapsed_s = seconds_since(t0);

  // broadcast_parameters: rank 1 now holds rank 0's values, rank 0 kept its own,
  // the int64 BatchNorm counter included.
  expect_same(result[0].broadcast, rank0_before);
  expect_same(result[1].broadcast, rank0_before);

  // average_gradients: the mean of (1 * base, 2 * base) on both ranks.
  const torch::Tensor base = torch::arange(6, torch::kFloat32).view({2, 3});
  for (int rank = 0; rank < 2; ++rank) {
    SCOPED_TRACE("rank " + std::to_string(rank));
    EXPECT_TRUE(torch::allclose(result[rank].weight_grad, base * 1.5)) << result[rank].weight_grad;
    ASSERT_TRUE(result[rank].bias_grad.defined());
    EXPECT_TRUE(torch::allclose(result[rank].bias_grad, torch::tensor({2.0f, -3.0f})))
        << result[rank].bias_grad;
    EXPECT_FALSE(result[rank].frozen_grad.defined());
    EXPECT_FALSE(result[rank].unused_grad.defined());
    // d(sum(BN(x) * c * (r+1)))/d(bias) = batch * c * (r + 1); batch 4: mean of 1x and 2x.
    EXPECT_TRUE(torch::allclose(result[rank].norm_grad, torch::tensor({6.0f, 12.0f})))
        << result[rank].norm_grad;
    EXPECT_EQ(result[rank].sums, (std::vector<double>{11, 3, 0}));
  }
  EXPECT_LT(elapsed_s, 10) << "a two-rank loopback group should form in well under a second";
}

// Another model on one rank must fail on both, not hang or scramble the weights.
TEST(DistributedTwoRanks, DifferentModelsAreRefused) {
  const std::string master = "127.0.0.1:" + std::to_string(free_port());
  std::string errors[2];
  run_two_ranks([&](int rank) {
    DistributedOptions options = with(2, rank, master);
    options.timeout_s = 20;
    Distributed dist(options);
    TinyNet tiny;
    torch::nn::Linear other(3, 5);
    try {
      if (rank == 0)
        dist.broadcast_parameters(*tiny);
      else
        dist.broadcast_parameters(*other);
    } catch (const Error& e) {
      errors[rank] = e.what();
    }
  });
  for (const auto& error : errors)
    EXPECT_NE(error.find("models differ"), std::string::npos) << error;
}

// A rank that leaves makes the other's next collective an fbd::Error, not a hang.
TEST(DistributedTwoRanks, LostPeerIsAnError) {
  const std::string master = "127.0.0.1:" + std::to_string(free_port());
  std::string error;
  const auto t0 = std::chrono::steady_clock::now();
  run_two_ranks([&](int rank) {
    DistributedOptions options = with(2, rank, master);
    options.timeout_s = 5;
    Distributed dist(options);
    // Both ranks finish joining first: a rank that left while the other was
    // still connecting its pairs made the join fail instead (seen under load).
    dist.barrier();
    if (rank == 1) return;  // leaves: its group and sockets close
    try {
      dist.sum({1});
      dist.barrier();
    } catch (const Error& e) {
      error = e.what();
    }
  });
  EXPECT_NE(error.find("distributed"), std::string::npos) << error;
  std::cout << "the error: " << error << "\n";
  EXPECT_LT(seconds_since(t0), 8);
}

TEST(DistributedTwoRanks, NoRankZeroTimesOutWithAClearError) {
  DistributedOptions options = with(2, 1, "127.0.0.1:" + std::to_string(free_port()));
  // c10d retries a refused connection once a second and gives up when the next try
  // would pass the deadline, so 1 s fails at once and the test stays fast.
  options.timeout_s = 1;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    Distributed dist(options);
    ADD_FAILURE() << "joined a group whose rank 0 does not exist";
  } catch (const Error& e) {
    std::cout << "the error: " << e.what() << "\n";
    EXPECT_EQ(e.kind(), ErrorKind::kInternal);
    EXPECT_EQ(e.subject(), "--master");
    EXPECT_NE(e.reason().find("rank 1 of 2"), std::string::npos) << e.what();
    EXPECT_EQ(e.reason().find("Exception raised from"), std::string::npos)
        << "the c10 backtrace should not reach the user: " << e.what();
  }
  EXPECT_LT(seconds_since(t0), 8) << "the timeout was not honoured";
}

}  // namespace
}  // namespace fbd::train
