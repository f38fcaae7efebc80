#include "saga/train/map_bank.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "saga/core/error.hpp"
#include "saga/train/cost.hpp"

namespace saga::train {

BankConfig read_bank_config(const Config& config) {
  BankConfig c;
  SectionReader(config.section("bank"), config.source() + ": bank")
      .field("dir", c.dir)
      .field("train_maps", c.train_maps, 1, 1000000)
      .field("samples_per_map", c.samples_per_map, 1, 10000000)
      .field("val_maps", c.val_maps, 1, 100000)
      .field("maps_per_epoch", c.maps_per_epoch, 1, 1000000)
      .field("maps_resident", c.maps_resident, 1, 256)
      .field("samples_per_epoch", c.samples_per_epoch, std::int64_t{1}, std::int64_t{1} << 40)
      .field("val_samples_per_map", c.val_samples_per_map, 1, 1000000)
      .field("val_seed", c.val_seed)
      .field("pillar_density_min", c.pillar_density_min, 0.0, 10.0)
      .field("pillar_density_max", c.pillar_density_max, 0.0, 10.0)
      .field("forest_density_min", c.forest_density_min, 0.0, 10.0)
      .field("forest_density_max", c.forest_density_max, 0.0, 10.0)
      .field("forest_fraction", c.forest_fraction, 0.0, 1.0)
      .finish();
  if (c.pillar_density_min > c.pillar_density_max || c.forest_density_min > c.forest_density_max)
    throw error(config.source(), ": bank density ranges must have min <= max");
  if (c.dir.empty()) throw error(config.source(), ": bank.dir must name a folder");
  if (c.maps_per_epoch > c.train_maps)
    throw error(config.source(), ": bank.maps_per_epoch (", c.maps_per_epoch, ") exceeds bank.train_maps (",
                c.train_maps, ")");
  return c;
}

DatasetConfig bank_geometry(const Config& config) { return read_dataset_config(config); }

namespace {
// The dataset geometry with the bank's maps: its densities and count, its seed.
DatasetConfig bank_maps(DatasetConfig d, const BankConfig& bank, int maps, int samples, std::uint64_t seed) {
  d.pillar_density_min = bank.pillar_density_min;
  d.pillar_density_max = bank.pillar_density_max;
  d.forest_density_min = bank.forest_density_min;
  d.forest_density_max = bank.forest_density_max;
  d.forest_fraction = bank.forest_fraction;
  d.maps = maps;
  d.samples_per_map = samples;
  d.seed = seed;
  return d;
}
}  // namespace

MapBank::MapBank(const BankConfig& bank, const DatasetConfig& geometry, const world::CameraConfig& camera,
                 std::uint64_t train_seed, bool fused, DepthSource depth)
    : bank_(bank),
      train_(bank_maps(geometry, bank, bank.train_maps, bank.samples_per_map, derive_seed(train_seed, kTrainMapStream))),
      val_(bank_maps(geometry, bank, bank.val_maps, bank.val_samples_per_map, derive_seed(bank.val_seed, kValMapStream))),
      camera_(camera),
      seed_(train_seed),
      fused_(fused),
      depth_(depth) {
  if (bank_.maps_per_epoch > bank_.train_maps)
    throw error("bank.maps_per_epoch (", bank_.maps_per_epoch, ") exceeds bank.train_maps (", bank_.train_maps, ")");
  camera_.validate();
  if (static_cast<std::int64_t>(bank_.maps_per_epoch) * bank_.samples_per_map < bank_.samples_per_epoch / 4)
    throw error("bank: an epoch of ", bank_.samples_per_epoch, " samples from ", bank_.maps_per_epoch, " maps of ",
                bank_.samples_per_map, " stored samples would repeat each sample more than 4 times; raise "
                "bank.samples_per_map or bank.maps_per_epoch");
  // No validation map may share its obstacles' seed with a training map.
  std::set<std::uint64_t> train_seeds;
  for (int k = 0; k < bank_.train_maps; ++k) train_seeds.insert(train_plan(k).generator_seed);
  for (int k = 0; k < bank_.val_maps; ++k)
    if (train_seeds.count(val_plan(k).generator_seed))
      throw error("bank: validation map ", k, " (bank.val_seed ", bank_.val_seed,
                  ") has the obstacle seed of a training map of train.seed ", train_seed, "; choose another bank.val_seed");
  order_.resize(static_cast<size_t>(bank_.train_maps));
  for (int k = 0; k < bank_.train_maps; ++k) order_[static_cast<size_t>(k)] = k;
  Rng rng(derive_seed(train_seed, 0x6F72646572));  // "order"
  for (int i = bank_.train_maps - 1; i > 0; --i)
    std::swap(order_[static_cast<size_t>(i)], order_[rng.below(static_cast<std::uint64_t>(i + 1))]);
}

MapBank::~MapBank() {
  if (next_.valid()) next_.wait();  // a background build finishes before the bank goes
}

std::vector<int> MapBank::epoch_maps(int epoch) const {
  std::vector<int> maps(static_cast<size_t>(bank_.maps_per_epoch));
  const std::int64_t first = static_cast<std::int64_t>(epoch) * bank_.maps_per_epoch;
  for (int j = 0; j < bank_.maps_per_epoch; ++j)
    maps[static_cast<size_t>(j)] = order_[static_cast<size_t>((first + j) % bank_.train_maps)];
  return maps;
}

int MapBank::groups_per_epoch() const { return (bank_.maps_per_epoch + bank_.maps_resident - 1) / bank_.maps_resident; }

int MapBank::group_of_step(std::int64_t step, std::int64_t steps) const {
  if (steps < 1 || step < 0 || step >= steps) throw error("bank: step ", step, " outside an epoch of ", steps, " steps");
  return static_cast<int>(step * groups_per_epoch() / steps);
}

std::string MapBank::train_dir() const { return bank_.dir + "/train-seed" + std::to_string(seed_); }
std::string MapBank::val_dir() const { return bank_.dir + "/val-seed" + std::to_string(bank_.val_seed); }

void MapBank::prepare(bool training,
                      const std::function<void(const std::string&, const DatasetProgress&)>& progress) const {
  for (const bool validation : {false, true}) {
    if (!validation && !training) continue;
    const std::string dir = validation ? val_dir() : train_dir();
    const std::string what = validation ? "validation maps" : "training maps";
    if (dataset_complete(validation ? val_ : train_, camera_, dir)) continue;
    generate_dataset(validation ? val_ : train_, camera_, dir, [&](const DatasetProgress& p) {
      if (progress) progress(what, p);
    });
  }
}

std::int64_t MapBank::first_step_of_group(int g, std::int64_t steps) const {
  // The smallest step s with s * groups / steps >= g.
  const std::int64_t G = groups_per_epoch();
  return (static_cast<std::int64_t>(g) * steps + G - 1) / G;
}

std::shared_ptr<const MapGroup> MapBank::load_group(int epoch, int g) const {
  const std::vector<int> maps = epoch_maps(epoch);
  const size_t first = static_cast<size_t>(g) * static_cast<size_t>(bank_.maps_resident);
  const size_t last = std::min(maps.size(), first + static_cast<size_t>(bank_.maps_resident));
  auto group = std::make_shared<MapGroup>();
  group->maps.assign(maps.begin() + static_cast<std::ptrdiff_t>(first), maps.begin() + static_cast<std::ptrdiff_t>(last));
  group->data = std::make_unique<Dataset>(Dataset::open(train_dir(), group->maps, depth_));
  group->esdf = std::make_shared<const EsdfBank>(group->data->esdfs(), fused_);
  // This visit's order of the group's samples.
  const std::int64_t n = group->data->size();
  group->order.resize(static_cast<size_t>(n));
  for (std::int64_t i = 0; i < n; ++i) group->order[static_cast<size_t>(i)] = i;
  Rng rng(derive_seed(derive_seed(seed_, 0x7669736974 + static_cast<std::uint64_t>(epoch)), static_cast<std::uint64_t>(g)));
  for (std::int64_t i = n - 1; i > 0; --i)
    std::swap(group->order[static_cast<size_t>(i)], group->order[rng.below(static_cast<std::uint64_t>(i + 1))]);
  return group;
}

std::shared_ptr<const MapGroup> MapBank::group(int epoch, int g) {
  if (epoch < 0 || g < 0 || g >= groups_per_epoch())
    throw error("bank: no group ", g, " of epoch ", epoch, " (", groups_per_epoch(), " groups an epoch)");
  std::lock_guard<std::mutex> lock(mutex_);
  if (current_.epoch != epoch || current_.g != g) {
    current_.group.reset();  // at most two groups in memory: this one and the next
    if (next_.valid() && next_epoch_ == epoch && next_g_ == g) {
      current_.group = next_.get();
    } else {
      if (next_.valid()) next_.wait();
      next_ = {};
      current_.group = load_group(epoch, g);
    }
    current_.epoch = epoch;
    current_.g = g;
    next_epoch_ = g + 1 < groups_per_epoch() ? epoch : epoch + 1;
    next_g_ = g + 1 < groups_per_epoch() ? g + 1 : 0;
    next_ = std::async(std::launch::async, [this, e = next_epoch_, n = next_g_] { return load_group(e, n); });
  }
  return current_.group;
}

std::shared_ptr<const Dataset> MapBank::validation() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!validation_) {
    validation_ = std::make_shared<const Dataset>(Dataset::open(val_dir(), {}, depth_));
    validation_esdf_ = std::make_shared<const EsdfBank>(validation_->esdfs(), fused_);
  }
  return validation_;
}

std::shared_ptr<const EsdfBank> MapBank::validation_esdf() {
  validation();
  std::lock_guard<std::mutex> lock(mutex_);
  return validation_esdf_;
}

std::uint64_t MapBank::sample_seed(int epoch, std::int64_t step, int slot) const {
  const std::uint64_t e = derive_seed(derive_seed(seed_, 0x73616D706C65), static_cast<std::uint64_t>(epoch));  // "sample"
  return derive_seed(derive_seed(e, static_cast<std::uint64_t>(step)), static_cast<std::uint64_t>(slot));
}

}  // namespace saga::train
