#include "saga/train/distributed.hpp"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <mutex>
#include <sstream>
#include <thread>

#include "saga/core/error.hpp"

#if SAGA_HAS_C10D
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>
#endif

namespace saga::train {

namespace {

struct HostPort {
  std::string host;
  int port = 0;
};

HostPort parse_master(const std::string& master) {
  const auto colon = master.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == master.size())
    throw error("--master must be HOST:PORT (rank 0's address and a free port), got '", master, "'");
  HostPort hp;
  hp.host = master.substr(0, colon);
  const std::string port = master.substr(colon + 1);
  char* end = nullptr;
  const long p = std::strtol(port.c_str(), &end, 10);
  if (*end != '\0' || p < 1 || p > 65535)
    throw error("--master's port must be a number in 1..65535, got '", port, "'");
  hp.port = static_cast<int>(p);
  return hp;
}

// The first line of an exception from c10d or Gloo (their messages carry a backtrace after it).
std::string first_line(const std::exception& e) {
  std::string s = e.what();
  const auto nl = s.find('\n');
  return nl == std::string::npos ? s : s.substr(0, nl);
}

}  // namespace

void validate(const DistributedConfig& c) {
  if (c.world_size < 1 || c.world_size > 65536) throw error("--world-size must be in 1..65536, got ", c.world_size);
  if (c.rank < 0 || c.rank >= c.world_size)
    throw error("--rank must be in 0..", c.world_size - 1, " for --world-size ", c.world_size, ", got ", c.rank);
  if (!(c.timeout_s > 0.0) || c.timeout_s > 86400.0)
    throw error("--dist-timeout (the seconds a rank waits for the others) must be in (0, 86400], got ", c.timeout_s);
  if (c.enabled()) parse_master(c.master);
}

#if SAGA_HAS_C10D

bool distributed_available() { return true; }

struct Collective::State {
  DistributedConfig config;
  c10::intrusive_ptr<c10d::TCPStore> store;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> group;
  std::chrono::milliseconds timeout{0};
  std::int64_t sequence = 0;  // of store keys: every rank makes the same calls in the same order

  // Gradient buckets.
  struct Bucket {
    std::vector<size_t> params;       // indices into `params`
    std::vector<std::int64_t> offset;  // of each in `flat`
    torch::Tensor flat;
    int pending = 0;
    c10::intrusive_ptr<c10d::Work> work;
  };
  std::vector<torch::Tensor> params;
  std::vector<int> bucket_of;  // per parameter
  std::vector<Bucket> buckets;
  std::mutex mutex;
  std::int64_t bytes = 0;

  std::string where() const {
    return "rank " + std::to_string(config.rank) + " of " + std::to_string(config.world_size);
  }
  [[noreturn]] void fail(const std::string& what, const std::exception& e) const {
    throw error(where(), ": ", what, " failed (a rank that died or never joined ends the run; waited up to ",
                config.timeout_s, " s): ", first_line(e));
  }
  std::string key(const std::string& what) { return "saga/" + std::to_string(sequence++) + "/" + what; }

  // Waits until counter `k` reaches world_size, polling, up to `seconds`.
  void await_count(const std::string& k, const std::string& what, double seconds) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    for (;;) {
      const std::int64_t n = store->add(k, 0);
      if (n >= config.world_size) return;
      if (std::chrono::steady_clock::now() > end)
        throw error(where(), ": ", what, ": ", n, " of ", config.world_size, " ranks arrived within ", seconds,
                    " s (the others died, never started, or were given another --world-size or --master)");
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }

  // Every rank's `text` (rank order), through the store; `what` names the step in errors.
  std::vector<std::string> gather(const std::string& name, const std::string& what, const std::string& text) {
    const std::string base = key(name);
    try {
      store->set(base + "/" + std::to_string(config.rank), std::vector<std::uint8_t>(text.begin(), text.end()));
      store->add(base + "/n", 1);
    } catch (const std::exception& e) {
      fail(what, e);
    }
    await_count(base + "/n", what, config.timeout_s);
    std::vector<std::string> all;
    for (int r = 0; r < config.world_size; ++r) {
      try {
        const auto v = store->get(base + "/" + std::to_string(r));
        all.emplace_back(v.begin(), v.end());
      } catch (const std::exception& e) {
        fail(what, e);
      }
    }
    return all;
  }

  void launch(Bucket& b) {
    std::vector<at::Tensor> t{b.flat};
    try {
      b.work = group->allreduce(t, c10d::AllreduceOptions{});
    } catch (const std::exception& e) {
      fail("the gradients' all-reduce", e);
    }
  }
};

