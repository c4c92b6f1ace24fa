#pragma once
// Whole-file text I/O with errors as values.

#include <cstddef>
#include <limits>
#include <string>
#include <string_view>

#include "base/result.hpp"

namespace ldst::io {

/// The bytes of the file at `path`. NotFound when it does not exist, IoError when it cannot be
/// read (permissions, a directory, a read error); InvalidArgument when it holds more than
/// `max_bytes` (a path such as /dev/zero then fails instead of filling the memory); the message
/// names the path.
Result<std::string> ReadTextFile(const std::string& path,
                                 std::size_t max_bytes = std::numeric_limits<std::size_t>::max());

/// Replaces the file at `path` with `contents`: writes a temporary file next to it, then renames
/// it over `path`, so readers see either the old or the new file, never a half-written one.
/// IoError (naming the path) when the directory is not writable or the write fails.
Status WriteTextFileAtomic(const std::string& path, std::string_view contents);

}  // namespace ldst::io
