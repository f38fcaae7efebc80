// Data-parallel training's parts against one process: saga::model::BatchNorm is
// torch::nn::BatchNorm2d bit for bit without a sync; with two ranks (child processes of this test
// on 127.0.0.1, a free port) the averaged gradient of one backward pass and the batch-norm
// running statistics equal one process's over the whole batch within float rounding.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "saga/core/error.hpp"
#include "saga/core/process.hpp"
#include "saga/model/batch_norm.hpp"
#include "saga/model/networks.hpp"
#include "saga/train/distributed.hpp"

namespace {

using namespace saga;

constexpr int kBatch = 8;

model::PlannerNet make_net() {
  model::ModelConfig mc;
  mc.seed = 5;
  torch::manual_seed(5);
  return model::make_network(mc);
}

// The whole batch, the same in every process.
std::pair<torch::Tensor, torch::Tensor> inputs(const model::ModelConfig& mc) {
  torch::manual_seed(11);
  return {torch::rand({kBatch, 1, mc.input_height, mc.input_width}), torch::randn({kBatch, 9})};
}

// Two backward passes of a batch-mean loss over [first, first + count) of the batch; returns
// the gradients of each pass and the buffers after both.
std::vector<torch::Tensor> passes(model::PlannerNet& net, int first, int count, train::Collective* col) {
  const auto [depth, obs] = inputs(net->config());
  std::vector<torch::Tensor> out;
  net->train();
  for (int pass = 0; pass < 2; ++pass) {
    for (auto& p : net->parameters()) p.mutable_grad() = torch::Tensor();
    const auto o = net->forward(depth.narrow(0, first, count), obs.narrow(0, first, count));
    (o.u.pow(2).mean() + o.score.pow(2).mean()).backward();
    if (col) col->finish_gradients();
    for (auto& p : net->parameters()) out.push_back(p.grad().clone());
  }
  for (auto& b : net->buffers()) out.push_back(b.clone());
  return out;
}

int run_rank(int rank, int world, const std::string& master, const std::string& file) {
  torch::set_num_threads(1);
  try {
    train::DistributedConfig dc;
    dc.world_size = world, dc.rank = rank, dc.master = master, dc.timeout_s = 60;
    train::Collective col(dc);
    model::PlannerNet net = make_net();
    col.watch_gradients(net->parameters(), 64 * 1024);  // small buckets: several of them
    model::BatchNormSync sync([&col](torch::Tensor& t) { col.all_reduce_sum(t); });
    const int share = kBatch / world;
    const auto out = passes(net, rank * share, share, &col);
    if (rank == 0) torch::save(out, file);
    col.barrier("saved");
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rank %d: %s\n", rank, e.what());
    return 1;
  }
}

int free_port() {
  const int s = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  getsockname(s, reinterpret_cast<sockaddr*>(&a), &len);
  close(s);
  return ntohs(a.sin_port);
}

// Runs `world` ranks of this executable; returns their exit codes.
std::vector<int> spawn_ranks(int world, const std::string& file) {
  const std::string master = "127.0.0.1:" + std::to_string(free_port());
  std::vector<pid_t> pids;
  for (int r = 0; r < world; ++r) {
    std::vector<std::string> args{"/proc/self/exe", "--rank", std::to_string(r), std::to_string(world), master, file};
    pids.push_back(spawn_process(args));
  }
  std::vector<int> codes;
  for (pid_t p : pids) codes.push_back(wait_process(p));
  return codes;
}

TEST(BatchNorm, IsTorchsBatchNorm2dBitForBitWithoutASync) {
  torch::manual_seed(3);
  model::BatchNorm ours(6);
  torch::nn::BatchNorm2d theirs(6);
  {
    torch::NoGradGuard g;
    ours->weight.copy_(torch::randn({6}));
    ours->bias.copy_(torch::randn({6}));
    theirs->weight.copy_(ours->weight);
    theirs->bias.copy_(ours->bias);
  }
  std::vector<std::string> names_ours, names_theirs;
  for (const auto& p : ours->named_parameters()) names_ours.push_back(p.key());
  for (const auto& b : ours->named_buffers()) names_ours.push_back(b.key());
  for (const auto& p : theirs->named_parameters()) names_theirs.push_back(p.key());
  for (const auto& b : theirs->named_buffers()) names_theirs.push_back(b.key());
  EXPECT_EQ(names_ours, names_theirs);
  for (int step = 0; step < 3; ++step) {
    const auto x = torch::randn({4, 6, 5, 7}) * 3 + 1;
    EXPECT_TRUE(torch::equal(ours(x), theirs(x)));
  }
  EXPECT_TRUE(torch::equal(ours->running_mean, theirs->running_mean));
  EXPECT_TRUE(torch::equal(ours->running_var, theirs->running_var));
  EXPECT_EQ(ours->num_batches_tracked.item<std::int64_t>(), theirs->num_batches_tracked.item<std::int64_t>());
  ours->eval();
  theirs->eval();
  const auto x = torch::randn({2, 6, 3, 3});
  EXPECT_TRUE(torch::equal(ours(x), theirs(x)));
  EXPECT_THROW(ours(torch::randn({2, 5, 3, 3})), Error);
}

// The tolerance: one process sums each channel's statistics and each weight's gradient over 8
// samples in one order, two ranks over 4 and 4 and then across (and the synchronised batch-norm
// takes its statistics in float64 where LibTorch's kernel keeps float32); that rounding, carried
// through the network's 20-odd layers, measured 7.2e-6 of a tensor's largest value,
// so 3e-5 is the bound. Without the synchronised statistics the same test misses it by far.
TEST(DataParallel, TwoRanksGiveOneProcesssGradientsAndStatistics) {
  if (!train::distributed_available()) GTEST_SKIP() << "this LibTorch has no c10d with Gloo";
  const std::string file = (std::filesystem::temp_directory_path() / ("saga_dp_" + std::to_string(getpid()) + ".pt")).string();
  const auto codes = spawn_ranks(2, file);
  ASSERT_EQ(codes, (std::vector<int>{0, 0}));
  std::vector<torch::Tensor> two;
  torch::load(two, file);
  std::filesystem::remove(file);
  model::PlannerNet net = make_net();
  const auto one = passes(net, 0, kBatch, nullptr);
  ASSERT_EQ(one.size(), two.size());
  double worst = 0.0;
  for (size_t i = 0; i < one.size(); ++i) {
    const auto a = one[i].to(torch::kFloat64), b = two[i].to(torch::kFloat64);
    const double scale = a.abs().max().item<double>() + 1e-12;
    const double rel = (a - b).abs().max().item<double>() / scale;
    worst = std::max(worst, rel);
    EXPECT_LE(rel, 3e-5) << "tensor " << i << " of " << one.size() << " (largest value " << scale << ")";
  }
  std::printf("largest difference of 2 ranks from 1 process: %.2e of the tensor's largest value\n", worst);
}

TEST(DataParallel, RefusesBadMembershipByName) {
  train::DistributedConfig c;
  c.world_size = 2, c.rank = 2;
  try {
    train::validate(c);
    FAIL() << "rank 2 of 2 accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--rank must be in 0..1"), std::string::npos) << e.what();
  }
  c.rank = 0;
  for (const char* bad : {"nohost", ":29500", "host:", "host:0", "host:70000", "host:12x"}) {
    c.master = bad;
    EXPECT_THROW(train::validate(c), Error) << bad;
  }
  c.master = "127.0.0.1:29500";
  c.timeout_s = 0;
  EXPECT_THROW(train::validate(c), Error);
  c.timeout_s = std::nan("");
  EXPECT_THROW(train::validate(c), Error);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 6 && std::string(argv[1]) == "--rank")  // a rank spawned by the test above
    return run_rank(std::atoi(argv[2]), std::atoi(argv[3]), argv[4], argv[5]);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
