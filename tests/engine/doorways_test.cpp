// Doorways: finding the one a robot is at, passages through it, the rooms
// generator's doorways against its map, and a trial's counts.

#include "engine/doorways.h"

#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <random>

#include "engine/parallel.h"
#include "engine/trial.h"
#include "scenarios/generators/map_generators.h"

using namespace swarmex;

namespace {

// the distance from (x, y) to the segment (x0, y0)-(x1, y1), by sampling it
// finely: an oracle that shares no code with the finder
double segment_distance(const Doorway& o, double x, double y) {
  double best = 1e300;
  for (int k = 0; k <= 4000; ++k) {
    const double t = k / 4000.0;
    best = std::min(best, std::hypot(x - (o.x0 + t * (o.x1 - o.x0)), y - (o.y0 + t * (o.y1 - o.y0))));
  }
  return best;
}

}  // namespace

TEST_CASE("a doorway finder gives the nearest opening within the radius", "[doorways]") {
  // a vertical opening at x = 2 from y = 1 to 2, a horizontal one at y = 4
  const std::vector<Doorway> doors{{2, 1, 2, 2}, {5, 4, 6, 4}, {3, 1, 3, 2}};
  const DoorwayFinder f(doors, 0.5, 10, 10);
  CHECK(f.at(2.3, 1.5) == 0);
  CHECK(f.at(2.0, 0.6) == 0);         // past the end, within the radius of it
  CHECK(f.at(2.0, 0.45) == -1);
  CHECK(f.at(5.5, 4.5) == 1);         // exactly the radius counts
  CHECK(f.at(5.5, 4.51) == -1);
  CHECK(f.at(2.4, 1.5) == 0);
  CHECK(f.at(2.6, 1.5) == 2);
  CHECK(f.at(2.5, 1.5) == 0);         // a tie: the lower index
  // against brute force at random points (away from the radius and from
  // ties, which the sampled oracle cannot place to the last bit)
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 10);
  int tested = 0;
  for (int k = 0; k < 4000; ++k) {
    const double x = u(rng), y = u(rng);
    std::vector<double> dist;
    for (const Doorway& o : doors) dist.push_back(segment_distance(o, x, y));
    const double d0 = *std::min_element(dist.begin(), dist.end());
    const bool clear = std::abs(d0 - 0.5) > 1e-3 &&
                       std::count_if(dist.begin(), dist.end(), [&](double v) { return v < d0 + 1e-3; }) == 1;
    if (!clear) continue;
    ++tested;
    const int want = d0 <= 0.5 ? static_cast<int>(std::min_element(dist.begin(), dist.end()) - dist.begin()) : -1;
    REQUIRE(f.at(x, y) == want);
  }
  CHECK(tested > 3500);
  CHECK(DoorwayFinder().at(1, 1) == -1);
  // a world so large that its cells grow to 5 m, and points outside it
  const std::vector<Doorway> far{{2, 1, 2, 2}, {4000, 4000, 4001, 4000}};
  const DoorwayFinder big(far, 1.5, 5000, 5000);
  std::uniform_real_distribution<double> near(-3, 3);
  for (int k = 0; k < 4000; ++k) {
    const int d = k % 2;
    const double x = (d ? 4000.5 : 2) + near(rng), y = (d ? 4000 : 1.5) + near(rng);
    const double dist = segment_distance(far[d], x, y);
    if (std::abs(dist - 1.5) < 1e-3) continue;
    REQUIRE(big.at(x, y) == (dist < 1.5 ? d : -1));
  }
  CHECK(big.at(0.6, 1.5) == 0);
  CHECK(big.at(-2.0, 1.5) == -1);
  // a radius as large as the world: cells as large, so each doorway is
  // listed in a few (a 0.5 m grid would list each in 360,000)
  std::vector<Doorway> many;
  for (int k = 0; k < 1000; ++k) many.push_back({0.3 * k, 10, 0.3 * k, 10.8});
  const DoorwayFinder wide(many, 300, 300, 300);
  CHECK(wide.at(150, 150) == 500);
  CHECK(wide.at(0, 0) == 0);
}

