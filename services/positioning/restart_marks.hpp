#pragma once
// RestartMarks: what ldst-positioning has already handled of each tracker's Observation stream,
// so that the replay window it receives when it (re)joins (its Observation reader is a replay
// reader, bus/qos.hpp) is positioned from where it stopped: each observation once, none twice.
//
// The mark of a tracker is the writer (GUID of the ingest writer, stable while that ingest runs)
// and the sequence of the newest observation of that writer the service handled (positioned, or
// skipped as a reference sighting), and the observation_sequence of the last TargetPosition it
// published for the tracker (the position chain, TargetPosition.previous_observation_sequence,
// goes on across a restart). Check() tells, for a taken observation:
//   kNew            a writer other than the mark's (a new ingest session: its sequence restarted),
//                   or a sequence above the mark, or one at or below it from the very match
//                   (publication handle) that the mark was made from: position it (the last
//                   kind is a duplicate or an old sample of a live writer: the screen rejects
//                   it, field "sequence");
//   kAlreadyHandled same writer, sequence <= the mark, and the mark was read from the file (the
//                   window after a restart) or made from another match of that writer (it
//                   matched again: its window replayed): skip it.
// The first kNew of a tracker whose mark was read from the file, from the same writer, tells
// how many sequence numbers lie between: `missed` > 0 = observations the window no longer held
// (the outage was longer than the window), or rejected / lost upstream before the restart.
//
// File (state_file): a fixed-size file of kRecordBytes records after a header, mapped shared;
// a record is written in place (Commit, after the positions were sent), the 8-byte handled
// sequence last: a record whose handled sequence is 0 is free, so a process killed in the
// middle of a record's first write leaves a free slot, never a wrong mark. A kill at any
// instant loses nothing the kernel holds (MAP_SHARED pages); a host crash may lose the marks
// the kernel had not written back (then those observations are positioned again). One process
// per file: it is locked (flock) while open; a second process gets FailedPrecondition.
// A file that is not a marks file (magic, version, size) is refused, left as it is.
//
// Without a file (path ""), the marks live in memory only (the re-match dedupe still works).
// Not thread-safe: the service loop owns it.

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "base/result.hpp"

namespace ldst::positioning {

using WriterGuid = std::array<std::uint8_t, 16>;

class RestartMarks {
 public:
  static constexpr std::size_t kHeaderBytes = 64;
  static constexpr std::size_t kRecordBytes = 128;
  static constexpr std::size_t kTrackerBytes = 64;  ///< Id: 63 bytes and a NUL

  /// Opens (creates) `path` with room for `capacity` trackers (a new file; an existing one keeps
  /// its own). "" = no file. Errors name the file.
  static Result<std::unique_ptr<RestartMarks>> Open(const std::string& path, std::size_t capacity);
  ~RestartMarks();
  RestartMarks(const RestartMarks&) = delete;
  RestartMarks& operator=(const RestartMarks&) = delete;

  enum class Verdict { kNew, kAlreadyHandled };
  struct Mark;  ///< one tracker's

  /// The tracker's mark (null when it has none; never creates one).
  Mark* Find(std::string_view tracker);
  /// The tracker's mark, created empty when it has none.
  Mark& Get(std::string_view tracker);

  /// What to do with an observation of `mark`'s tracker from `writer` with `sequence`;
  /// `missed` (when not null) gets the gap after a restored mark (see above), else 0.
  /// `publication`: the sample's publication handle (which match of the writer).
  static Verdict Check(Mark& mark, const WriterGuid& writer, std::uint64_t publication,
                       std::uint64_t sequence, std::uint64_t* missed);
  /// Notes that the observation was handled (after Check said kNew); `published`: a position
  /// of it is being published (its sequence becomes the chain's last).
  void Handled(Mark& mark, const WriterGuid& writer, std::uint64_t publication,
               std::uint64_t sequence, bool published);
  /// The observation_sequence of the tracker's last published position (0 = none).
  static std::uint64_t LastPublished(const Mark& mark);
  /// Writes the marks noted since the last Commit into the file (call after the positions of
  /// those observations were sent: a kill before it re-positions them, never loses them).
  void Commit();
  /// Flushes the file to disk (msync); on a clean stop.
  void Sync();

  std::size_t restored() const { return restored_; }  ///< marks read from the file
  std::size_t trackers() const { return marks_.size(); }
  bool persistent() const { return base_ != nullptr; }
  const std::string& path() const { return path_; }

 private:
  RestartMarks() = default;
  std::uint8_t* Slot(std::size_t index) const;
  std::size_t FreeSlot();

  std::string path_;
  int fd_ = -1;
  std::uint8_t* base_ = nullptr;  ///< the mapping (null: no file)
  std::size_t bytes_ = 0;
  std::size_t capacity_ = 0;
  std::size_t restored_ = 0;
  std::uint64_t commits_ = 0;
  struct Hash {
    using is_transparent = void;
    std::size_t operator()(std::string_view s) const { return std::hash<std::string_view>{}(s); }
  };
  std::unordered_map<std::string, std::unique_ptr<Mark>, Hash, std::equal_to<>> marks_;
  std::vector<Mark*> dirty_;
};

struct RestartMarks::Mark {
  std::string tracker;
  WriterGuid writer{};
  std::uint64_t handled = 0;      ///< newest sequence of `writer` handled (0 = none)
  std::uint64_t published = 0;    ///< observation_sequence of the last position published
  std::uint64_t publication = 0;  ///< the match `handled` came from (0: restored; not in the file)
  bool restored = false;          ///< read from the file, no new observation of `writer` since
  bool dirty = false;             ///< changed since the last Commit
  std::size_t slot = SIZE_MAX;    ///< record index in the file (SIZE_MAX: none yet)
};

}  // namespace ldst::positioning