Collective::Collective(const DistributedConfig& config) : s_(std::make_unique<State>()) {
  validate(config);
  s_->config = config;
  s_->timeout = std::chrono::milliseconds(static_cast<std::int64_t>(config.timeout_s * 1000.0));
  const HostPort hp = parse_master(config.master);
  c10d::TCPStoreOptions o;
  o.port = static_cast<std::uint16_t>(hp.port);
  o.isServer = config.rank == 0;
  o.numWorkers = c10::nullopt;
  o.waitWorkers = false;
  o.timeout = s_->timeout;
  try {
    s_->store = c10::make_intrusive<c10d::TCPStore>(hp.host, o);
  } catch (const std::exception& e) {
    throw error(s_->where(), ": ",
                config.rank == 0 ? "could not open the store on " : "could not reach rank 0's store at ", config.master,
                " within ", config.timeout_s, " s: ", first_line(e));
  }
  // Everyone joins before the process group is made, so that a missing rank is named here.
  const std::string joined = "saga/joined";
  try {
    s_->store->add(joined, 1);
  } catch (const std::exception& e) {
    s_->fail("joining", e);
  }
  s_->await_count(joined, "joining the run at " + config.master, config.timeout_s);
  auto options = c10d::ProcessGroupGloo::Options::create(s_->timeout);
  const bool loopback = hp.host == "localhost" || hp.host.rfind("127.", 0) == 0;
  try {
    if (const char* ifname = std::getenv("SAGA_GLOO_IFNAME"))
      options->devices.push_back(c10d::ProcessGroupGloo::createDeviceForInterface(ifname));
    else if (loopback)
      options->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1"));
    else
      options->devices.push_back(c10d::ProcessGroupGloo::createDefaultDevice());
    options->threads = 1;
    s_->group = c10::make_intrusive<c10d::ProcessGroupGloo>(s_->store, config.rank, config.world_size, options);
  } catch (const std::exception& e) {
    s_->fail("making the Gloo process group", e);
  }
}

Collective::~Collective() = default;

int Collective::rank() const { return s_->config.rank; }
int Collective::world_size() const { return s_->config.world_size; }

void Collective::all_reduce_sum(torch::Tensor& t) {
  std::vector<at::Tensor> v{t};
  try {
    s_->group->allreduce(v, c10d::AllreduceOptions{})->wait(s_->timeout);
  } catch (const std::exception& e) {
    s_->fail("an all-reduce", e);
  }
}

void Collective::barrier(const std::string& what) {
  const std::string k = s_->key("barrier/" + what);
  try {
    s_->store->add(k, 1);
  } catch (const std::exception& e) {
    s_->fail(what, e);
  }
  s_->await_count(k, what, s_->config.timeout_s);
}

std::string Collective::broadcast_text(const std::string& what, const std::string& text) {
  const std::string k = s_->key("text/" + what);
  try {
    if (rank() == 0) {
      s_->store->set(k, std::vector<std::uint8_t>(text.begin(), text.end()));
      return text;
    }
    const auto v = s_->store->get(k);
    return std::string(v.begin(), v.end());
  } catch (const std::exception& e) {
    s_->fail("receiving " + what + " from rank 0", e);
  }
}

void Collective::require_same(const std::string& what, const std::string& text) {
  const std::vector<std::string> all = s_->gather("same/" + what, "comparing " + what, text);
  for (int r = 0; r < world_size(); ++r) {
    const std::string& theirs = all[static_cast<size_t>(r)];
    if (theirs == text) continue;
    // The first line that differs, for the message.
    std::istringstream a(text), b(theirs);
    std::string la, lb;
    while (std::getline(a, la) && std::getline(b, lb) && la == lb) {
    }
    throw error(s_->where(), ": rank ", r, " has another ", what, " (every rank must be started with the same "
                "configuration and arguments but --rank): here '", la, "', there '", lb, "'");
  }
}

void Collective::agree(const std::string& what, const std::string& error_here) {
  const std::vector<std::string> all = s_->gather("agree/" + what, what, error_here);
  for (int r = 0; r < world_size(); ++r)
    if (!all[static_cast<size_t>(r)].empty()) throw error("rank ", r, " of ", world_size(), ": ", all[static_cast<size_t>(r)]);
}

void Collective::announce(const std::string& key) {
  try {
    s_->store->set("saga/announce/" + key, std::vector<std::uint8_t>{1});
  } catch (const std::exception& e) {
    s_->fail("announcing " + key, e);
  }
}

