#include "saga/train/closed_loop.hpp"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "saga/core/error.hpp"
#include "saga/core/file_io.hpp"

namespace saga::train {

ClosedLoopConfig read_closed_loop_config(const Config& config) {
  ClosedLoopConfig c;
  const std::string where = config.source() + ": closed_loop";
  SectionReader(config.section("closed_loop"), where)
      .field("share", c.share, 0.0, 1.0)
      .field("first_epoch", c.first_epoch, 0, 100000)
      .field("every_epochs", c.every_epochs, 1, 100000)
      .field("maps", c.maps, 1, 100000)
      .field("speeds", c.speeds)
      .field("keep_every", c.keep_every, 1, 100000)
      .field("rounds_kept", c.rounds_kept, 1, 100000)
      .field("threads", c.threads, 0, 1024)
      .finish();
  if (c.speeds.empty()) throw error(where, ".speeds: needs at least one speed");
  for (double v : c.speeds)
    if (!(v >= 0.5 && v <= 20.0)) throw error(where, ".speeds: ", v, " m/s is out of range [0.5, 20]");
  return c;
}

namespace {

constexpr char kMagic[8] = {'S', 'A', 'G', 'A', 'C', 'L', 'S', '1'};

template <class T>
void put(std::string& out, const T& v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof v);
}

class Reader {
 public:
  Reader(const std::string& bytes, const std::string& path) : bytes_(bytes), path_(path) {}
  template <class T>
  T get(const char* what) {
    T v;
    need(sizeof v, what);
    std::memcpy(&v, bytes_.data() + at_, sizeof v);
    at_ += sizeof v;
    return v;
  }
  double finite(const char* what) {
    const double v = get<double>(what);
    if (!std::isfinite(v)) throw error("closed-loop states '", path_, "': ", what, " is not finite");
    return v;
  }
  void need(std::size_t n, const char* what) const {
    if (bytes_.size() - at_ < n)
      throw error("closed-loop states '", path_, "' is truncated (at ", what, "); remove it to fly that round again");
  }
  const char* here() const { return bytes_.data() + at_; }
  void skip(std::size_t n) { at_ += n; }
  bool done() const { return at_ == bytes_.size(); }

 private:
  const std::string& bytes_;
  const std::string& path_;
  std::size_t at_ = 0;
};

}  // namespace

void save_round(const ClosedLoopRound& r, const std::string& path) {
  const std::size_t pixels = static_cast<std::size_t>(r.width) * static_cast<std::size_t>(r.height);
  std::string out(kMagic, sizeof kMagic);
  put(out, static_cast<std::int32_t>(r.epoch));
  put(out, static_cast<std::int32_t>(r.width));
  put(out, static_cast<std::int32_t>(r.height));
  put(out, static_cast<std::int32_t>(r.maps.size()));
  for (int m : r.maps) put(out, static_cast<std::int32_t>(m));
  put(out, static_cast<std::int32_t>(r.by_speed.size()));
  for (const auto& f : r.by_speed) {
    put(out, f.speed);
    put(out, static_cast<std::int32_t>(f.flights));
    put(out, static_cast<std::int32_t>(f.successes));
    put(out, static_cast<std::int32_t>(f.collisions));
  }
  put(out, static_cast<std::int64_t>(r.states.size()));
  for (const FlownState& s : r.states) {
    if (s.depth_mm.size() != pixels)
      throw error("closed-loop state of map ", s.map, " has ", s.depth_mm.size(), " depth pixels, the round's images ",
                  r.width, "x", r.height);
    put(out, static_cast<std::int32_t>(s.map));
    for (double v : {s.pose.position.x(), s.pose.position.y(), s.pose.position.z(), s.pose.yaw_rad, s.pose.pitch_rad,
                     s.pose.roll_rad})
      put(out, v);
    for (const Vec3* v : {&s.motion.velocity_body, &s.motion.accel_body, &s.motion.goal_body})
      for (int j = 0; j < 3; ++j) put(out, (*v)(j));
    out.append(reinterpret_cast<const char*>(s.depth_mm.data()), pixels * sizeof(std::uint16_t));
  }
  write_file_atomically(path, out);
}

