#include "engine/journal.h"

#include <fcntl.h>
#include <unistd.h>
#include <xxhash.h>

#include <cstring>
#include <fstream>
#include <span>
#include <stdexcept>

namespace swarmex {
namespace {

constexpr char kMagic[] = "SWARMEX-JOURNAL 1\n";
constexpr std::uint32_t kRecordTag = 0x44524352;  // "RCRD"

// little binary writer and reader (host byte order: journals do not travel)
struct Out {
  std::string buf;
  template <class T>
  void put(T v) {
    buf.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void str(const std::string& s) {
    put<std::uint64_t>(s.size());
    buf += s;
  }
};

struct In {
  const char* p;
  const char* end;
  template <class T>
  T get() {
    if (static_cast<std::size_t>(end - p) < sizeof(T)) throw std::runtime_error("truncated");
    T v;
    std::memcpy(&v, p, sizeof v);
    p += sizeof v;
    return v;
  }
  std::string str() {
    const auto n = get<std::uint64_t>();
    if (static_cast<std::uint64_t>(end - p) < n) throw std::runtime_error("truncated");
    std::string s(p, n);
    p += n;
    return s;
  }
};

std::string encode_plan(const StudyPlan& plan) {
  Out o;
  o.str(plan.study_text);
  o.str(plan.engine_version);
  o.put(plan.study_seed);
  o.put<std::int32_t>(plan.trials);
  o.put<std::int32_t>(plan.shard.index);
  o.put<std::int32_t>(plan.shard.count);
  o.put<std::uint64_t>(plan.axis_names.size());
  for (const auto& a : plan.axis_names) o.str(a);
  o.put<std::uint64_t>(plan.configs.size());
  for (const PlannedConfig& c : plan.configs) {
    o.put<std::int32_t>(c.id);
    o.str(c.label);
    o.str(c.scenario);
    o.str(c.map_label);
    o.put<std::int32_t>(c.seconds);
    o.put<std::uint64_t>(c.settings.size());
    for (const auto& [k, v] : c.settings) {
      o.str(k);
      o.str(v);
    }
  }
  // after everything an earlier engine wrote, which it reads and ignores
  for (const PlannedConfig& c : plan.configs) o.str(c.base_dir);
  return o.buf;
}

StudyPlan decode_plan(In in) {
  StudyPlan p;
  p.study_text = in.str();
  p.engine_version = in.str();
  p.study_seed = in.get<std::uint64_t>();
  p.trials = in.get<std::int32_t>();
  p.shard.index = in.get<std::int32_t>();
  p.shard.count = in.get<std::int32_t>();
  const auto axes = in.get<std::uint64_t>();
  for (std::uint64_t a = 0; a < axes; ++a) p.axis_names.push_back(in.str());
  const auto configs = in.get<std::uint64_t>();
  for (std::uint64_t c = 0; c < configs; ++c) {
    PlannedConfig pc;
    pc.id = in.get<std::int32_t>();
    pc.label = in.str();
    pc.scenario = in.str();
    pc.map_label = in.str();
    pc.seconds = in.get<std::int32_t>();
    const auto n = in.get<std::uint64_t>();
    for (std::uint64_t s = 0; s < n; ++s) {
      std::string k = in.str();
      pc.settings.emplace_back(std::move(k), in.str());
    }
    p.configs.push_back(std::move(pc));
  }
  // (absent from journals of earlier engines: replays then resolve
  // relative map paths against the working directory)
  if (in.p != in.end) {
    for (PlannedConfig& pc : p.configs) pc.base_dir = in.str();
  }
  return p;
}

std::string encode_record(const TrialRecord& r) {
  Out o;
  const TrialSummary& s = r.summary;
  o.put(r.config);
  o.put(r.trial);
  o.put(r.seed);
  for (const SummaryReal& f : kSummaryReals) o.put(s.*f.field);
  o.put(r.wall_seconds);
  o.put<std::int32_t>(static_cast<std::int32_t>(s.stop_reason));
  const std::span<const SummaryCount> counts(kSummaryCounts);
  for (const SummaryCount& f : counts.first(kFirstLaterCount)) o.put(s.*f.field);
  o.put(s.digest);
  o.put<std::uint64_t>(r.coverage.size());
  for (double c : r.coverage) o.put(c);
  for (const SummaryCount& f : counts.subspan(kFirstLaterCount)) o.put(s.*f.field);
  return o.buf;
}

TrialRecord decode_record(In in) {
  TrialRecord r;
  TrialSummary& s = r.summary;
  r.config = in.get<std::int32_t>();
  r.trial = in.get<std::int32_t>();
  r.seed = in.get<std::uint64_t>();
  for (const SummaryReal& f : kSummaryReals) s.*f.field = in.get<double>();
  r.wall_seconds = in.get<double>();
  s.stop_reason = static_cast<StopReason>(in.get<std::int32_t>());
  const std::span<const SummaryCount> counts(kSummaryCounts);
  for (const SummaryCount& f : counts.first(kFirstLaterCount)) s.*f.field = in.get<std::int64_t>();
  s.digest = in.get<std::uint64_t>();
  const auto n = in.get<std::uint64_t>();
  if (n > 100000000) throw std::runtime_error("bad record");
  r.coverage.resize(n);
  for (auto& c : r.coverage) c = in.get<double>();
  // (absent from records of earlier builds: each missing one reads 0)
  for (const SummaryCount& f : counts.subspan(kFirstLaterCount)) {
    if (in.p == in.end) break;
    s.*f.field = in.get<std::int64_t>();
  }
  return r;
}

void write_all(int fd, const std::string& bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n <= 0) throw std::runtime_error("cannot write the study journal");
    done += static_cast<std::size_t>(n);
  }
}

// tag, length, checksum, payload
std::string frame(const std::string& payload) {
  Out o;
  o.put(kRecordTag);
  o.put<std::uint32_t>(static_cast<std::uint32_t>(payload.size()));
  o.put<std::uint64_t>(XXH3_64bits(payload.data(), payload.size()));
  return o.buf + payload;
}

}  // namespace

