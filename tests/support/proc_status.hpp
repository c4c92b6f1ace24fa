#pragma once
// What /proc says about a process the tests and benchmarks watch: its resident memory, its
// threads and its open file descriptors (-1 for what could not be read).

#include <dirent.h>

#include <fstream>
#include <string>

#include <sys/types.h>

namespace ldst::testing {

struct ProcStatus {
  long rss_kb = -1;   ///< VmRSS of /proc/<pid>/status, kB
  long threads = -1;  ///< Threads of /proc/<pid>/status
  long fds = -1;      ///< entries of /proc/<pid>/fd
};

inline ProcStatus ReadProcStatus(pid_t pid) {
  ProcStatus s;
  const std::string dir = "/proc/" + std::to_string(pid);
  std::ifstream in(dir + "/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("VmRSS:", 0) == 0) s.rss_kb = std::stol(line.substr(6));
    if (line.rfind("Threads:", 0) == 0) s.threads = std::stol(line.substr(8));
  }
  if (DIR* fd_dir = ::opendir((dir + "/fd").c_str())) {
    s.fds = 0;
    while (const dirent* e = ::readdir(fd_dir))
      if (e->d_name[0] != '.') ++s.fds;
    ::closedir(fd_dir);
  }
  return s;
}

}  // namespace ldst::testing
