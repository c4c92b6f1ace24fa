#pragma once
// Internal to the gateway: the reference-point catalog, which the gateway owns. Create and
// Delete commit to the store, then publish on ldst/ReferencePoint (transient-local); every
// stored point is republished at start-up; a delete publishes deleted = true, then disposes the
// instance.

#include "bus/bus.hpp"
#include "gateway/store.hpp"
#include "service/counters.hpp"
#include "service/log.hpp"

namespace ldst::gateway {

class ReferenceCatalog {
 public:
  ReferenceCatalog(Store* store, bus::Writer<ldst_ReferencePoint>* writer,
                   service::Counters* counters, service::Logger* logger)
      : store_(store), writer_(writer), counters_(counters), logger_(logger) {}

  /// Publishes every stored point (start-up).
  Status Republish();
  /// Publishes a committed point (deleted: then disposes its instance). A failure is logged and
  /// counted (reference_points_publish_failed): the point is committed all the same, and
  /// republished at the next start-up.
  void Announce(const ReferencePointRow& row, bool deleted);

 private:
  Status Publish(const ReferencePointRow& row, bool deleted);

  Store* store_;
  bus::Writer<ldst_ReferencePoint>* writer_;
  service::Counters* counters_;
  service::Logger* logger_;
};

}  // namespace ldst::gateway
