#include "engine/study.h"

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <set>

#include <xxhash.h>

#include <cstring>

#include "engine/error.h"
#include "engine/h5.h"
#include "engine/journal.h"
#include "engine/study_file.h"
#include "engine/world.h"
#include "test_paths.h"
#include "test_support.h"

using namespace swarmex;

namespace {

const char* kStudy = R"(seed = 5
trials = 3
[scenario]
map = "square"
time_limit_s = 10
[axes]
robots = [1, 2]
map = ["square", "rooms", "caves"]
sharing = [{ mode = "none" }, { mode = "range", range_m = 1.5 }]
)";

InputError study_error(const std::string& text) {
  return test::input_error_of([&] { (void)parse_study(text, "st.toml", ""); });
}

std::string file_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

// where a journal's first frame (the plan) starts: past the magic line
std::size_t first_frame(const std::string& bytes) { return bytes.find('\n') + 1; }

// the length of the payload of the journal frame that starts at `at`
std::uint32_t frame_length(const std::string& bytes, std::size_t at) {
  std::uint32_t len;
  std::memcpy(&len, bytes.data() + at + 4, 4);
  return len;
}

// rewrites the journal at `path` as an earlier build would have written it:
// the frame that starts at `at` without the last `cut` bytes of its payload
// (its length and checksum redone), and nothing after it
void shorten_frame(const std::string& path, std::size_t at, std::uint32_t cut) {
  const std::string bytes = file_bytes(path);
  const std::uint32_t len = frame_length(bytes, at) - cut;
  std::string old = bytes.substr(0, at + 16 + len);
  std::memcpy(old.data() + at + 4, &len, 4);
  const std::uint64_t sum = XXH3_64bits(old.data() + at + 16, len);
  std::memcpy(old.data() + at + 8, &sum, 8);
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f << old;
}

}  // namespace

TEST_CASE("axes expand in file order, the last axis fastest", "[study]") {
  const Study s = parse_study(kStudy, "st.toml", "");
  REQUIRE(s.configs.size() == 12);
  CHECK(s.axis_names == std::vector<std::string>{"robots", "map", "sharing"});
  CHECK(s.configs[0].label == "square/1/vf-frontier/none");
  CHECK(s.configs[1].label == "square/1/vf-frontier/range-1.5m");
  CHECK(s.configs[2].label == "rooms/1/vf-frontier/none");
  CHECK(s.configs[6].label == "square/2/vf-frontier/none");
  CHECK(s.configs[11].label == "caves/2/vf-frontier/range-1.5m");
  CHECK(s.configs[11].spec.sharing_range_m == 1.5);
  CHECK(s.configs[11].spec.time_limit_s == 10.0);
  for (const StudyConfig& c : s.configs) CHECK(c.id == &c - s.configs.data());
  CHECK(parse_study(kStudy, "st.toml", "", 50).trials == 50);
}

TEST_CASE("axes on other keys appear in the label", "[study]") {
  const Study s = parse_study("seed = 1\ntrials = 1\n[axes]\nsensor.noise_sigma_m = [0.0, 0.02]\n",
                              "x", "");
  CHECK(s.configs[1].label == "caves/10/vf-frontier/none/sensor.noise_sigma_m=0.02");
}

TEST_CASE("an inline-table axis on any table labels each key it sets", "[study]") {
  const Study s = parse_study(
      "seed = 1\ntrials = 1\n[axes]\nsensor = [{ noise_sigma_m = 0.0 }, { noise_sigma_m = 0.01, dropout = 0.1 }]\n"
      "variant = [{ map = \"rooms\", robots = 3 }, { map = \"caves\", robots = 5 }]\n",
      "x", "");
  REQUIRE(s.configs.size() == 4);
  CHECK(s.configs[0].label == "rooms/3/vf-frontier/none/sensor.noise_sigma_m=0.0");
  CHECK(s.configs[3].label == "caves/5/vf-frontier/none/sensor.noise_sigma_m=0.01/sensor.dropout=0.1");
  CHECK(s.configs[3].spec.sensor_dropout == 0.1);
}