ClosedLoopRound load_round(const std::string& path) {
  const std::string bytes = read_file(path, "closed-loop states");
  Reader in(bytes, path);
  in.need(sizeof kMagic, "its header");
  if (std::memcmp(in.here(), kMagic, sizeof kMagic) != 0)
    throw error("'", path, "' is not a closed-loop states file (saga train writes them into RUN/closed-loop/)");
  in.skip(sizeof kMagic);
  ClosedLoopRound r;
  r.epoch = in.get<std::int32_t>("the epoch");
  r.width = in.get<std::int32_t>("the width");
  r.height = in.get<std::int32_t>("the height");
  if (r.width < 1 || r.height < 1 || r.width > 10000 || r.height > 10000)
    throw error("closed-loop states '", path, "': image size ", r.width, "x", r.height, " is not a camera's");
  const std::int32_t maps = in.get<std::int32_t>("the map count");
  if (maps < 0 || maps > 1000000) throw error("closed-loop states '", path, "': ", maps, " maps");
  for (std::int32_t i = 0; i < maps; ++i) r.maps.push_back(in.get<std::int32_t>("a map index"));
  const std::int32_t speeds = in.get<std::int32_t>("the speed count");
  if (speeds < 0 || speeds > 1000) throw error("closed-loop states '", path, "': ", speeds, " speeds");
  for (std::int32_t i = 0; i < speeds; ++i) {
    ClosedLoopRound::Flights f;
    f.speed = in.finite("a speed");
    f.flights = in.get<std::int32_t>("a flight count");
    f.successes = in.get<std::int32_t>("a success count");
    f.collisions = in.get<std::int32_t>("a collision count");
    r.by_speed.push_back(f);
  }
  const std::int64_t n = in.get<std::int64_t>("the state count");
  const std::size_t pixels = static_cast<std::size_t>(r.width) * static_cast<std::size_t>(r.height);
  const std::size_t per_state = 4 + 15 * 8 + pixels * 2;
  if (n < 0 || static_cast<std::uint64_t>(n) > bytes.size() / per_state + 1)
    throw error("closed-loop states '", path, "': ", n, " states do not fit its ", bytes.size(), " bytes");
  r.states.reserve(static_cast<std::size_t>(n));
  for (std::int64_t i = 0; i < n; ++i) {
    FlownState s;
    s.map = in.get<std::int32_t>("a state's map");
    if (s.map < 0 || s.map >= maps)
      throw error("closed-loop states '", path, "': state ", i, " names map ", s.map, " of ", maps);
    s.pose.position.x() = in.finite("a position");
    s.pose.position.y() = in.finite("a position");
    s.pose.position.z() = in.finite("a position");
    s.pose.yaw_rad = in.finite("an attitude");
    s.pose.pitch_rad = in.finite("an attitude");
    s.pose.roll_rad = in.finite("an attitude");
    for (Vec3* v : {&s.motion.velocity_body, &s.motion.accel_body, &s.motion.goal_body})
      for (int j = 0; j < 3; ++j) (*v)(j) = in.finite("a motion state");
    in.need(pixels * 2, "a depth image");
    s.depth_mm.resize(pixels);
    std::memcpy(s.depth_mm.data(), in.here(), pixels * 2);
    in.skip(pixels * 2);
    r.states.push_back(std::move(s));
  }
  if (!in.done()) throw error("closed-loop states '", path, "' has bytes after its last state");
  return r;
}

void record_round_outcomes(const ClosedLoopRound& round, const std::string& csv_path) {
  std::istringstream old(std::filesystem::exists(csv_path) ? read_file(csv_path, "closed-loop rounds") : std::string());
  std::ostringstream csv;
  csv << "epoch,speed,flights,successes,collisions,states\n";
  std::string line;
  std::getline(old, line);
  while (std::getline(old, line))
    if (line.rfind(std::to_string(round.epoch) + ",", 0) != 0) csv << line << "\n";
  for (const auto& f : round.by_speed)
    csv << round.epoch << "," << f.speed << "," << f.flights << "," << f.successes << "," << f.collisions << ","
        << round.states.size() << "\n";
  write_file_atomically(csv_path, csv.str());
}

}  // namespace saga::train
