// ldstctl positions query|stream: stored and live target positions (table, JSON, CSV, GeoJSON).
#include "command.hpp"
#include "interrupt.hpp"
#include "options.hpp"

namespace ldst::ctl {
namespace {

struct QueryFlags {
  std::string tracker, target, start, end;
  Paging paging;
};

struct StreamFlags {
  std::string tracker, target;
  std::int32_t limit = 0;
};

int PositionsQuery(Session& s, const QueryFlags& f) {
  if (!s.Given("--tracker")) return UsageError(s, InvalidArgument("missing flag --tracker"));
  v1::QueryTargetPositionsRequest request;
  request.set_tracker(TrackerName(f.tracker));
  request.set_target_id(f.target);
  const auto now = std::chrono::system_clock::now();
  if (s.Given("--start")) {
    Result<google::protobuf::Timestamp> start = ParseTime(f.start, "--start", now);
    if (!start.ok()) return UsageError(s, start.status());
    *request.mutable_start_time() = *start;
  }
  if (s.Given("--end")) {
    Result<google::protobuf::Timestamp> end = ParseTime(f.end, "--end", now);
    if (!end.ok()) return UsageError(s, end.status());
    *request.mutable_end_time() = *end;
  }
  v1::QueryTargetPositionsResponse response;
  grpc::Status status = FetchPages(s, request, f.paging, &Stub::QueryTargetPositions, &response);
  if (!status.ok()) return ReportGrpcError(s.env.err, status);
  if (s.format == Format::kGeoJson) {
    std::vector<const v1::TargetPosition*> positions;
    for (const v1::TargetPosition& p : response.target_positions()) positions.push_back(&p);
    s.env.out << PositionsGeoJson(positions);
    NoteMorePages(s, response.next_page_token());
    return kExitOk;
  }
  PrintList(s, response, response.target_positions(), response.next_page_token(),
            TargetPositionCells);
  return kExitOk;
}

// Writes one streamed position as a line of the session's format; `first` adds the header
// (CSV, table) and fixes the table's column widths.
void PrintStreamed(Session& s, const v1::TargetPosition& position, bool first,
                   std::vector<std::size_t>* widths) {
  const std::vector<Cell> prototype = TargetPositionCells(v1::TargetPosition{});
  const std::vector<Cell> cells = TargetPositionCells(position);
  switch (s.format) {
    case Format::kJson:
      s.env.out << MessageJson(position, false) << "\n";
      break;
    case Format::kGeoJson:
      s.env.out << io::WriteJson(PositionFeature(position), 0) << "\n";
      break;
    case Format::kCsv: {
      const Rows rows = MakeRows({cells}, prototype, false);
      if (first) s.env.out << CsvLine(rows.columns);
      s.env.out << CsvLine(rows.cells[0]);
      break;
    }
    case Format::kTable: {
      Rows rows = MakeRows({cells}, prototype, true);
      if (first) {
        for (std::size_t i = 0; i < rows.columns.size(); ++i) {
          widths->push_back(std::max(rows.columns[i].size(), rows.cells[0][i].size()));
          for (char& c : rows.columns[i]) c = static_cast<char>(c >= 'a' && c <= 'z' ? c - 32 : c);
        }
        s.env.out << RenderTableLine(rows.columns, *widths);
      }
      s.env.out << RenderTableLine(rows.cells[0], *widths);
      break;
    }
  }
  s.env.out.flush();
}

int PositionsStream(Session& s, const StreamFlags& f) {
  v1::StreamTargetPositionsRequest request;
  if (!f.tracker.empty()) request.set_tracker(TrackerName(f.tracker));
  request.set_target_id(f.target);
  grpc::ClientContext context;
  PrepareCall(context, s, s.stream_deadline);
  CancelOnInterrupt cancel_on_interrupt(context);
  std::unique_ptr<grpc::ClientReader<v1::TargetPosition>> reader =
      s.stub->StreamTargetPositions(&context, request);
  std::vector<std::size_t> widths;
  long received = 0;
  v1::TargetPosition position;
  while (reader->Read(&position)) {
    PrintStreamed(s, position, received == 0, &widths);
    if (++received == f.limit) {
      context.TryCancel();
      break;
    }
  }
  const grpc::Status status = reader->Finish();
  if (f.limit > 0 && received == f.limit) return kExitOk;
  if (Interrupted()) return kExitInterrupted;
  if (!status.ok()) return ReportGrpcError(s.env.err, status);
  return kExitOk;
}

}  // namespace

void AddPositionCommands(Commands& commands) {
  CLI::App* group = commands.Group("positions", "target positions: query (stored), stream (live)");

  auto query = std::make_shared<QueryFlags>();
  CLI::App* query_verb = commands.Verb(
      group, "query", "stored target positions (table, json, csv, geojson)",
      "Stored target positions of a tracker, oldest first. --format geojson writes a\n"
      "FeatureCollection of Points [lon_deg, lat_deg, height_m].",
      [query](Session& s) { return PositionsQuery(s, *query); }, kPositionFormats);
  query_verb->add_option("--tracker", query->tracker, "tracker id or name (required)");
  query_verb->add_option("--target", query->target, "only this target id");
  query_verb->add_option("--start", query->start,
                         "from this time, inclusive (RFC 3339, now, now-10m)");
  query_verb->add_option("--end", query->end,
                         "to this time, exclusive (default: now; a simulated session played "
                         "faster than real time has stamps ahead of the clock: use now+1d)");
  AddPagingFlags(*query_verb, &query->paging);

  auto stream = std::make_shared<StreamFlags>();
  CLI::App* stream_verb = commands.Verb(
      group, "stream", "live target positions",
      "Live target positions as they are computed, until --limit, --deadline or Ctrl-C.\n"
      "One line per position: a table row, a CSV row (after one header), a JSON object\n"
      "(JSON Lines) or a GeoJSON Feature (newline-delimited).",
      [stream](Session& s) { return PositionsStream(s, *stream); }, kPositionFormats);
  stream_verb->add_option("--tracker", stream->tracker,
                          "tracker id or name; empty = every tracker");
  stream_verb->add_option("--target", stream->target, "only this target id");
  stream_verb
      ->add_option("--limit", stream->limit,
                   "stop after this many positions (0 = no limit); exits 0")
      ->check(CLI::Range(0, 2147483647));
}

}  // namespace ldst::ctl