TEST_CASE("trial seeds: the documented hash, distinct across configs and trials", "[study]") {
  std::set<std::uint64_t> seen;
  for (int c = 0; c < 20; ++c) {
    for (int t = 0; t < 50; ++t) seen.insert(trial_seed(5, c, t));
  }
  CHECK(seen.size() == 1000);
  CHECK(trial_seed(5, 1, 2) != trial_seed(6, 1, 2));
  // pinned: changing the hash changes every study's results
  CHECK(trial_seed(2015, 3, 7) == 0xf5909e2068f19c36ULL);
}

TEST_CASE("a study names its base scenario file", "[study]") {
  const std::string dir = test::temp_dir("study-base");
  std::ofstream(dir + "/base.toml") << "map = \"rooms\"\nrobots = 4\n";
  std::ofstream(dir + "/s.toml") << "seed = 1\ntrials = 2\nscenario_file = \"base.toml\"\n[scenario]\nrobots = 3\n";
  const Study s = load_study(dir + "/s.toml");
  REQUIRE(s.configs.size() == 1);
  CHECK(s.configs[0].label == "rooms/3/vf-frontier/none");
}

TEST_CASE("bad study files name file, line and key", "[study][bad-input]") {
  CHECK(study_error("seed = 1\ntrials = 2\ntrails = 3\n").line() == 3);
  CHECK(study_error("trials = 2\n").key() == "seed");
  CHECK(study_error("seed = 1\n").key() == "trials");
  CHECK(study_error("seed = 1\ntrials = 0\n").key() == "trials");
  const InputError axis = study_error("seed = 1\ntrials = 2\n[axes]\nrobots = 3\n");
  CHECK(axis.line() == 4);
  CHECK(axis.key() == "axes.robots");
  const InputError key = study_error("seed = 1\ntrials = 2\n[axes]\n\nrobts = [1, 2]\n");
  CHECK(key.line() == 5);
  CHECK_THAT(key.what(), Catch::Contains("did you mean 'robots'"));
  const InputError value = study_error("seed = 1\ntrials = 2\n[axes]\nrobots = [1, -2]\n");
  CHECK_THAT(value.what(), Catch::Contains("out of range"));
  CHECK_THAT(study_error("seed = 1\ntrials = 2\n[axes]\nrobots = [2, 2]\n").what(),
             Catch::Contains("same"));
  CHECK_THAT(study_error("seed = 1\ntrials = 2\n[scenario]\nmap = 3\n").what(),
             Catch::Contains("expected a string"));
  CHECK(study_error("seed = 1\ntrials = [\n").line() == 2);
  CHECK_THAT(study_error("seed = 1\ntrials = 2\n[axes]\nseed = [1, 2]\n").what(), Catch::Contains("study seed"));
  CHECK_THAT(study_error("seed = 1\ntrials = 2\n[scenario]\nseed = 4\n").what(), Catch::Contains("own seed"));
  CHECK_THROWS_AS(parse_shard("3/3"), InputError);
  CHECK_THROWS_AS(parse_shard("1"), InputError);
  CHECK(parse_shard("2/8").index == 2);
}

TEST_CASE("the journal keeps every whole record and drops a torn one", "[study][journal]") {
  const std::string dir = test::temp_dir("journal");
  const Study study = parse_study(kStudy, "st.toml", "");
  const StudyPlan plan = make_plan(study, Shard{});
  const std::string path = dir + "/j";
  {
    Journal j = Journal::create(path, plan);
    for (int t = 0; t < 3; ++t) {
      TrialRecord r;
      r.config = 4;
      r.trial = t;
      r.seed = trial_seed(5, 4, t);
      r.summary.digest = 100 + t;
      r.summary.t90_s = t == 1 ? NAN : 30.0 + t;
      r.coverage = {0.0, 0.5, 0.75};
      j.append(r);
    }
  }
  auto read = read_journal(path);
  REQUIRE(read);
  CHECK(read->plan.same_study(plan));
  REQUIRE(read->records.size() == 3);
  CHECK(read->records[2].summary.digest == 102);
  CHECK(std::isnan(read->records[1].summary.t90_s));
  CHECK(read->records[0].coverage == std::vector<double>{0.0, 0.5, 0.75});
  // a kill in the middle of a write leaves a torn tail
  const auto size = std::filesystem::file_size(path);
  std::filesystem::resize_file(path, size - 5);
  read = read_journal(path);
  CHECK(read->records.size() == 2);
  // and a reopened journal cuts it off before appending
  {
    Journal j = Journal::reopen(path, read->valid_bytes);
    TrialRecord r;
    r.config = 1;
    j.append(r);
  }
  read = read_journal(path);
  REQUIRE(read->records.size() == 3);
  CHECK(read->records[2].config == 1);
  CHECK_FALSE(read_journal(dir + "/none"));
}

