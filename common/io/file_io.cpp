#include "io/file_io.hpp"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>

namespace ldst::io {
namespace {

struct FileCloser {
  void operator()(std::FILE* file) const { std::fclose(file); }
};
using FilePtr = std::unique_ptr<std::FILE, FileCloser>;

std::string ErrnoText(int error) { return std::strerror(error); }

/// A temporary name next to `path`, unique within the process and across processes.
std::string TemporaryPathFor(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  return path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
}

}  // namespace

Result<std::string> ReadTextFile(const std::string& path, std::size_t max_bytes) {
  errno = 0;
  FilePtr file(std::fopen(path.c_str(), "rb"));
  if (!file) {
    const int error = errno;
    const std::string message = "cannot open " + path + ": " + ErrnoText(error);
    if (error == ENOENT) return NotFound(message);
    return IoError(message);
  }
  std::string contents;
  char buffer[1 << 16];
  while (true) {
    const size_t count = std::fread(buffer, 1, sizeof(buffer), file.get());
    if (count > max_bytes - contents.size()) {
      return InvalidArgument(path + ": larger than " + std::to_string(max_bytes) + " bytes");
    }
    contents.append(buffer, count);
    if (count < sizeof(buffer)) break;
  }
  if (std::ferror(file.get())) {
    return IoError("cannot read " + path + ": " + ErrnoText(errno));
  }
  return contents;
}

Status WriteTextFileAtomic(const std::string& path, std::string_view contents) {
  const std::string temporary = TemporaryPathFor(path);
  errno = 0;
  FilePtr file(std::fopen(temporary.c_str(), "wb"));
  if (!file) return IoError("cannot create " + temporary + ": " + ErrnoText(errno));
  const size_t written = std::fwrite(contents.data(), 1, contents.size(), file.get());
  const bool write_failed = written != contents.size() || std::fflush(file.get()) != 0;
  const int write_error = errno;
  const bool close_failed = std::fclose(file.release()) != 0;
  if (write_failed || close_failed) {
    std::remove(temporary.c_str());
    return IoError("cannot write " + path + ": " + ErrnoText(write_failed ? write_error : errno));
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    const int error = errno;
    std::remove(temporary.c_str());
    return IoError("cannot replace " + path + ": " + ErrnoText(error));
  }
  return Status::Ok();
}

}  // namespace ldst::io
