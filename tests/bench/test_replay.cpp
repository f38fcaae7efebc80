// The replay page's data against the flight it records: every number decoded back from the
// page's JSON and compared with the episode's own trace and plans, the depth frames with a
// brute-force downsampling, the size budget, and the page's refusals.
#include <cmath>
#include <cstring>
#include <iterator>
#include <limits>
#include <random>
#include <cctype>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "../sim/test_planners.hpp"
#include "saga/bench/replay.hpp"
#include "saga/core/quintic.hpp"
#include "saga/core/text.hpp"
#include "saga/world/geometric_world.hpp"
#include "support/error_message.hpp"

namespace saga::bench {
namespace {

using saga::testing::error_message;

// Three quintics (left, ahead, right, scored 0.3, 0.1, 0.5: ahead chosen) and a brake manoeuvre
// with no score, heading for the goal.
class FanPlanner final : public plan::Planner {
 public:
  plan::PlanResult plan(const plan::PlanRequest& r) override {
    plan::PlanResult res;
    const Vec3 dir = r.goal_body.normalized();
    const Vec3 side = Vec3::UnitZ().cross(dir).normalized();
    const double scores[] = {0.3, 0.1, 0.5};
    for (int k = 0; k < 3; ++k) {
      State start, end;
      start.velocity = r.velocity_body;
      end.position = 4.0 * dir + (1 - k) * 1.5 * side;
      end.velocity = 2.0 * dir;
      plan::Candidate c;
      c.anchor = 6 + k;
      c.score = scores[k];
      c.trajectory = Quintic(start, end, 2.0);
      res.candidates.push_back(c);
    }
    res.candidates.push_back(plan::manoeuvre(plan::PlanSource::kBrake, Quintic(State{}, State{}, 1.0)));
    res.chosen = 1;
    return res;
  }
  std::string name() const override { return "fan"; }
};

template <typename T>
std::vector<T> unpack(const nlohmann::json& field) {
  const std::string b64 = field.get<std::string>();
  static const std::string alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::vector<unsigned char> bytes;
  unsigned acc = 0;
  int bits = 0;
  for (char ch : b64) {
    if (ch == '=') break;
    const auto v = alphabet.find(ch);
    EXPECT_NE(v, std::string::npos) << "not base64: " << ch;
    acc = (acc << 6) | static_cast<unsigned>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      bytes.push_back(static_cast<unsigned char>((acc >> bits) & 0xff));
    }
  }
  EXPECT_EQ(bytes.size() % sizeof(T), 0u);
  std::vector<T> out(bytes.size() / sizeof(T));
  std::memcpy(out.data(), bytes.data(), out.size() * sizeof(T));
  return out;
}

std::vector<unsigned char> unbase64(const std::string& s) { return unpack<unsigned char>(nlohmann::json(s)); }

world::MapSpec one_pillar(double y) {
  world::MapSpec m = sim::testing::open_map();
  m.obstacles.push_back(world::Cylinder{Vec3(0, y, 0), Vec3(0, y, 5), 0.5});
  return m;
}

struct Flown {
  world::MapSpec map;
  sim::EpisodeResult flight;
  std::vector<world::DepthImage> frames;  // as the planner got them
  std::vector<Vec3> origins;
  std::vector<Mat3> rotations;
  std::vector<double> times;
};

Flown fly(plan::Planner& planner, const world::MapSpec& map, ReplayRecorder& recorder) {
  Flown f;
  f.map = map;
  const world::GeometricWorld world(map);
  sim::EpisodeConfig c;
  c.max_speed_mps = 2.0;
  c.ideal_tracking = true;
  const sim::PlanObserver record = recorder.observer();
  f.flight = sim::run_episode(world, planner, c, world::CameraConfig{}, sim::QuadrotorParams{}, sim::ControllerGains{},
                              [&](const sim::PlanEvent& e) {
                                record(e);
                                f.frames.push_back(e.depth);
                                f.origins.push_back(e.origin);
                                f.rotations.push_back(e.R_wb);
                                f.times.push_back(e.time_s);
                              });
  return f;
}

ReplayInfo info() {
  ReplayInfo i;
  i.title = "fan at 2 m/s";
  i.planner = "fan";
  i.speed_mps = 2.0;
  i.map_seed = 7;
  return i;
}

TEST(Replay, TheDataDecodesToTheFlightItRecords) {
  FanPlanner planner;
  ReplayRecorder recorder;
  const Flown f = fly(planner, one_pillar(3.0), recorder);
  ASSERT_EQ(f.flight.outcome, sim::EpisodeOutcome::kSuccess);
  const world::GeometricWorld world(f.map);
  const auto j = nlohmann::json::parse(replay_json(recorder, f.map, world, f.flight, info()));
  EXPECT_EQ(j["outcome"], "success");
  EXPECT_TRUE(j["collision"].is_null());
  ASSERT_EQ(j["map"]["obstacles"].size(), 1u);
  EXPECT_EQ(j["map"]["obstacles"][0]["type"], "cylinder");
  EXPECT_DOUBLE_EQ(j["map"]["obstacles"][0]["radius"].get<double>(), 0.5);

  // The path: every control tick's time, position, speed and clearance, as float32.
  const auto t = unpack<float>(j["path"]["t"]), p = unpack<float>(j["path"]["p"]);
  const auto speed = unpack<float>(j["path"]["speed"]), clearance = unpack<float>(j["path"]["clearance"]);
  ASSERT_EQ(t.size(), f.flight.trace.size());
  ASSERT_EQ(p.size(), 3 * t.size());
  for (std::size_t i = 0; i < t.size(); i += 7) {
    const sim::TracePoint& tp = f.flight.trace[i];
    EXPECT_FLOAT_EQ(t[i], static_cast<float>(tp.t));
    for (int a = 0; a < 3; ++a) EXPECT_FLOAT_EQ(p[3 * i + a], static_cast<float>(tp.position[a]));
    EXPECT_FLOAT_EQ(speed[i], static_cast<float>(tp.velocity.norm()));
    EXPECT_FLOAT_EQ(clearance[i], static_cast<float>(world.obstacle_distance(tp.position)));
  }

  // The plans: one per successful plan, 4 candidates each, the chosen one and the scores.
  const auto& plans = j["plans"];
  const std::size_t n = f.times.size();
  ASSERT_EQ(plans["count"].get<std::size_t>(), n);
  ASSERT_GT(n, 100u);
  const auto pt = unpack<float>(plans["t"]);
  const auto chosen = unpack<std::int16_t>(plans["chosen"]);
  const auto offset = unpack<std::int32_t>(plans["offset"]);
  const auto source = unpack<std::uint8_t>(plans["source"]), cand_source = unpack<std::uint8_t>(plans["candidate_source"]);
  const auto anchor = unpack<std::int8_t>(plans["candidate_anchor"]);
  const auto score = unpack<float>(plans["score"]);
  const auto points = unpack<std::int16_t>(plans["points"]);
  const int S = plans["points_per_candidate"].get<int>();
  const auto names = plans["source_names"];
  ASSERT_EQ(offset.size(), n + 1);
  ASSERT_EQ(static_cast<std::size_t>(offset.back()), 4 * n);
  ASSERT_EQ(points.size(), 4 * n * static_cast<std::size_t>(S) * 3);
  for (std::size_t k = 0; k < n; ++k) {
    EXPECT_FLOAT_EQ(pt[k], static_cast<float>(f.times[k]));
    EXPECT_EQ(chosen[k], 1);
    EXPECT_EQ(names[source[k]], "lattice");
    EXPECT_EQ(offset[k + 1] - offset[k], 4);
    const int c0 = offset[k];
    EXPECT_FLOAT_EQ(score[c0], 0.3f);
    EXPECT_FLOAT_EQ(score[c0 + 1], 0.1f);
    EXPECT_TRUE(std::isnan(score[c0 + 3]));
    EXPECT_EQ(anchor[c0 + 2], 8);
    EXPECT_EQ(anchor[c0 + 3], -1);
    EXPECT_EQ(names[cand_source[c0 + 3]], "brake");
    // Each candidate's first point is where the plan started, its last the quintic's end in the
    // world (to the centimetre).
    for (int c = 0; c < 3; ++c) {
      const std::size_t first = 3 * (static_cast<std::size_t>(c0 + c) * S), last = first + 3 * (S - 1);
      const Vec3 dir = f.rotations[k].transpose() * (f.map.goal - f.origins[k]);
      const Vec3 u = dir.normalized(), side = Vec3::UnitZ().cross(u).normalized();
      const Vec3 end = f.origins[k] + f.rotations[k] * (4.0 * u + (1 - c) * 1.5 * side);
      for (int a = 0; a < 3; ++a) {
        EXPECT_NEAR(points[first + a] / 100.0, f.origins[k][a], 0.0051);
        EXPECT_NEAR(points[last + a] / 100.0, end[a], 0.0051);
      }
    }
  }

  // The depth frames: every plan's (they fit the budget), each pixel the nearest of its 2 x 2 block.
  const auto& frames = j["depth"]["frames"];
  ASSERT_EQ(frames.size(), n);
  for (std::size_t k : {std::size_t{0}, n / 2}) {
    const auto png = unbase64(frames[k]["png"].get<std::string>());
    const cv::Mat img = cv::imdecode(png, cv::IMREAD_UNCHANGED);
    const world::DepthImage& d = f.frames[k];
    ASSERT_EQ(img.cols, d.width / 2);
    ASSERT_EQ(img.rows, d.height / 2);
    int hits = 0;
    for (int v = 0; v < img.rows; ++v)
      for (int u = 0; u < img.cols; ++u) {
        float z = world::DepthImage::kNoHit;
        for (int dv = 0; dv < 2; ++dv)
          for (int du = 0; du < 2; ++du) z = std::min(z, d.at(2 * u + du, 2 * v + dv));
        const int want = world::DepthImage::is_hit(z) ? static_cast<int>(std::lround(255 * std::clamp(1 - z / 20.0, 0.0, 1.0))) : 0;
        ASSERT_EQ(img.at<std::uint8_t>(v, u), want) << "frame " << k << " pixel " << u << "," << v;
        hits += want > 0;
      }
    EXPECT_GT(hits, 0);  // the ground at least
  }
}

TEST(Replay, ACollisionIsMarkedWhereTheFlightEnded) {
  sim::testing::GoalPlanner planner(2.0);  // straight at the goal, through the pillar
  ReplayRecorder recorder;
  const Flown f = fly(planner, one_pillar(0.0), recorder);
  ASSERT_EQ(f.flight.outcome, sim::EpisodeOutcome::kCollision);
  const auto j = nlohmann::json::parse(replay_json(recorder, f.map, world::GeometricWorld(f.map), f.flight, info()));
  EXPECT_EQ(j["outcome"], "collision");
  ASSERT_TRUE(j["collision"].is_array());
  for (int a = 0; a < 3; ++a) EXPECT_DOUBLE_EQ(j["collision"][a].get<double>(), f.flight.trace.back().position[a]);
  EXPECT_LT(std::abs(j["collision"][0].get<double>()), 1.0);  // at the pillar, x = 0
}

TEST(Replay, DepthFramesStayWithinTheirBudget) {
  FanPlanner planner;
  ReplayOptions small;
  small.max_depth_bytes = 40'000;
  ReplayRecorder recorder(small);
  const Flown f = fly(planner, one_pillar(3.0), recorder);
  std::size_t total = 0;
  for (const auto& p : recorder.plans()) total += p.depth_png.size();
  ASSERT_GT(total, small.max_depth_bytes);  // every frame would not fit
  const auto j = nlohmann::json::parse(replay_json(recorder, f.map, world::GeometricWorld(f.map), f.flight, info()));
  const std::size_t every = j["depth"]["every"].get<std::size_t>();
  EXPECT_EQ(every, (total + small.max_depth_bytes - 1) / small.max_depth_bytes);
  std::size_t kept = 0, previous = 0;
  for (const auto& fr : j["depth"]["frames"]) {
    const std::size_t plan = fr["plan"].get<std::size_t>();
    EXPECT_EQ(plan % every, 0u);
    if (kept > 0) EXPECT_EQ(plan - previous, every);
    previous = plan;
    kept += unbase64(fr["png"].get<std::string>()).size();
  }
  // Every every-th frame: within the budget but for the frames' spread in size.
  EXPECT_LE(kept, small.max_depth_bytes * 3 / 2);
  ReplayOptions none;
  none.max_depth_bytes = 0;
  ReplayRecorder without(none);
  const Flown g = fly(planner, one_pillar(3.0), without);
  const auto k = nlohmann::json::parse(replay_json(without, g.map, world::GeometricWorld(g.map), g.flight, info()));
  EXPECT_TRUE(k["depth"]["frames"].empty());
}

TEST(Replay, ThePageEmbedsTheDataAndNothingEndsItsScriptEarly) {
  if (!replay_available()) {
    EXPECT_NE(error_message([] { replay_html("{}"); }).find("node and npm"), std::string::npos);
    GTEST_SKIP() << "this build has no replay template (no node and npm at configure time)";
  }
  const std::string json = R"({"title":"a </script><script>alert(1)</script> title"})";
  const std::string page = replay_html(json);
  EXPECT_EQ(page.find("__SAGA_REPLAY_DATA__"), std::string::npos);
  EXPECT_EQ(page.find("__SAGA_REPLAY_SCRIPT__"), std::string::npos);
  EXPECT_NE(page.find(R"(a \u003c/script>\u003cscript>alert(1)\u003c/script> title)"), std::string::npos);
  // Exactly the page's own script elements end: the data's "</script" was escaped.
  std::size_t ends = 0;
  for (std::size_t at = page.find("</script"); at != std::string::npos; at = page.find("</script", at + 1)) ++ends;
  EXPECT_EQ(ends, 2u);
  const auto data_at = page.find("id=\"saga-replay-data\"");
  ASSERT_NE(data_at, std::string::npos);
  const auto open = page.find('>', data_at) + 1, close = page.find("</script", data_at);
  EXPECT_EQ(nlohmann::json::parse(page.substr(open, close - open))["title"], "a </script><script>alert(1)</script> title");
}

// Seeded titles and names made of what can end or hide a script element's text ("</script" in any
// case, "<!--" then "<script", which in HTML moves the element's end), quotes, backslashes, bytes
// that are not UTF-8, and control characters: the page ends exactly its own two script elements,
// no '<' is left in the data, and the data parses back to the names (U+FFFD for the bytes).
TEST(Replay, SeededHostileNamesNeverEndOrHideThePagesScript) {
  if (!replay_available()) GTEST_SKIP() << "this build has no replay template";
  const char* pieces[] = {"</script>", "</SCRIPT ", "<!--", "<script>", "-->", "\"", "\\", "<", "/", "\xff",
                          "\xc3\xa9", "\n", "\x01", "\u2028", "saga", " ", "</", "<\\/"};
  std::mt19937 rng(35);
  for (int trial = 0; trial < 300; ++trial) {
    std::string title, planner;
    for (int k = 0, n = 1 + static_cast<int>(rng() % 12); k < n; ++k) title += pieces[rng() % std::size(pieces)];
    for (int k = 0, n = static_cast<int>(rng() % 6); k < n; ++k) planner += pieces[rng() % std::size(pieces)];
    const nlohmann::json j = {{"title", title}, {"planner", planner}, {"plans", nlohmann::json::array()}};
    const std::string page = replay_html(j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
    std::string lower = page;
    for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    std::size_t ends = 0;
    for (std::size_t at = lower.find("</script"); at != std::string::npos; at = lower.find("</script", at + 1)) ++ends;
    ASSERT_EQ(ends, 2u) << "trial " << trial;
    const auto data_at = page.find("id=\"saga-replay-data\"");
    ASSERT_NE(data_at, std::string::npos);
    const auto open = page.find('>', data_at) + 1, close = lower.find("</script", data_at);
    const std::string data = page.substr(open, close - open);
    ASSERT_EQ(data.find('<'), std::string::npos) << "trial " << trial;
    const nlohmann::json back = nlohmann::json::parse(data);
    if (is_printable_utf8(title)) EXPECT_EQ(back["title"], title) << "trial " << trial;
    EXPECT_EQ(back["title"].get<std::string>().size() > 0, !title.empty());
  }
}

TEST(Replay, WhichEpisodesAndBadOptionsAreRefusedByName) {
  std::vector<EpisodeRecord> r(4);
  for (int i = 0; i < 4; ++i) r[i].episode = i / 2, r[i].planner = i % 2 ? "b" : "a";
  r[0].outcome = sim::EpisodeOutcome::kSuccess;
  r[1].outcome = sim::EpisodeOutcome::kCollision;
  r[2].outcome = sim::EpisodeOutcome::kSuccess;
  r[3].outcome = sim::EpisodeOutcome::kTimeout;
  EXPECT_EQ(pick_replays(r, "failures"), (std::vector<std::size_t>{1, 3}));
  EXPECT_EQ(pick_replays(r, "all"), (std::vector<std::size_t>{0, 1, 2, 3}));
  EXPECT_EQ(pick_replays(r, "1"), (std::vector<std::size_t>{2, 3}));
  EXPECT_TRUE(pick_replays(r, "9").empty());
  for (const char* bad : {"", "fail", "1,,2", "-1", "2x", "1e3", "99999999999"})
    EXPECT_NE(error_message([&] { validate_replay_spec(bad); }).find("--replay takes"), std::string::npos) << bad;
  ReplayOptions o;
  o.points_per_candidate = 1;
  EXPECT_NE(error_message([&] { ReplayRecorder x(o); }).find("points_per_candidate 1"), std::string::npos);
  o = {};
  o.depth_range_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(error_message([&] { ReplayRecorder x(o); }).find("depth_range_m"), std::string::npos);
  o = {};
  o.depth_downsample = 0;
  EXPECT_NE(error_message([&] { ReplayRecorder x(o); }).find("depth_downsample"), std::string::npos);
}

TEST(Replay, TheGalleryLinksEveryReplayFromItsTableRow) {
  std::vector<EpisodeRecord> r(3);
  r[0].planner = "saga", r[0].speed = 2, r[0].episode = 0, r[0].outcome = sim::EpisodeOutcome::kSuccess;
  r[0].metrics.min_clearance_m = 0.5;
  r[1].planner = "saga", r[1].speed = 2, r[1].episode = 1, r[1].outcome = sim::EpisodeOutcome::kCollision;
  r[2].planner = "ego-planner", r[2].speed = 2, r[2].episode = 1, r[2].outcome = sim::EpisodeOutcome::kSuccess;
  r[2].metrics.min_clearance_m = 0.4;
  std::vector<ReplayEntry> e(2);
  e[0].record = r[1], e[0].file = "saga_2mps_episode1.html";
  e[1].record = r[2], e[1].file = "ego-planner_2mps_episode1.html", e[1].mismatch = "it <differs>";
  const std::string html = replay_gallery_html(r, e, "a <gallery>");
  EXPECT_NE(html.find("<title>a &lt;gallery&gt;</title>"), std::string::npos);
  EXPECT_NE(html.find("1 / 2 (50%)"), std::string::npos);  // saga at 2 m/s
  EXPECT_NE(html.find("href=\"saga_2mps_episode1.html\">1 (collision)</a>"), std::string::npos);
  EXPECT_NE(html.find("href=\"ego-planner_2mps_episode1.html\">1 (success)</a>"), std::string::npos);
  EXPECT_NE(html.find("it &lt;differs&gt;"), std::string::npos);
  // The paper's column order: saga's row before Ego-planner's.
  EXPECT_LT(html.find("<td>saga</td>"), html.find("<td>ego-planner</td>"));
}

}  // namespace
}  // namespace saga::bench