TEST_CASE("the journal keeps each configuration's map directory, and reads journals without it",
          "[study][journal]") {
  const std::string dir = test::temp_dir("journal-base-dir");
  const Study study = parse_study(kStudy, "st.toml", "some/dir");
  StudyPlan plan = make_plan(study, Shard{});
  REQUIRE_FALSE(plan.configs.empty());
  CHECK(std::filesystem::path(plan.configs[0].base_dir).is_absolute());
  for (std::size_t c = 0; c < plan.configs.size(); ++c) plan.configs[c].base_dir = "/d" + std::to_string(c);
  const std::string path = dir + "/j";
  { Journal j = Journal::create(path, plan); }
  auto read = read_journal(path);
  REQUIRE(read);
  for (std::size_t c = 0; c < plan.configs.size(); ++c) CHECK(read->plan.configs[c].base_dir == "/d" + std::to_string(c));
  // the directory is this machine's: plans that differ only there are one study
  StudyPlan elsewhere = plan;
  for (PlannedConfig& pc : elsewhere.configs) pc.base_dir = "/elsewhere";
  CHECK(plan.same_study(elsewhere));
  // a plan saved by an earlier build of this engine version lacks the keys
  // added since: at their defaults it is the same study, not otherwise
  StudyPlan earlier = plan;
  std::string& text = earlier.configs[0].scenario;
  const std::size_t at = text.find("mode = \"lattice\"\n");
  REQUIRE(at != std::string::npos);
  text.erase(at, std::string("mode = \"lattice\"\n").size());
  CHECK(plan.same_study(earlier));
  CHECK(earlier.same_study(plan));
  text.insert(at, "mode = \"scatter\"\n");
  CHECK_FALSE(plan.same_study(earlier));
  text = "not = [toml";
  CHECK_FALSE(plan.same_study(earlier));
  // a journal of an earlier engine: the plan frame without the trailing
  // directories (each a 64-bit length and its bytes)
  std::size_t trailing = 0;
  for (const PlannedConfig& pc : plan.configs) trailing += 8 + pc.base_dir.size();
  shorten_frame(path, first_frame(file_bytes(path)), static_cast<std::uint32_t>(trailing));
  read = read_journal(path);
  REQUIRE(read);
  CHECK(read->plan.same_study(plan));
  for (const PlannedConfig& pc : read->plan.configs) CHECK(pc.base_dir.empty());
}

TEST_CASE("a study file round-trips its plan and records", "[study][hdf5]") {
  const std::string dir = test::temp_dir("study-file");
  const Study study = parse_study(kStudy, "st.toml", "");
  const StudyPlan plan = make_plan(study, Shard{1, 2});
  std::vector<OccupancyGrid> grids;
  for (const StudyConfig& c : study.configs) grids.push_back(load_map(c.spec));
  std::vector<const OccupancyGrid*> maps;
  for (const auto& g : grids) maps.push_back(&g);
  {
    StudyFileWriter w(dir + "/s.h5", plan, maps, make_provenance(0, 1, "test"));
    TrialRecord r;
    r.config = 3;
    r.trial = 1;
    r.seed = trial_seed(5, 3, 1);
    r.summary.digest = 77;
    r.summary.final_coverage = 0.5;
    r.summary.stop_reason = StopReason::settled;
    r.summary.messages = 9;
    r.summary.door_crossings = 6;
    r.coverage.assign(plan.configs[3].seconds, 0.25);
    w.write(r);
    w.close(1.0);
  }
  const StudyData d = read_study_file(dir + "/s.h5");
  CHECK(d.records.at(0).summary.door_crossings == 6);
  CHECK(d.plan.same_study(plan));
  CHECK(d.plan.shard.text() == "1/2");
  REQUIRE(d.records.size() == 1);
  CHECK(d.records[0].summary.digest == 77);
  CHECK(d.records[0].summary.stop_reason == StopReason::settled);
  CHECK(d.records[0].summary.messages == 9);
  CHECK(d.records[0].coverage.size() == 11);
  CHECK(read_study_map(dir + "/s.h5", 5).cells() == grids[5].cells());
}