TEST_CASE("a doorway's offset is the signed distance from its wall line", "[doorways]") {
  const DoorwayFinder f({{2, 1, 2, 2}, {5, 4, 6, 4}}, 0.5, 10, 10);
  CHECK(f.offset(0, 1.9, 1.5) == Approx(0.1));   // left of (2, 1) -> (2, 2)
  CHECK(f.offset(0, 2.3, 7.0) == Approx(-0.3));  // (the line, not the segment)
  CHECK(f.offset(1, 5.5, 3.8) == Approx(-0.2));
  CHECK(f.offset(1, 9.0, 4.0) == 0.0);
}

TEST_CASE("the rooms generator's doorways are its map's openings", "[doorways][maps]") {
  for (const GridGeometry g : {GridGeometry{500, 500, 0.02}, GridGeometry{1500, 1000, 0.02}, GridGeometry{300, 300, 0.05}}) {
    for (std::uint64_t seed : {1u, 7u}) {
      INFO(g.width << " x " << g.height << " seed " << seed);
      const OccupancyGrid map = generate_rooms(g, seed);
      const std::vector<Doorway> doors = map_doorways("rooms", g, seed);
      // a spanning tree over the rooms at least: rooms - 1 doorways
      const int rooms = static_cast<int>(std::lround(g.width_m() / 3.0)) * static_cast<int>(std::lround(g.height_m() / 3.0));
      CHECK(static_cast<int>(doors.size()) >= rooms - 1);
      for (const Doorway& d : doors) {
        const double len = std::hypot(d.x1 - d.x0, d.y1 - d.y0);
        CHECK(len == Approx(0.8).margin(g.resolution_m));
        const double ux = (d.x1 - d.x0) / len, uy = (d.y1 - d.y0) / len;
        // the opening is free, and the wall goes on past both ends
        for (double s = 0.5 * g.resolution_m; s < len; s += g.resolution_m) {
          CHECK_FALSE(map.is_wall(g.cell_x(d.x0 + s * ux), g.cell_y(d.y0 + s * uy)));
        }
        const double past = 1.5 * g.resolution_m;
        CHECK(map.is_wall(g.cell_x(d.x0 - past * ux), g.cell_y(d.y0 - past * uy)));
        CHECK(map.is_wall(g.cell_x(d.x1 + past * ux), g.cell_y(d.y1 + past * uy)));
        // and across it, the wall's two faces are free on both sides
        const double off = 0.1;
        const double mx = 0.5 * (d.x0 + d.x1), my = 0.5 * (d.y0 + d.y1);
        CHECK_FALSE(map.is_wall(g.cell_x(mx - off * uy), g.cell_y(my + off * ux)));
        CHECK_FALSE(map.is_wall(g.cell_x(mx + off * uy), g.cell_y(my - off * ux)));
      }
    }
  }
  CHECK(map_doorways("caves", GridGeometry{500, 500, 0.02}, 1).empty());
}