void Collective::await(const std::string& key, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    try {
      if (s_->store->check({"saga/announce/" + key})) return;
    } catch (const std::exception& e) {
      s_->fail("waiting for rank 0's " + key, e);
    }
    if (std::chrono::steady_clock::now() > end)
      throw error(s_->where(), ": rank 0 did not finish ", key, " within ", timeout_s, " s");
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

void Collective::watch_gradients(const std::vector<torch::Tensor>& params, std::int64_t bucket_bytes) {
  State& s = *s_;
  s.params = params;
  s.bucket_of.assign(params.size(), -1);
  s.buckets.clear();
  // Reverse order: the backward pass makes the last layers' gradients first.
  State::Bucket b;
  std::int64_t size = 0;
  for (size_t i = params.size(); i-- > 0;) {
    const torch::Tensor& p = params[i];
    if (p.scalar_type() != torch::kFloat32) throw error("watch_gradients takes float32 parameters, got ", p.scalar_type());
    b.params.push_back(i);
    b.offset.push_back(size);
    size += p.numel();
    if (size * 4 >= bucket_bytes || i == 0) {
      b.flat = torch::zeros({size}, torch::kFloat32);
      s.buckets.push_back(std::move(b));
      b = State::Bucket();
      size = 0;
    }
  }
  for (size_t k = 0; k < s.buckets.size(); ++k)
    for (size_t i : s.buckets[k].params) s.bucket_of[i] = static_cast<int>(k);
  for (auto& bucket : s.buckets) bucket.pending = static_cast<int>(bucket.params.size());
  s.bytes = 0;
  for (auto& bucket : s.buckets) s.bytes += bucket.flat.numel() * 4;
  for (size_t i = 0; i < params.size(); ++i) {
    torch::Tensor p = params[i];
    p.register_hook([this, i](const torch::Tensor& g) {
      State& st = *s_;
      State::Bucket& bk = st.buckets[static_cast<size_t>(st.bucket_of[i])];
      const size_t j = static_cast<size_t>(std::find(bk.params.begin(), bk.params.end(), i) - bk.params.begin());
      {
        torch::NoGradGuard no_grad;
        bk.flat.narrow(0, bk.offset[j], g.numel()).copy_(g.reshape({-1}));
      }
      std::lock_guard<std::mutex> lock(st.mutex);
      if (--bk.pending == 0) st.launch(bk);
    });
  }
}

double Collective::finish_gradients() {
  State& s = *s_;
  const auto t0 = std::chrono::steady_clock::now();
  // Buckets whose parameters got no gradient this step: zeros, launched in bucket order (the
  // same on every rank, whose graphs are the same).
  for (auto& b : s.buckets)
    if (b.pending > 0) {
      for (size_t j = 0; j < b.params.size(); ++j)
        if (!s.params[b.params[j]].grad().defined()) b.flat.narrow(0, b.offset[j], s.params[b.params[j]].numel()).zero_();
      b.pending = 0;
      s.launch(b);
    }
  const float inv = 1.0f / static_cast<float>(s.config.world_size);
  torch::NoGradGuard no_grad;
  for (auto& b : s.buckets) {
    try {
      b.work->wait(s.timeout);
    } catch (const std::exception& e) {
      s.fail("the gradients' all-reduce", e);
    }
    b.flat.mul_(inv);
    for (size_t j = 0; j < b.params.size(); ++j) {
      torch::Tensor p = s.params[b.params[j]];
      const auto mean = b.flat.narrow(0, b.offset[j], p.numel()).view_as(p);
      if (p.grad().defined())
        p.mutable_grad().copy_(mean);
      else
        p.mutable_grad() = mean.clone();
    }
    b.work.reset();
    b.pending = static_cast<int>(b.params.size());
  }
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::int64_t Collective::gradient_bytes() const { return s_->bytes; }
int Collective::buckets() const { return static_cast<int>(s_->buckets.size()); }

#else  // no c10d in this LibTorch

bool distributed_available() { return false; }

struct Collective::State {};

Collective::Collective(const DistributedConfig& config) {
  validate(config);
  throw error("this build's LibTorch has no c10d with Gloo: --world-size and --nproc need one that has (Debian's "
              "libtorch-dev and PyTorch's wheels do)");
}
Collective::~Collective() = default;
int Collective::rank() const { return 0; }
int Collective::world_size() const { return 1; }
void Collective::all_reduce_sum(torch::Tensor&) {}
void Collective::barrier(const std::string&) {}
std::string Collective::broadcast_text(const std::string&, const std::string& text) { return text; }
void Collective::require_same(const std::string&, const std::string&) {}
void Collective::agree(const std::string&, const std::string&) {}
void Collective::announce(const std::string&) {}
void Collective::await(const std::string&, double) {}
void Collective::watch_gradients(const std::vector<torch::Tensor>&, std::int64_t) {}
double Collective::finish_gradients() { return 0.0; }
std::int64_t Collective::gradient_bytes() const { return 0; }
int Collective::buckets() const { return 0; }

#endif

}  // namespace saga::train