TEST_CASE("a study file of an earlier build, without the later counts, reads them as 0", "[study][hdf5]") {
  const std::string dir = test::temp_dir("study-file-earlier");
  const Study study = parse_study(kStudy, "st.toml", "");
  const StudyPlan plan = make_plan(study, Shard{});
  std::vector<OccupancyGrid> grids;
  for (const StudyConfig& c : study.configs) grids.push_back(load_map(c.spec));
  std::vector<const OccupancyGrid*> maps;
  for (const auto& g : grids) maps.push_back(&g);
  const std::string path = dir + "/s.h5";
  {
    StudyFileWriter w(path, plan, maps, make_provenance(0, 1, "test"));
    TrialRecord r;
    r.config = 2;
    r.seed = trial_seed(5, 2, 0);
    r.summary.bumps = 4;
    r.summary.door_ticks = 8;
    r.coverage.assign(plan.configs[2].seconds, 0.5);
    w.write(r);
    w.close(1.0);
  }
  {
    h5::Handle f(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT));
    for (std::size_t k = kFirstLaterCount; k < std::size(kSummaryCounts); ++k) {
      REQUIRE(H5Ldelete(f.id(), ("/configs/002/" + std::string(kSummaryCounts[k].name)).c_str(), H5P_DEFAULT) >= 0);
    }
  }
  const StudyData d = read_study_file(path);
  REQUIRE(d.records.size() == 1);
  CHECK(d.records[0].summary.bumps == 4);
  CHECK(d.records[0].summary.door_ticks == 0);
}

TEST_CASE("the journal keeps the later counts, and reads records of earlier builds without them",
          "[study][journal]") {
  const std::string dir = test::temp_dir("journal-later-counts");
  const StudyPlan plan = make_plan(parse_study(kStudy, "st.toml", ""), Shard{});
  const std::string path = dir + "/j";
  {
    Journal j = Journal::create(path, plan);
    TrialRecord r;
    r.config = 1;
    r.summary.collisions = 3;
    r.summary.doorways = 7;
    r.summary.door_stalls = 2;
    r.summary.door_crossings = 5;
    r.summary.doorways_half = 2;
    r.coverage = {0.0, 0.5};
    j.append(r);
  }
  auto read = read_journal(path);
  REQUIRE(read);
  REQUIRE(read->records.size() == 1);
  CHECK(read->records[0].summary.doorways == 7);
  CHECK(read->records[0].summary.door_stalls == 2);
  CHECK(read->records[0].summary.door_crossings == 5);
  // the record as earlier builds wrote it: without the last two later
  // counts, then without any
  const std::string bytes = file_bytes(path);
  const std::size_t head = first_frame(bytes);
  const std::size_t rec = head + 16 + frame_length(bytes, head);
  REQUIRE(rec + 16 + frame_length(bytes, rec) == bytes.size());
  REQUIRE(std::string(kSummaryCounts[std::size(kSummaryCounts) - 1].name) == "doorways_half");
  shorten_frame(path, rec, 16);
  read = read_journal(path);
  REQUIRE(read);
  REQUIRE(read->records.size() == 1);
  CHECK(read->records[0].summary.door_crossings == 5);
  CHECK(read->records[0].summary.doorways_half == 0);
  shorten_frame(path, rec, static_cast<std::uint32_t>(8 * (std::size(kSummaryCounts) - kFirstLaterCount) - 16));
  read = read_journal(path);
  REQUIRE(read);
  REQUIRE(read->records.size() == 1);
  CHECK(read->records[0].summary.collisions == 3);
  CHECK(read->records[0].coverage == std::vector<double>{0.0, 0.5});
  CHECK(read->records[0].summary.doorways == 0);
  CHECK(read->records[0].summary.door_crossings == 0);
}

TEST_CASE("every shipped study file loads, each configuration's world fits", "[study]") {
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(test::source_dir() + "/scenarios/studies")) {
    if (entry.path().extension() != ".toml") continue;
    INFO(entry.path().string());
    ++files;
    Study study;
    CHECK_NOTHROW(study = load_study(entry.path().string()));
    CHECK_FALSE(study.configs.empty());
    // the swarm fits every map of the study (else the study would refuse to start)
    for (const StudyConfig& c : study.configs) CHECK_NOTHROW(prepare_world(c.spec));
  }
  CHECK(files >= 3);
}
