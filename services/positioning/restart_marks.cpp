#include "restart_marks.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>

#include <fmt/format.h>
#include <sys/file.h>
#include <sys/mman.h>
#include <sys/stat.h>

namespace ldst::positioning {
namespace {

constexpr char kMagic[8] = {'L', 'D', 'S', 'T', 'P', 'M', 'K', '\0'};
constexpr std::uint32_t kVersion = 1;
// Record layout (little-endian host order; the file never leaves its host).
constexpr std::size_t kGuidAt = RestartMarks::kTrackerBytes;  // 16 bytes
constexpr std::size_t kHandledAt = kGuidAt + 16;              // u64, 0 = free slot
constexpr std::size_t kPublishedAt = kHandledAt + 8;          // u64
constexpr std::size_t kUseAt = kPublishedAt + 8;              // u64, commit number
static_assert(kUseAt + 8 <= RestartMarks::kRecordBytes);

std::uint64_t Load64(const std::uint8_t* at) {
  std::uint64_t v;
  std::memcpy(&v, at, sizeof v);
  return v;
}
// An aligned 8-byte store: a process killed at any instant leaves the old or the new value.
void Store64(std::uint8_t* at, std::uint64_t v) {
  std::atomic_signal_fence(std::memory_order_seq_cst);  // earlier stores of the record first
  reinterpret_cast<std::atomic<std::uint64_t>*>(at)->store(v, std::memory_order_relaxed);
  std::atomic_signal_fence(std::memory_order_seq_cst);
}

std::string Errno(const std::string& path, const char* what) {
  return fmt::format("state_file {}: {}: {}", path, what, std::strerror(errno));
}

}  // namespace

RestartMarks::~RestartMarks() {
  if (base_ != nullptr) ::munmap(base_, bytes_);
  if (fd_ >= 0) ::close(fd_);  // releases the lock
}

Result<std::unique_ptr<RestartMarks>> RestartMarks::Open(const std::string& path,
                                                         std::size_t capacity) {
  std::unique_ptr<RestartMarks> self(new RestartMarks());
  self->path_ = path;
  if (path.empty()) return self;
  if (capacity == 0) return InvalidArgument("state_file: capacity must be >= 1");
  self->fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0640);
  if (self->fd_ < 0) return Status(StatusCode::kUnavailable, Errno(path, "cannot open it"));
  if (::flock(self->fd_, LOCK_EX | LOCK_NB) != 0) {
    if (errno == EWOULDBLOCK) {
      return FailedPrecondition(fmt::format(
          "state_file {}: locked by another process (two ldst-positioning processes cannot share "
          "one state file: give each its own)",
          path));
    }
    return Status(StatusCode::kUnavailable, Errno(path, "flock"));
  }
  struct stat st {};
  if (::fstat(self->fd_, &st) != 0) return Status(StatusCode::kUnavailable, Errno(path, "fstat"));
  std::uint8_t header[kHeaderBytes] = {};
  if (st.st_size == 0) {  // new: the header, then zeroed (free) records
    std::memcpy(header, kMagic, sizeof kMagic);
    const std::uint32_t record = kRecordBytes;
    const std::uint64_t slots = capacity;
    std::memcpy(header + 8, &kVersion, 4);
    std::memcpy(header + 12, &record, 4);
    std::memcpy(header + 16, &slots, 8);
    const std::size_t bytes = kHeaderBytes + capacity * kRecordBytes;
    if (::ftruncate(self->fd_, static_cast<off_t>(bytes)) != 0 ||
        ::pwrite(self->fd_, header, kHeaderBytes, 0) != static_cast<ssize_t>(kHeaderBytes)) {
      const std::string why = Errno(path, "cannot write it");
      (void)::ftruncate(self->fd_, 0);
      return Status(StatusCode::kUnavailable, why);
    }
    st.st_size = static_cast<off_t>(bytes);
  } else if (::pread(self->fd_, header, kHeaderBytes, 0) != static_cast<ssize_t>(kHeaderBytes)) {
    return FailedPrecondition(fmt::format(
        "state_file {}: {} bytes, no marks header: not a positioning state file, refusing to use "
        "it (the file is left as it is)",
        path, static_cast<long long>(st.st_size)));
  }
  std::uint32_t version = 0, record = 0;
  std::uint64_t slots = 0;
  std::memcpy(&version, header + 8, 4);
  std::memcpy(&record, header + 12, 4);
  std::memcpy(&slots, header + 16, 8);
  if (std::memcmp(header, kMagic, sizeof kMagic) != 0 || version != kVersion ||
      record != kRecordBytes || slots == 0 || slots > (1u << 24) ||
      static_cast<std::uint64_t>(st.st_size) != kHeaderBytes + slots * kRecordBytes) {
    return FailedPrecondition(fmt::format(
        "state_file {}: not a positioning state file of version {} (magic, record size or "
        "length differ), refusing to use it (the file is left as it is)",
        path, kVersion));
  }
  self->capacity_ = slots;
  self->bytes_ = static_cast<std::size_t>(st.st_size);
  void* map = ::mmap(nullptr, self->bytes_, PROT_READ | PROT_WRITE, MAP_SHARED, self->fd_, 0);
  if (map == MAP_FAILED) return Status(StatusCode::kUnavailable, Errno(path, "mmap"));
  self->base_ = static_cast<std::uint8_t*>(map);
  for (std::size_t i = 0; i < self->capacity_; ++i) {
    const std::uint8_t* r = self->Slot(i);
    const std::uint64_t handled = Load64(r + kHandledAt);
    if (handled == 0) continue;
    const std::size_t length = ::strnlen(reinterpret_cast<const char*>(r), kTrackerBytes);
    if (length == 0 || length == kTrackerBytes) continue;  // no NUL: not a record we wrote
    std::string tracker(reinterpret_cast<const char*>(r), length);
    auto& mark = self->marks_[tracker];
    if (mark != nullptr && Load64(self->Slot(mark->slot) + kUseAt) >= Load64(r + kUseAt)) continue;
    mark = std::make_unique<Mark>();
    mark->tracker = std::move(tracker);
    std::memcpy(mark->writer.data(), r + kGuidAt, 16);
    mark->handled = handled;
    mark->published = Load64(r + kPublishedAt);
    mark->restored = true;
    mark->slot = i;
    self->commits_ = std::max(self->commits_, Load64(r + kUseAt));
  }
  self->restored_ = self->marks_.size();
  return self;
}

