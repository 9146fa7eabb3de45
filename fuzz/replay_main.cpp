// The driver of the harnesses in builds without libFuzzer (GCC): runs every seed, then
// mutates seeds at random for -max_total_time seconds, so that every build and every ctest
// run exercises the harnesses. It takes libFuzzer's command line shape (flags -name=value,
// then corpus folders or files) and ignores the flags it does not know. An input that
// crashes the harness is first written to <-artifact_prefix>crash-<n> so it can be replayed.
// Not coverage-guided: ./pose.sh fuzz runs the real libFuzzer build for that.
#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace {

std::string g_artifact_prefix = "./";
std::string g_crash_path;
const std::string* g_current = nullptr;

/// On a crash (abort, segfault, ...): the input that caused it goes to <prefix>crash, with
/// async-signal-safe calls only, then the signal takes its course.
void onCrash(int sig) {
  if (g_current != nullptr) {
    const int fd = ::open(g_crash_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      (void)!::write(fd, g_current->data(), g_current->size());
      ::close(fd);
    }
    static const char kMsg[] = "replay driver: crash; the input is in <artifact_prefix>crash\n";
    (void)!::write(2, kMsg, sizeof(kMsg) - 1);
  }
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

void runOne(const std::string& input) {
  g_current = &input;
  LLVMFuzzerTestOneInput(reinterpret_cast<const uint8_t*>(input.data()), input.size());
  g_current = nullptr;
}

std::string mutate(std::string s, const std::vector<std::string>& corpus, std::mt19937_64& rng) {
  auto pick = [&](size_t n) { return n == 0 ? size_t{0} : std::uniform_int_distribution<size_t>(0, n - 1)(rng); };
  static const uint8_t kInteresting[] = {0, 1, 0x7f, 0x80, 0xff, 0x10, 0x20, 0x40};
  const int rounds = 1 + static_cast<int>(pick(4));
  for (int r = 0; r < rounds; ++r) {
    switch (pick(8)) {
      case 0:  // flip a bit
        if (!s.empty()) s[pick(s.size())] ^= static_cast<char>(1 << pick(8));
        break;
      case 1:  // an interesting byte
        if (!s.empty()) s[pick(s.size())] = static_cast<char>(kInteresting[pick(sizeof(kInteresting))]);
        break;
      case 2:  // insert random bytes
        s.insert(pick(s.size() + 1), std::string(1 + pick(8), static_cast<char>(pick(256))));
        break;
      case 3:  // erase a range
        if (!s.empty()) {
          const size_t at = pick(s.size());
          s.erase(at, 1 + pick(std::min<size_t>(16, s.size() - at)));
        }
        break;
      case 4:  // duplicate a range
        if (!s.empty()) {
          const size_t at = pick(s.size());
          s.insert(pick(s.size() + 1), s.substr(at, 1 + pick(32)));
        }
        break;
      case 5:  // truncate
        s.resize(pick(s.size() + 1));
        break;
      case 6: {  // splice with another input
        const std::string& o = corpus[pick(corpus.size())];
        if (!o.empty()) s = s.substr(0, pick(s.size() + 1)) + o.substr(pick(o.size()));
        break;
      }
      default:  // a 32-bit value, little-endian
        if (s.size() >= 4) {
          const uint32_t v = static_cast<uint32_t>(rng());
          std::memcpy(s.data() + pick(s.size() - 3), &v, 4);
        }
    }
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 0.0;
  uint64_t seed = 1, max_runs = UINT64_MAX;
  std::vector<std::string> corpus;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* flag) { return a.substr(std::strlen(flag)); };
    if (a.rfind("-max_total_time=", 0) == 0) {
      seconds = std::stod(value("-max_total_time="));
    } else if (a.rfind("-seed=", 0) == 0) {
      seed = std::stoull(value("-seed="));
    } else if (a.rfind("-runs=", 0) == 0) {
      max_runs = std::stoull(value("-runs="));
    } else if (a.rfind("-artifact_prefix=", 0) == 0) {
      g_artifact_prefix = value("-artifact_prefix=");
    } else if (!a.empty() && a[0] == '-') {
      continue;  // a libFuzzer flag this driver does not need
    } else {
      std::vector<std::filesystem::path> files;
      if (std::filesystem::is_directory(a)) {
        for (const auto& e : std::filesystem::recursive_directory_iterator(a)) {
          if (e.is_regular_file()) files.push_back(e.path());
        }
      } else {
        files.emplace_back(a);
      }
      std::sort(files.begin(), files.end());
      for (const auto& f : files) {
        std::ifstream in(f, std::ios::binary);
        corpus.emplace_back((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      }
    }
  }
  if (corpus.empty()) corpus.emplace_back();
  g_crash_path = g_artifact_prefix + "crash";
  for (int sig : {SIGABRT, SIGSEGV, SIGBUS, SIGFPE, SIGILL}) ::signal(sig, onCrash);
  uint64_t runs = 0;
  for (const std::string& input : corpus) {
    runOne(input);
    ++runs;
  }
  std::mt19937_64 rng(seed);
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (runs < max_runs && std::chrono::steady_clock::now() < end) {
    for (int k = 0; k < 64 && runs < max_runs; ++k, ++runs) {
      runOne(mutate(corpus[std::uniform_int_distribution<size_t>(0, corpus.size() - 1)(rng)], corpus, rng));
    }
  }
  std::printf("replay driver: %llu runs (%zu seeds + mutations), no crash\n", static_cast<unsigned long long>(runs),
              corpus.size());
  return 0;
}
