#pragma once
/// CPU time and resident memory of a process from /proc (Linux): what pose_load samples of
/// the server and of itself.
#include <sys/types.h>

#include <optional>

namespace pose::load {

struct ProcessStat {
  double cpu_s = 0;   ///< user + system time so far
  double rss_mb = 0;  ///< VmRSS
};

/// The process's counters now; nullopt when it has gone (or /proc cannot be read).
std::optional<ProcessStat> readProcessStat(pid_t pid);

}  // namespace pose::load