std::uint8_t* RestartMarks::Slot(std::size_t index) const {
  return base_ + kHeaderBytes + index * kRecordBytes;
}

RestartMarks::Mark* RestartMarks::Find(std::string_view tracker) {
  auto it = marks_.find(tracker);
  return it == marks_.end() ? nullptr : it->second.get();
}

RestartMarks::Mark& RestartMarks::Get(std::string_view tracker) {
  auto it = marks_.find(tracker);
  if (it != marks_.end()) return *it->second;
  auto mark = std::make_unique<Mark>();
  mark->tracker = std::string(tracker);
  return *marks_.emplace(mark->tracker, std::move(mark)).first->second;
}

RestartMarks::Verdict RestartMarks::Check(Mark& mark, const WriterGuid& writer,
                                          std::uint64_t publication, std::uint64_t sequence,
                                          std::uint64_t* missed) {
  if (missed != nullptr) *missed = 0;
  if (mark.handled == 0 || writer != mark.writer) return Verdict::kNew;
  if (sequence <= mark.handled) {
    // A replay (the mark is from before the restart, or from an earlier match of the writer);
    // within one match DDS delivers each sample once, in order: then it is the writer's own
    // duplicate, for the screen to reject.
    return mark.restored || publication != mark.publication ? Verdict::kAlreadyHandled
                                                            : Verdict::kNew;
  }
  if (mark.restored && missed != nullptr) *missed = sequence - mark.handled - 1;
  return Verdict::kNew;
}

void RestartMarks::Handled(Mark& mark, const WriterGuid& writer, std::uint64_t publication,
                           std::uint64_t sequence, bool published) {
  // A writer's duplicate or old sample (Check let it through to the screen) moves nothing back.
  if (writer == mark.writer && publication == mark.publication && sequence <= mark.handled) return;
  mark.writer = writer;
  mark.publication = publication;
  mark.handled = sequence;
  mark.restored = false;
  if (published) mark.published = sequence;
  if (base_ != nullptr && !mark.dirty) {
    mark.dirty = true;
    dirty_.push_back(&mark);
  }
}

std::uint64_t RestartMarks::LastPublished(const Mark& mark) { return mark.published; }

std::size_t RestartMarks::FreeSlot() {
  std::size_t oldest = 0;
  std::uint64_t oldest_use = UINT64_MAX;
  for (std::size_t i = 0; i < capacity_; ++i) {
    const std::uint8_t* r = Slot(i);
    if (Load64(r + kHandledAt) == 0) return i;
    if (Load64(r + kUseAt) < oldest_use) {
      oldest_use = Load64(r + kUseAt);
      oldest = i;
    }
  }
  // Full: the least recently committed tracker loses its record (it keeps its in-memory mark;
  // after a restart its replay is positioned again).
  for (auto& [tracker, mark] : marks_) {
    if (mark->slot == oldest) mark->slot = SIZE_MAX;
  }
  Store64(Slot(oldest) + kHandledAt, 0);
  return oldest;
}

void RestartMarks::Commit() {
  if (dirty_.empty()) return;
  ++commits_;
  for (Mark* mark : dirty_) {
    mark->dirty = false;
    bool fresh = mark->slot == SIZE_MAX;
    if (fresh) mark->slot = FreeSlot();
    std::uint8_t* r = Slot(mark->slot);
    if (!fresh && std::memcmp(r + kGuidAt, mark->writer.data(), 16) != 0) {
      Store64(r + kHandledAt, 0);  // another writer: the record is free while it changes
      fresh = true;
    }
    if (fresh) {
      std::memset(r, 0, kTrackerBytes);
      std::memcpy(r, mark->tracker.data(), std::min(mark->tracker.size(), kTrackerBytes - 1));
      std::memcpy(r + kGuidAt, mark->writer.data(), 16);
    }
    Store64(r + kPublishedAt, mark->published);
    Store64(r + kUseAt, commits_);
    Store64(r + kHandledAt, mark->handled);
  }
  dirty_.clear();
}

void RestartMarks::Sync() {
  if (base_ != nullptr) (void)::msync(base_, bytes_, MS_SYNC);
}

}  // namespace ldst::positioning
