#pragma once
// Resident memory of the benchmark process, for the memory figures of docs/BENCHMARKS.md.
#include <fstream>
#include <string>

namespace planemap::bench {

/// VmRSS of this process [bytes], from /proc/self/status (0 where there is none).
inline double rss_bytes() {
  std::ifstream in("/proc/self/status");
  std::string key;
  while (in >> key) {
    if (key == "VmRSS:") {
      double kb = 0.0;
      in >> kb;
      return kb * 1024.0;
    }
    std::getline(in, key);
  }
  return 0.0;
}

}  // namespace planemap::bench
