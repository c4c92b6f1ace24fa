#include "gateway/request_writer.hpp"

#include <fmt/format.h>

namespace ldst::gateway {

Status RequestWriter::Write(const ldst_CalibrationRequest& sample) {
  std::lock_guard<std::mutex> lock(mutex_);
  return writer_->Write(sample);
}

Status RequestWriter::CheckService() const {
  Result<std::uint32_t> matched = writer_->MatchedReaders();
  if (!matched.ok()) return matched.status();
  if (*matched == 0)
    return {StatusCode::kUnavailable,
            fmt::format("no calibration service is reading ldst/CalibrationRequest on DDS domain "
                        "{} (is ldst-calibration running?)",
                        domain_)};
  return Status::Ok();
}

bool RequestWriter::NewMatch(std::uint32_t* current) {
  dds_publication_matched_status_t status{};
  if (dds_get_publication_matched_status(writer_->handle(), &status) != DDS_RETCODE_OK ||
      status.total_count <= matched_total_)
    return false;
  matched_total_ = status.total_count;
  *current = status.current_count;
  return true;
}

}  // namespace ldst::gateway
