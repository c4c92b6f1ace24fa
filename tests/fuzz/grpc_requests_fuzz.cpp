// libFuzzer target: the bytes of an incoming ldst.v1 request. The first byte picks the request
// type (of the 17 the TrackerApi accepts), the rest goes through ParseFromArray as gRPC does, and
// a parsed request through the gateway's request checks that its handler applies
// (services/gateway/api_util.hpp, convert.hpp: names, ids, page sizes, page tokens, timestamps,
// attitude models, parameter lists).
// Properties: each check either accepts or returns an error naming the field it was given; an
// accepted name prints back to the same text; an accepted page size is in [1, kMaxPageSize];
// an accepted timestamp converts to int64 ns without overflow (UBSan); the request serializes
// and parses back to an equal message.

#include <string>
#include <string_view>
#include <vector>

#include <google/protobuf/stubs/logging.h>
#include <google/protobuf/util/field_comparator.h>
#include <google/protobuf/util/message_differencer.h>

#include "fuzz_check.hpp"
#include "gateway/api_util.hpp"
#include "gateway/convert.hpp"
#include "ldst/v1/ldst.pb.h"

namespace {

using namespace ldst;
using namespace ldst::gateway;

/// An error is an InvalidArgument whose message starts with the field's name.
void CheckError(const Status& status, std::string_view field) {
  if (status.ok()) return;
  LDST_FUZZ_CHECK(status.code() == StatusCode::kInvalidArgument, "InvalidArgument");
  LDST_FUZZ_CHECK(status.message().rfind(field, 0) == 0, "the error names the field");
}

void CheckTracker(std::string_view field, const std::string& name, bool allow_all) {
  Result<std::string> tracker = ParseTrackerName(field, name, allow_all);
  CheckError(tracker.status(), field);
  if (!tracker.ok()) return;
  if (tracker->empty()) {
    LDST_FUZZ_CHECK(allow_all && name == "trackers/-", "only trackers/- means all");
    return;
  }
  LDST_FUZZ_CHECK(CheckId("id", *tracker).ok(), "an accepted tracker id is a valid id");
  LDST_FUZZ_CHECK(TrackerName(*tracker) == name, "the name prints back");
}

void CheckChild(const std::string& name, std::string_view collection) {
  Result<ChildName> child = ParseTrackerChild("name", name, collection);
  CheckError(child.status(), "name");
  if (!child.ok()) return;
  const std::string printed = collection == "calibrations"
                                  ? CalibrationName(child->tracker, child->child)
                                  : RunName(child->tracker, child->child);
  LDST_FUZZ_CHECK(printed == name, "the name prints back");
}

void CheckReferenceName(const std::string& name) {
  Result<std::string> id = ParseReferencePointName("name", name);
  CheckError(id.status(), "name");
  if (id.ok()) LDST_FUZZ_CHECK(ReferencePointName(*id) == name, "the name prints back");
}

void CheckPage(std::int32_t page_size, const std::string& token, std::string_view kind,
               std::string_view filter, std::size_t key_count) {
  Result<int> size = PageSize(page_size);
  CheckError(size.status(), "page_size");
  if (size.ok()) LDST_FUZZ_CHECK(*size >= 1 && *size <= kMaxPageSize, "page size in range");
  Result<std::vector<std::string>> keys = DecodePageToken(token, kind, filter, key_count);
  CheckError(keys.status(), "page_token");
  if (!keys.ok()) return;
  LDST_FUZZ_CHECK(keys->empty() || keys->size() == key_count, "a token holds its key count");
  for (const std::string& key : *keys) CheckError(TokenInt(key).status(), "page_token");
}

void CheckTime(const google::protobuf::Timestamp& t) {
  if (ValidTimestamp(t)) LDST_FUZZ_CHECK(TimestampOf(NsOf(t)).seconds() == t.seconds(), "ns");
}

void CheckRun(const v1::CreateCalibrationRunRequest& r) {
  CheckTracker("parent", r.parent(), false);
  const std::optional<AttitudeModel> model = ModelFromProto(r.calibration_run().model());
  if (!model) return;
  const std::vector<std::string> elements(r.calibration_run().params().begin(),
                                          r.calibration_run().params().end());
  CheckError(ParseParamList("calibration_run.params", elements, *model).status(),
             "calibration_run.params");
  CheckTime(r.calibration_run().window().start_time());
  CheckTime(r.calibration_run().window().end_time());
}

void CheckPositions(const v1::QueryTargetPositionsRequest& r) {
  CheckTracker("tracker", r.tracker(), false);
  if (!r.target_id().empty()) CheckError(CheckId("target_id", r.target_id()), "target_id");
  CheckTime(r.start_time());
  CheckTime(r.end_time());
  CheckPage(r.page_size(), r.page_token(), "targetPositions", r.tracker(), 3);
}

template <typename Request, typename Check>
void Fuzz(std::string_view bytes, Check check) {
  Request request;
  if (!request.ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) return;
  check(request);
  Request again;
  LDST_FUZZ_CHECK(again.ParseFromString(request.SerializeAsString()), "serializes");
  // A NaN double (any payload) survives the round trip but never equals itself: compare NaN as
  // equal (regress-nan-double-round-trip: reference_point.height_m = 0xffffffffffffffff).
  google::protobuf::util::DefaultFieldComparator comparator;
  comparator.set_treat_nan_as_equal(true);
  google::protobuf::util::MessageDifferencer differencer;
  differencer.set_field_comparator(&comparator);
  LDST_FUZZ_CHECK(differencer.Compare(request, again), "same");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // ParseFromArray logs each string field that is not UTF-8 (and rejects it, as gRPC does):
  // without the log a run is faster and its output readable.
  static const bool quiet = (google::protobuf::SetLogHandler(nullptr), true);
  (void)quiet;
  if (size == 0) return 0;
  const std::string_view bytes = fuzz::AsText(data + 1, size - 1);
  switch (data[0] % 17) {
    case 0:
      Fuzz<v1::ListTrackersRequest>(bytes, [](const auto& r) {
        CheckPage(r.page_size(), r.page_token(), "trackers", "", 1);
      });
      break;
    case 1:
      Fuzz<v1::GetTrackerRequest>(bytes,
                                  [](const auto& r) { CheckTracker("name", r.name(), false); });
      break;
    case 2:
      Fuzz<v1::CreateReferencePointRequest>(bytes, [](const auto& r) {
        CheckError(CheckReferencePointId("reference_point_id", r.reference_point_id()),
                   "reference_point_id");
      });
      break;
    case 3:
      Fuzz<v1::GetReferencePointRequest>(bytes,
                                         [](const auto& r) { CheckReferenceName(r.name()); });
      break;
    case 4:
      Fuzz<v1::ListReferencePointsRequest>(bytes, [](const auto& r) {
        CheckPage(r.page_size(), r.page_token(), "referencePoints", "", 1);
      });
      break;
    case 5:
      Fuzz<v1::DeleteReferencePointRequest>(bytes,
                                            [](const auto& r) { CheckReferenceName(r.name()); });
      break;
    case 6:
      Fuzz<v1::CreateCalibrationRunRequest>(bytes, CheckRun);
      break;
    case 7:
      Fuzz<v1::GetCalibrationRunRequest>(
          bytes, [](const auto& r) { CheckChild(r.name(), "calibrationRuns"); });
      break;
    case 8:
      Fuzz<v1::ListCalibrationRunsRequest>(bytes, [](const auto& r) {
        CheckTracker("parent", r.parent(), true);
        CheckPage(r.page_size(), r.page_token(), "calibrationRuns", r.parent(), 1);
      });
      break;
    case 9:
      Fuzz<v1::WatchCalibrationRunRequest>(
          bytes, [](const auto& r) { CheckChild(r.name(), "calibrationRuns"); });
      break;
    case 10:
      Fuzz<v1::GetCalibrationRequest>(bytes,
                                      [](const auto& r) { CheckChild(r.name(), "calibrations"); });
      break;
    case 11:
      Fuzz<v1::ListCalibrationsRequest>(bytes, [](const auto& r) {
        CheckTracker("parent", r.parent(), false);
        CheckPage(r.page_size(), r.page_token(), "calibrations", r.parent(), 2);
      });
      break;
    case 12:
      Fuzz<v1::ActivateCalibrationRequest>(
          bytes, [](const auto& r) { CheckChild(r.name(), "calibrations"); });
      break;
    case 13:
      Fuzz<v1::QueryTargetPositionsRequest>(bytes, CheckPositions);
      break;
    case 14:
      Fuzz<v1::StreamTargetPositionsRequest>(bytes, [](const auto& r) {
        if (!r.tracker().empty()) CheckTracker("tracker", r.tracker(), false);
        if (!r.target_id().empty()) CheckError(CheckId("target_id", r.target_id()), "target_id");
      });
      break;
    case 16:
      Fuzz<v1::ListAuditRecordsRequest>(bytes, [](const auto& r) {
        CheckPage(r.page_size(), r.page_token(), "auditRecords", "", 1);
      });
      break;
    default:  // 15
      Fuzz<v1::ListPositionGapsRequest>(bytes, [](const auto& r) {
        CheckTracker("parent", r.parent(), true);
        CheckPage(r.page_size(), r.page_token(), "positionGaps", r.parent(), 1);
      });
      break;
  }
  return 0;
}
