#include "pose/planning/tsp/tsp_corpus.hpp"

#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>

#include "pose/core/error.hpp"
#include "pose/core/file_io.hpp"

namespace pose::planning {
namespace {

constexpr const char* kHeader = "POSE-TSP-CORPUS";
constexpr int kVersion = 1;

const char* kindName(TourKind kind) {
  switch (kind) {
    case TourKind::kClosed: return "closed";
    case TourKind::kOpenFreeEnd: return "open";
    case TourKind::kOpenFixedEnd: return "fixed";
  }
  return "closed";
}

class CorpusParser {
 public:
  CorpusParser(const std::string& text, std::string source) : in_(text), source_(std::move(source)) {}

  std::vector<TspProblem> parse() {
    std::string magic;
    int version = 0;
    skipComments();
    if (!(in_ >> magic >> version) || magic != kHeader || version != kVersion) {
      throw FormatError(source_ + ": not a " + kHeader + " " + std::to_string(kVersion) + " file");
    }
    std::vector<TspProblem> out;
    while (true) {
      skipComments();
      std::string word;
      if (!(in_ >> word)) break;
      current_ = static_cast<int>(out.size());
      if (word != "problem") fail("expected 'problem', read '" + word + "'");
      out.push_back(parseProblem());
    }
    return out;
  }

 private:
  void skipComments() {
    while (true) {
      in_ >> std::ws;
      if (in_.peek() != '#') return;
      std::string line;
      std::getline(in_, line);
    }
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw FormatError(source_ + ": problem " + std::to_string(current_) +
                      (name_.empty() ? "" : " (" + name_ + ")") + ": " + what);
  }
  template <typename T>
  T read(const char* what) {
    T v{};
    if (!(in_ >> v)) fail(std::string("cannot read ") + what);
    return v;
  }

  TspProblem parseProblem() {
    TspProblem p;
    name_.clear();
    p.name = name_ = read<std::string>("name");
    const int n = read<int>("n");
    if (n < 1) fail("n = " + std::to_string(n) + " (must be >= 1)");
    const std::string kind = read<std::string>("kind");
    if (kind == "closed") p.ends.kind = TourKind::kClosed;
    else if (kind == "open") p.ends.kind = TourKind::kOpenFreeEnd;
    else if (kind == "fixed") p.ends.kind = TourKind::kOpenFixedEnd;
    else fail("kind '" + kind + "' (closed, open or fixed)");
    p.ends.start = read<int>("start");
    p.ends.end = read<int>("end");
    p.seed = read<uint64_t>("seed");
    p.max_iterations = read<int64_t>("iterations");
    try {
      validateEnds(p.ends, n);
    } catch (const InvalidArgument& e) {
      fail(e.what());
    }
    if (read<std::string>("'warm'") != "warm") fail("expected 'warm'");
    in_ >> std::ws;
    if (in_.peek() == '-') {
      in_.get();
    } else {
      p.warm_start.resize(static_cast<size_t>(n));
      for (int& v : p.warm_start) v = read<int>("warm-start node");
    }
    std::vector<double> values(static_cast<size_t>(n) * static_cast<size_t>(n));
    for (double& v : values) v = read<double>("cost");
    p.costs = CostMatrix(n, std::move(values));
    return p;
  }

  std::istringstream in_;
  std::string source_;
  std::string name_;
  int current_ = 0;
};

}  // namespace

void writeTspCorpusHeader(std::ostream& out) { out << kHeader << ' ' << kVersion << '\n'; }

void writeTspProblem(std::ostream& out, const TspProblem& p) {
  const int n = p.costs.size();
  out << "problem " << p.name << ' ' << n << ' ' << kindName(p.ends.kind) << ' ' << p.ends.start
      << ' ' << (p.ends.kind == TourKind::kOpenFixedEnd ? p.ends.end : -1) << ' ' << p.seed << ' '
      << p.max_iterations << "\nwarm";
  if (p.warm_start.empty()) out << " -";
  for (int v : p.warm_start) out << ' ' << v;
  out << '\n';
  char buf[32];
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      std::snprintf(buf, sizeof buf, "%.7g", p.costs(i, j));
      out << (j ? " " : "") << buf;
    }
    out << '\n';
  }
}

std::vector<TspProblem> parseTspCorpus(const std::string& text, const std::string& source) {
  return CorpusParser(text, source).parse();
}

std::vector<TspProblem> readTspCorpus(const std::string& path) {
  return parseTspCorpus(readWholeFile(path, "tour corpus", kMaxTextFileBytes), path);
}

bool dumpTspProblemIfAsked(const CostMatrix& costs, const TourEnds& ends, const TspOptions& options) {
  const char* dir = std::getenv("POSE_TSP_DUMP");
  if (dir == nullptr || *dir == '\0') return false;
  static std::mutex mutex;
  static std::atomic<int64_t> counter{0};
  const std::lock_guard<std::mutex> lock(mutex);
  const std::filesystem::path path =
      std::filesystem::path(dir) / ("tsp_" + std::to_string(::getpid()) + ".txt");
  const bool fresh = !std::filesystem::exists(path);
  std::ofstream out(path, std::ios::app);
  if (!out) throw IoError("POSE_TSP_DUMP: cannot append to '" + path.string() + "'");
  if (fresh) writeTspCorpusHeader(out);
  std::ostringstream name;  // (not string +: GCC 12 warns falsely on it, -Wrestrict)
  name << 'p' << ::getpid() << '_' << counter++;
  TspProblem p{.name = name.str(), .costs = costs, .ends = ends, .seed = options.seed,
               .max_iterations = options.max_iterations, .warm_start = options.warm_start};
  writeTspProblem(out, p);
  if (!out) throw IoError("POSE_TSP_DUMP: writing '" + path.string() + "' failed");
  return true;
}

}  // namespace pose::planning
