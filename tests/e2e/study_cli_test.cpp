// End-to-end studies: determinism across threads and shards, kill -9 and
// resume, merge rules, replay.

#include <signal.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>
#include <regex>
#include <sstream>
#include <thread>

#include "cli_helpers.h"
#include "engine/h5.h"

using namespace swarmex;
using namespace swarmex::test;
namespace fs = std::filesystem;

namespace {

// 2 maps x 2 sharing modes x 6 trials of 20 s
const char* kSmallStudy = R"(seed = 11
trials = 6
[scenario]
robots = 4
time_limit_s = 20
[axes]
map = ["square", "caves"]
sharing = [{ mode = "none" }, { mode = "range", range_m = 2.0 }]
)";

// 2 maps x `trials` trials of 4 robots for 20 s
std::string two_maps_study(int trials) {
  return "seed = 8\ntrials = " + std::to_string(trials) +
         "\n[scenario]\nrobots = 4\ntime_limit_s = 20\n[axes]\nmap = [\"square\", \"caves\"]\n";
}

// starts `swarmex study` on one thread in a child process, to be killed
pid_t start_study(const std::string& study, const std::string& out) {
  const pid_t pid = fork();
  if (pid == 0) {
    execl(swarmex_bin().c_str(), "swarmex", "study", "--quiet", "--threads", "1", study.c_str(),
          "--out", out.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

int trials_done(const std::string& h5) {
  const Outcome o = swarmex_cli("info --json " + h5);
  std::smatch m;
  if (o.code != 0 || !std::regex_search(o.output, m, std::regex("\"trials_done\": (\\d+)"))) return -1;
  return std::stoi(m[1]);
}

}  // namespace

TEST_CASE("a study gives the same datasets on 1, 2 and 8 threads", "[e2e][study][determinism]") {
  const std::string dir = temp_dir("study-threads");
  const std::string study = write_file(dir, "s.toml", kSmallStudy);
  for (int threads : {1, 2, 8}) {
    const Outcome o = swarmex_cli("study --quiet " + study + " --threads " + std::to_string(threads) +
                                  " --out " + dir + "/t" + std::to_string(threads) + ".h5");
    INFO(o.output);
    REQUIRE(o.code == 0);
  }
  CHECK(same_outside_provenance(dir + "/t1.h5", dir + "/t2.h5"));
  CHECK(same_outside_provenance(dir + "/t1.h5", dir + "/t8.h5"));
  CHECK_FALSE(fs::exists(dir + "/t1.h5.journal"));
  const Outcome info = swarmex_cli("info --json " + dir + "/t1.h5");
  REQUIRE(info.code == 0);
  for (const char* key : {"\"kind\": \"study\"", "\"label\": \"square/4/vf-frontier/none\"",
                          "\"label\": \"caves/4/vf-frontier/range-2m\"", "\"trials_done\": 6",
                          "\"trials_planned\": 6", "\"mean_final_coverage\"", "\"mean_t90\""}) {
    CHECK_THAT(info.output, Catch::Contains(key));
  }
  // the file's layout, as h5py would read it
  h5::Handle f = h5::open_file(dir + "/t1.h5");
  h5::Handle g = h5::open_group(f.id(), "configs/003");
  CHECK(h5::attr_string(g.id(), "label") == "caves/4/vf-frontier/range-2m");
  std::vector<hsize_t> dims;
  (void)h5::read_array<double>(g.id(), "coverage", &dims);
  CHECK(dims == std::vector<hsize_t>{6, 21});
  const auto done = h5::read_array<std::uint8_t>(g.id(), "done");
  CHECK(done == std::vector<std::uint8_t>(6, 1));
  const auto msgs = h5::read_array<std::int64_t>(g.id(), "messages");
  CHECK(msgs[0] > 0);
}

TEST_CASE("shards merge into the file a single run writes", "[e2e][study][shards]") {
  const std::string dir = temp_dir("study-shards");
  const std::string study = write_file(dir, "s.toml", kSmallStudy);
  REQUIRE(swarmex_cli("study --quiet " + study + " --out " + dir + "/all.h5").code == 0);
  for (int i = 0; i < 3; ++i) {
    const Outcome o = swarmex_cli("study --quiet " + study + " --shard " + std::to_string(i) +
                                  "/3 --threads 1 --out " + dir + "/s" + std::to_string(i) + ".h5");
    REQUIRE(o.code == 0);
  }
  const Outcome merged = swarmex_cli("merge " + dir + "/s0.h5 " + dir + "/s1.h5 " + dir +
                                     "/s2.h5 --out " + dir + "/merged.h5");
  INFO(merged.output);
  REQUIRE(merged.code == 0);
  CHECK(same_outside_provenance(dir + "/all.h5", dir + "/merged.h5"));

  // refusals: a missing shard, an overlap, another study
  const Outcome missing = swarmex_cli("merge " + dir + "/s0.h5 " + dir + "/s2.h5 --out " + dir + "/x.h5");
  CHECK(missing.code == 2);
  CHECK_THAT(missing.output, Catch::Contains("missing"));
  const Outcome overlap = swarmex_cli("merge " + dir + "/s0.h5 " + dir + "/s1.h5 " + dir + "/s2.h5 " +
                                      dir + "/s1.h5 --out " + dir + "/x.h5");
  CHECK(overlap.code == 2);
  CHECK_THAT(overlap.output, Catch::Contains("overlaps"));
  const std::string other = write_file(dir, "o.toml", std::string(kSmallStudy) + "\n# changed\n");
  REQUIRE(swarmex_cli("study --quiet " + other + " --shard 1/3 --out " + dir + "/o1.h5").code == 0);
  const Outcome foreign = swarmex_cli("merge " + dir + "/s0.h5 " + dir + "/o1.h5 " + dir +
                                      "/s2.h5 --out " + dir + "/x.h5");
  CHECK(foreign.code == 2);
  CHECK_THAT(foreign.output, Catch::Contains("different study"));
  CHECK_FALSE(fs::exists(dir + "/x.h5"));
}

TEST_CASE("a study killed with SIGKILL keeps its trials and resumes to the same file",
          "[e2e][study][resume]") {
  const std::string dir = temp_dir("study-kill");
  // about 3 s of work on one thread
  const std::string study = write_file(dir, "s.toml", R"(seed = 3
trials = 40
[scenario]
robots = 10
time_limit_s = 40
stop.when_settled = false
[axes]
map = ["rooms", "caves"]
)");
  REQUIRE(swarmex_cli("study --quiet " + study + " --out " + dir + "/ref.h5").code == 0);

  const std::string out = dir + "/killed.h5";
  const pid_t pid = start_study(study, out);
  REQUIRE(pid > 0);
  // wait until some trials are in, then kill without warning
  int seen = 0;
  for (int k = 0; k < 2000 && seen < 5; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    if (fs::exists(out + ".journal")) seen = trials_done(out);
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  REQUIRE(WIFSIGNALED(status));
  REQUIRE(fs::exists(out + ".journal"));

  const int done = trials_done(out);
  CHECK(done >= 5);
  CHECK(done < 80);
  const Outcome text = swarmex_cli("info " + out);
  CHECK_THAT(text.output, Catch::Contains("of 80 done"));
  // without --resume the study refuses to start over
  const Outcome refused = swarmex_cli("study --quiet " + study + " --out " + out);
  CHECK(refused.code == 2);
  CHECK_THAT(refused.output, Catch::Contains("--resume"));
  const Outcome resumed = swarmex_cli("study --quiet --resume " + study + " --out " + out);
  INFO(resumed.output);
  REQUIRE(resumed.code == 0);
  std::smatch m;
  REQUIRE(std::regex_search(resumed.output, m, std::regex("\\((\\d+) run now\\)")));
  CHECK(std::stoi(m[1]) == 80 - done);
  CHECK_FALSE(fs::exists(out + ".journal"));
  CHECK(same_outside_provenance(dir + "/ref.h5", out));
  // resuming a finished study has nothing to do
  CHECK(swarmex_cli("study --quiet --resume " + study + " --out " + out).code == 0);
}

TEST_CASE("replay re-runs a trial and proves it with the digest", "[e2e][study][replay]") {
  const std::string dir = temp_dir("study-replay");
  const std::string study = write_file(dir, "s.toml", kSmallStudy);
  REQUIRE(swarmex_cli("study --quiet " + study + " --out " + dir + "/s.h5").code == 0);
  const Outcome by_label = swarmex_cli("replay " + dir + "/s.h5 --config caves/4/vf-frontier/range-2m --trial 4 --out " +
                                       dir + "/t.h5 --png " + dir + "/t.png");
  INFO(by_label.output);
  REQUIRE(by_label.code == 0);
  CHECK_THAT(by_label.output, Catch::Contains("matches the study"));
  CHECK(fs::file_size(dir + "/t.png") > 1000);
  // the trial file holds the full trace and the study's digest
  h5::Handle s = h5::open_file(dir + "/s.h5");
  const auto digests = h5::read_array<std::uint64_t>(s.id(), "configs/003/digest");
  s.close();
  h5::Handle t = h5::open_file(dir + "/t.h5");
  char hex[32];
  std::snprintf(hex, sizeof hex, "0x%016llx", static_cast<unsigned long long>(digests[4]));
  CHECK(h5::attr_string(t.id(), "digest") == hex);
  CHECK(h5::read_array<double>(t.id(), "trace/x").size() > 100);
  t.close();
  CHECK(swarmex_cli("replay " + dir + "/s.h5 --config 0 --trial 0").code == 0);
  CHECK(swarmex_cli("replay " + dir + "/s.h5 --config nowhere --trial 0").code == 2);
  CHECK(swarmex_cli("replay " + dir + "/s.h5 --config 0 --trial 6").code == 2);

  // a study whose stored digest is wrong is caught
  {
    const hid_t f = H5Fopen((dir + "/s.h5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    const hid_t d = H5Dopen2(f, "configs/000/digest", H5P_DEFAULT);
    std::vector<std::uint64_t> v(6);
    H5Dread(d, H5T_NATIVE_UINT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    v[0] ^= 1;
    H5Dwrite(d, H5T_NATIVE_UINT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    H5Dclose(d);
    H5Fclose(f);
  }
  const Outcome bad = swarmex_cli("replay " + dir + "/s.h5 --config 0 --trial 0");
  CHECK(bad.code == 1);
  CHECK_THAT(bad.output, Catch::Contains("digest mismatch"));
}

TEST_CASE("a study over the radio's keys labels them, lines up its table and replays its trials",
          "[e2e][study][radio]") {
  const std::string dir = temp_dir("study-radio");
  const std::string study = write_file(dir, "s.toml", R"(seed = 4
trials = 3
[scenario]
robots = 12
time_limit_s = 15
map = "caves"
[axes]
sharing = [
  { mode = "range", range_m = 3.0 },
  { mode = "range", range_m = 3.0, max_partners = 2 },
  { mode = "range", range_m = 3.0, loss = 0.5 },
]
)");
  REQUIRE(swarmex_cli("study --quiet " + study + " --out " + dir + "/s.h5").code == 0);
  const Outcome info = swarmex_cli("info " + dir + "/s.h5");
  REQUIRE(info.code == 0);
  CHECK_THAT(info.output, Catch::Contains("caves/12/vf-frontier/range-3m/sharing.max_partners=2 "));
  CHECK_THAT(info.output, Catch::Contains("caves/12/vf-frontier/range-3m/sharing.loss=0.5 "));
  // every row's trial count sits under the header's "trials"
  std::istringstream lines(info.output);
  std::string line;
  std::size_t header = std::string::npos;
  int rows = 0;
  while (std::getline(lines, line)) {
    if (line.find("  id  label") == 0) header = line.find("trials");
    if (header == std::string::npos || line.find(" 3/3") == std::string::npos) continue;
    INFO(line);
    CHECK(line.find("3/3") == header);  // (right-aligned alike: "   3/3   " under "   trials")
    ++rows;
  }
  CHECK(rows == 3);
  for (const char* config : {"1", "2"}) {
    const Outcome r = swarmex_cli("replay " + dir + "/s.h5 --config " + std::string(config) + " --trial 2");
    INFO(r.output);
    CHECK(r.code == 0);
    CHECK_THAT(r.output, Catch::Contains("matches the study"));
  }
}

TEST_CASE("replay of a study still in its journal finds a map given by a relative path",
          "[e2e][study][replay]") {
  const std::string dir = temp_dir("study-replay-relative");
  fs::create_directories(dir + "/sub");
  fs::copy_file(std::string(SWARMEX_SOURCE_DIR) + "/scenarios/maps/caves.png", dir + "/sub/m.png");
  write_file(dir + "/sub", "s.toml", "seed = 4\ntrials = 3\n[scenario]\nrobots = 4\nmap = \"m.png\"\n"
                                     "time_limit_s = 10\n");
  // started from `dir` with a relative study path, and unable to write the
  // HDF5 file (40 KiB at most, against about 65 KiB: one 500 x 500 map),
  // so only the journal is left, as while the study runs
  const std::string cmd = "cd " + dir + " && bash -c \"trap '' XFSZ; ulimit -f 40; " + swarmex_bin() +
                          " study --quiet sub/s.toml --out " + dir + "/o.h5\" > /dev/null 2>&1";
  CHECK(std::system(cmd.c_str()) != 0);
  REQUIRE_FALSE(fs::exists(dir + "/o.h5"));
  REQUIRE(fs::exists(dir + "/o.h5.journal"));
  // replayed from another working directory
  const Outcome replay = swarmex_cli("replay " + dir + "/o.h5 --config 0 --trial 2");
  INFO(replay.output);
  CHECK(replay.code == 0);
  CHECK_THAT(replay.output, Catch::Contains("matches the study"));
}

TEST_CASE("bad study input exits 2 and writes nothing", "[e2e][study][bad-input]") {
  const std::string dir = temp_dir("study-bad");
  const std::string out = " --out " + dir + "/out.h5";
  const std::string unknown = write_file(dir, "u.toml", "seed = 1\ntrials = 2\n[axes]\nsharing.mod = [\"none\"]\n");
  const Outcome o = swarmex_cli("study " + unknown + out);
  CHECK(o.code == 2);
  CHECK_THAT(o.output, Catch::Contains("u.toml:4") && Catch::Contains("sharing.mode"));
  const std::string badmap = write_file(dir, "m.toml", "seed = 1\ntrials = 2\n[axes]\nmap = [\"caves\", \"gone.png\"]\n");
  const Outcome m = swarmex_cli("study " + badmap + out);
  CHECK(m.code == 2);
  CHECK_THAT(m.output, Catch::Contains("gone.png"));
  CHECK(swarmex_cli("study " + unknown + out + " --shard 4/2").code == 2);
  CHECK_FALSE(fs::exists(dir + "/out.h5"));
  CHECK_FALSE(fs::exists(dir + "/out.h5.journal"));
  // an existing study is not overwritten
  const std::string good = write_file(dir, "g.toml", "seed = 1\ntrials = 1\n[scenario]\ntime_limit_s = 2\n");
  REQUIRE(swarmex_cli("study --quiet " + good + out).code == 0);
  const Outcome again = swarmex_cli("study --quiet " + good + out);
  CHECK(again.code == 2);
  CHECK_THAT(again.output, Catch::Contains("exists"));
}

TEST_CASE("a study killed at any moment from its very start resumes to the same file",
          "[e2e][study][resume]") {
  const std::string dir = temp_dir("study-early-kill");
  const std::string study = write_file(dir, "s.toml", two_maps_study(4));
  REQUIRE(swarmex_cli("study --quiet " + study + " --out " + dir + "/ref.h5").code == 0);
  for (int delay_ms : {0, 2, 5, 10, 20, 40, 80, 160}) {
    INFO("killed after " << delay_ms << " ms");
    const std::string out = dir + "/k" + std::to_string(delay_ms) + ".h5";
    const pid_t pid = start_study(study, out);
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    kill(pid, SIGKILL);
    waitpid(pid, nullptr, 0);
    const Outcome resumed = swarmex_cli("study --quiet --resume " + study + " --out " + out);
    INFO(resumed.output);
    REQUIRE(resumed.code == 0);
    CHECK(same_outside_provenance(dir + "/ref.h5", out));
  }
}

TEST_CASE("a study that cannot write its file fails loudly and keeps its journal",
          "[e2e][study][resume]") {
  const std::string dir = temp_dir("study-full-disk");
  const std::string study = write_file(dir, "s.toml", two_maps_study(30));
  REQUIRE(swarmex_cli("study --quiet " + study + " --out " + dir + "/ref.h5").code == 0);
  // a file size limit of 64 KiB: the HDF5 file (two 500 x 500 maps and
  // coverage rows, about 120 KiB) cannot be finished, the journal can
  const std::string limited = "bash -c \"trap '' XFSZ; ulimit -f 64; " + swarmex_bin() + " study --quiet " +
                              study + " --out " + dir + "/df.h5\" 2>&1";
  const int rc = std::system(limited.c_str());
  CHECK(rc != 0);
  CHECK_FALSE(fs::exists(dir + "/df.h5"));
  REQUIRE(fs::exists(dir + "/df.h5.journal"));
  const Outcome resumed = swarmex_cli("study --quiet --resume " + study + " --out " + dir + "/df.h5");
  INFO(resumed.output);
  REQUIRE(resumed.code == 0);
  CHECK(same_outside_provenance(dir + "/ref.h5", dir + "/df.h5"));
}

TEST_CASE("resume and merge refuse what they cannot finish or would overwrite", "[e2e][study][bad-input]") {
  const std::string dir = temp_dir("study-refuse");
  const std::string study = write_file(dir, "s.toml", kSmallStudy);
  REQUIRE(swarmex_cli("study --quiet " + study + " --shard 0/2 --out " + dir + "/s0.h5").code == 0);
  const Outcome wrong_shard = swarmex_cli("study --quiet --resume " + study + " --shard 1/2 --out " + dir + "/s0.h5");
  CHECK(wrong_shard.code == 2);
  CHECK_THAT(wrong_shard.output, Catch::Contains("shard 0/2"));
  REQUIRE(swarmex_cli("study --quiet " + study + " --shard 1/2 --out " + dir + "/s1.h5").code == 0);
  REQUIRE(swarmex_cli("merge " + dir + "/s0.h5 " + dir + "/s1.h5 --out " + dir + "/m.h5").code == 0);
  const Outcome again = swarmex_cli("merge " + dir + "/s0.h5 " + dir + "/s1.h5 --out " + dir + "/m.h5");
  CHECK(again.code == 2);
  CHECK_THAT(again.output, Catch::Contains("exists"));
  CHECK(swarmex_cli("study --quiet " + study + " --out " + dir).code == 2);
  CHECK(swarmex_cli("study --quiet " + study + " --threads 100000 --out " + dir + "/t.h5").code == 2);
}