Journal Journal::create(const std::string& path, const StudyPlan& plan) {
  // written whole under another name, then renamed: a journal is never empty
  const std::string temp = path + ".new";
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error("cannot create " + path);
  Journal j(fd);
  write_all(fd, std::string(kMagic) + frame(encode_plan(plan)));
  if (::fsync(fd) != 0 || ::rename(temp.c_str(), path.c_str()) != 0) {
    throw std::runtime_error("cannot create " + path);
  }
  return j;
}

Journal Journal::reopen(const std::string& path, std::uint64_t valid_bytes) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error("cannot open " + path);
  Journal j(fd);
  if (::ftruncate(fd, static_cast<off_t>(valid_bytes)) != 0 ||
      ::lseek(fd, 0, SEEK_END) < 0) {
    throw std::runtime_error("cannot reopen " + path);
  }
  return j;
}

Journal::~Journal() {
  if (fd_ >= 0) ::close(fd_);
}

void Journal::append(const TrialRecord& record) { write_all(fd_, frame(encode_record(record))); }

void Journal::sync() {
  if (::fdatasync(fd_) != 0) throw std::runtime_error("cannot write the study journal to the disk");
}

std::optional<JournalContents> read_journal(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return std::nullopt;
  const std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  const std::size_t magic = sizeof kMagic - 1;
  if (bytes.compare(0, magic, kMagic) != 0) throw std::runtime_error(path + " is not a swarmex journal");
  JournalContents out;
  std::size_t pos = magic;
  bool have_plan = false;
  // each frame: tag, length, checksum, payload; stop at the first torn one
  while (pos + 16 <= bytes.size()) {
    In head{bytes.data() + pos, bytes.data() + pos + 16};
    const auto tag = head.get<std::uint32_t>();
    const auto len = head.get<std::uint32_t>();
    const auto sum = head.get<std::uint64_t>();
    if (tag != kRecordTag || pos + 16 + len > bytes.size()) break;
    const char* payload = bytes.data() + pos + 16;
    if (XXH3_64bits(payload, len) != sum) break;
    In in{payload, payload + len};
    if (!have_plan) {
      out.plan = decode_plan(in);
      have_plan = true;
    } else {
      out.records.push_back(decode_record(in));
    }
    pos += 16 + len;
    out.valid_bytes = pos;
  }
  if (!have_plan) throw std::runtime_error(path + ": the journal's plan is damaged");
  return out;
}

}  // namespace swarmex
