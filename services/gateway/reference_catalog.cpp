#include "gateway/reference_catalog.hpp"

#include "gateway/api_util.hpp"
#include "messages/messages.hpp"

namespace ldst::gateway {

Status ReferenceCatalog::Republish() {
  std::string after;
  std::size_t published = 0;
  for (;;) {
    Result<std::vector<ReferencePointRow>> page = store_->ListReferencePoints(after, kMaxPageSize);
    if (!page.ok()) return page.status();
    for (const ReferencePointRow& row : *page) {
      if (Status s = Publish(row, false); !s.ok()) return s;
      ++published;
    }
    if (page->size() < static_cast<std::size_t>(kMaxPageSize)) break;
    after = page->back().reference_id;
  }
  logger_->Info("catalog_republished", {{"reference_points", static_cast<double>(published)}});
  return Status::Ok();
}

void ReferenceCatalog::Announce(const ReferencePointRow& row, bool deleted) {
  if (Status s = Publish(row, deleted); !s.ok()) {
    counters_->Increment("reference_points_publish_failed");
    logger_->Error("reference_point_publish_failed",
                   {{"reference_id", row.reference_id}, {"reason", s.ToString()}});
  }
}

Status ReferenceCatalog::Publish(const ReferencePointRow& row, bool deleted) {
  ReferencePoint point{row.reference_id, {row.lat_deg, row.lon_deg, row.height_m}, row.sigma_m};
  ldst_ReferencePoint sample{};
  if (Status s = msg::ReferencePointToIdl(point, deleted, &sample); !s.ok()) return s;
  if (Status s = writer_->Write(sample); !s.ok()) return s;
  if (deleted) return writer_->Dispose(sample);
  return Status::Ok();
}

}  // namespace ldst::gateway