TEST_CASE("a trial counts the robot-ticks, stalls and passages at doorways", "[doorways][trial]") {
  const std::vector<std::string> sets{"map=rooms", "robots=20", "time_limit_s=120", "stop.when_settled=false"};
  const World w = prepare_world(parse_scenario("", "test", sets));
  REQUIRE_FALSE(w.doorways.empty());
  const TrialResult r = run_trial(w, 5);
  const TrialSummary& s = r.summary;
  CHECK(s.doorways == static_cast<std::int64_t>(w.doorways.doors().size()));
  REQUIRE(r.doorway_counts.size() == w.doorways.doors().size());
  std::int64_t ticks = 0, stalls = 0, crossings = 0;
  for (const DoorwayCount& c : r.doorway_counts) {
    CHECK(c.stalls <= c.ticks);
    ticks += c.ticks;
    stalls += c.stalls;
    crossings += c.crossings;
  }
  CHECK(s.door_ticks == ticks);
  CHECK(s.door_stalls == stalls);
  CHECK(s.door_crossings == crossings);
  // the doorways passed, and the fewest that carry half the passages
  std::vector<std::int64_t> by_door;
  for (const DoorwayCount& c : r.doorway_counts) by_door.push_back(c.crossings);
  std::sort(by_door.rbegin(), by_door.rend());
  CHECK(s.doorways_passed == std::count_if(by_door.begin(), by_door.end(), [](std::int64_t p) { return p > 0; }));
  REQUIRE(s.doorways_half > 0);
  std::int64_t top = 0;
  for (std::int64_t k = 0; k < s.doorways_half; ++k) top += by_door[static_cast<std::size_t>(k)];
  CHECK(2 * top >= crossings);
  CHECK(2 * (top - by_door[static_cast<std::size_t>(s.doorways_half - 1)]) < crossings);
  CHECK(s.doorways_half <= s.doorways_passed);
  CHECK(s.door_ticks > 0);
  CHECK(s.door_crossings > 0);
  CHECK(s.door_stalls <= s.collisions);
  const std::int64_t robot_ticks = 20 * std::llround(s.stop_time_s / r.tick_s);
  CHECK(s.door_ticks < robot_ticks);

  // a radius that takes in the whole world: every robot-tick is at a
  // doorway, and every stall a stall there
  std::vector<std::string> wide = sets;
  wide.push_back("metrics.doorway_radius_m=100");
  const TrialResult all = run_trial(prepare_world(parse_scenario("", "test", wide)), 5);
  CHECK(all.summary.digest == s.digest);  // (an observation: the run is the same)
  CHECK(all.summary.door_ticks == robot_ticks);
  CHECK(all.summary.door_stalls == s.collisions);

  // the same counts on any thread count
  TrialOptions split;
  split.grain = 1;
  for (int threads : {1, 2, 8}) {
    const TrialResult t = with_threads(threads, [&] { return run_trial(w, 5, split); });
    INFO(threads << " threads");
    CHECK(t.summary.digest == s.digest);
    for (std::size_t d = 0; d < r.doorway_counts.size(); ++d) {
      CHECK(t.doorway_counts[d].ticks == r.doorway_counts[d].ticks);
      CHECK(t.doorway_counts[d].stalls == r.doorway_counts[d].stalls);
      CHECK(t.doorway_counts[d].crossings == r.doorway_counts[d].crossings);
    }
  }
}

TEST_CASE("passages through a line across the world: each is a change of the side a robot is clear of",
          "[doorways][trial]") {
  // one made-up doorway, the line x = 5 across a 10 m square, with a radius
  // that takes in every robot: a robot passes when its centre goes from
  // more than a body radius on one side of x = 5 to more than one on the
  // other. So the passages' sum has the parity of the robots whose last
  // side clear of the line differs from their first, and is at least the
  // number of such changes the control steps' poses show
  World w = prepare_world(parse_scenario("", "test", {"map=square", "robots=30", "time_limit_s=150",
                                                      "stop.when_settled=false", "stop.when_explored=false"}));
  w.doorways = DoorwayFinder({{5, -50, 5, 60}}, 100, 10, 10);
  TrialOptions opt;
  opt.trace = true;
  const TrialResult r = run_trial(w, 11, opt);
  REQUIRE(r.doorway_counts.size() == 1);
  const std::int64_t passages = r.doorway_counts[0].crossings;
  const double band = w.spec.robot_radius_m;
  auto side_of = [&](double x) { return x - 5 < -band ? 1 : (x - 5 > band ? -1 : 0); };  // (left of the upward line: x < 5)
  std::vector<int> first(30, 0), last(30, 0);
  int seen = 0;
  for (std::size_t k = 0; k < r.trace.x.size(); ++k) {
    const int i = r.trace.robot[k];
    const int now = side_of(r.trace.x[k]);
    if (now == 0) continue;
    if (last[i] != 0 && now != last[i]) ++seen;
    if (first[i] == 0) first[i] = now;
    last[i] = now;
  }
  int moved = 0;
  for (int i = 0; i < 30; ++i) {
    const int end = side_of(r.final_poses[i].x);
    REQUIRE(first[i] != 0);
    moved += (end != 0 ? end : last[i]) != first[i];
  }
  INFO("passages " << passages << ", seen " << seen << ", robots on the other side " << moved);
  CHECK(seen > 0);
  CHECK(passages >= seen);
  CHECK(passages % 2 == moved % 2);
}
