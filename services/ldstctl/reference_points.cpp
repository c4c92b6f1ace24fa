// ldstctl reference-points create|get|list|delete.
#include <fmt/format.h>

#include "cli/command_line.hpp"
#include "command.hpp"
#include "io/sightings_csv.hpp"

namespace ldst::ctl {
namespace {

struct CreateFlags {
  std::string id;
  double lat_deg = 0.0, lon_deg = 0.0, height_m = 0.0, sigma_m = 0.0;
  std::string from_csv;
  bool skip_existing = false;
};

std::string PointDetail(const v1::ReferencePoint& p) {
  return RenderDetail(ReferencePointCells(p));
}

v1::CreateReferencePointRequest MakeRequest(const std::string& id, double lat_deg, double lon_deg,
                                            double height_m, double sigma_m) {
  v1::CreateReferencePointRequest request;
  request.set_reference_point_id(id);
  v1::ReferencePoint& point = *request.mutable_reference_point();
  point.set_lat_deg(lat_deg);
  point.set_lon_deg(lon_deg);
  point.set_height_m(height_m);
  point.set_sigma_m(sigma_m);
  return request;
}

// The requests of every point of --from-csv; kExitUsage (printed) when the file is bad.
int RequestsFromCsv(Session& s, const CreateFlags& f,
                    std::vector<v1::CreateReferencePointRequest>* requests) {
  if (s.Given("ID") || s.Given("--lat-deg") || s.Given("--lon-deg") || s.Given("--height-m"))
    return UsageError(
        s, InvalidArgument("--from-csv excludes ID, --lat-deg, --lon-deg and --height-m"));
  io::ReadReport report;
  Result<std::vector<ReferencePoint>> points = io::ReadReferencesCsv(f.from_csv, &report);
  if (!points.ok())
    return UsageError(s, InvalidArgument("--from-csv: " + points.status().message()));
  if (report.rows_skipped > 0) {
    for (const io::RowIssue& issue : report.issues)
      s.env.err << f.from_csv << ": " << issue.message << "\n";
    return UsageError(
        s, InvalidArgument(fmt::format("--from-csv: {} malformed row(s); nothing was created",
                                       report.rows_skipped)));
  }
  for (const ReferencePoint& p : *points)
    requests->push_back(MakeRequest(p.reference_id, p.position.lat_deg, p.position.lon_deg,
                                    p.position.height_m, p.sigma_m));
  return kExitOk;
}

// The request of the point given by ID and the flags; kExitUsage (printed) when one is missing.
int RequestFromFlags(Session& s, const CreateFlags& f,
                     std::vector<v1::CreateReferencePointRequest>* requests) {
  if (!s.Given("ID"))
    return UsageError(s, InvalidArgument("missing argument ID (or --from-csv FILE)"));
  for (const char* name : {"--lat-deg", "--lon-deg", "--height-m"})
    if (!s.Given(name)) return UsageError(s, InvalidArgument(std::string("missing flag ") + name));
  requests->push_back(MakeRequest(f.id, f.lat_deg, f.lon_deg, f.height_m, f.sigma_m));
  return kExitOk;
}

int ReferencePointsCreate(Session& s, const CreateFlags& f) {
  std::vector<v1::CreateReferencePointRequest> requests;
  const int prepared =
      s.Given("--from-csv") ? RequestsFromCsv(s, f, &requests) : RequestFromFlags(s, f, &requests);
  if (prepared != kExitOk) return prepared;
  v1::ListReferencePointsResponse created;  // to print the created points as a list
  int exit_code = kExitOk;
  for (const v1::CreateReferencePointRequest& request : requests) {
    grpc::ClientContext context;
    PrepareCall(context, s, s.deadline);
    v1::ReferencePoint point;
    grpc::Status st = s.stub->CreateReferencePoint(&context, request, &point);
    if (st.error_code() == grpc::StatusCode::ALREADY_EXISTS && f.skip_existing) {
      s.env.err << "exists already, skipped: " << request.reference_point_id() << "\n";
      continue;
    }
    if (!st.ok()) {
      exit_code = ReportGrpcError(s.env.err, static_cast<int>(st.error_code()),
                                  request.reference_point_id() + ": " + st.error_message());
      break;
    }
    *created.add_reference_points() = point;
  }
  if (requests.size() == 1 && created.reference_points_size() == 1)
    PrintOne(s, created.reference_points(0), ReferencePointCells, PointDetail);
  else if (created.reference_points_size() > 0 || exit_code == kExitOk)
    PrintList(s, created, created.reference_points(), "", ReferencePointCells);
  return exit_code;
}

int ReferencePointsDelete(Session& s, const std::string& id) {
  v1::DeleteReferencePointRequest request;
  request.set_name(ReferencePointName(id));
  v1::DeleteReferencePointResponse response;
  if (int code = Call(s, &Stub::DeleteReferencePoint, request, &response); code != kExitOk)
    return code;
  if (s.format == Format::kJson)
    s.env.out << "{\"deleted\": \"" << request.name() << "\"}\n";
  else if (s.format == Format::kCsv)
    s.env.out << "deleted\n" << CsvLine({request.name()});
  else
    s.env.out << "deleted " << request.name() << "\n";
  return kExitOk;
}

void AddCreate(Commands& commands, CLI::App* group) {
  auto f = std::make_shared<CreateFlags>();
  CLI::App* create = commands.Verb(
      group, "create", "create a reference point (or all of a CSV: --from-csv)",
      "Creates a surveyed reference point (stored by the gateway and published to the\n"
      "DDS catalog), or every point of a references CSV with --from-csv.",
      [f](Session& s) { return ReferencePointsCreate(s, *f); });
  create->add_option("ID", f->id, "reference point id, [A-Za-z0-9_.-]{1,63} (not with --from-csv)");
  create->add_option("--lat-deg", f->lat_deg, "WGS-84 latitude, degrees")
      ->check(cli::FiniteNumber())
      ->default_str("");
  create->add_option("--lon-deg", f->lon_deg, "WGS-84 longitude, degrees")
      ->check(cli::FiniteNumber())
      ->default_str("");
  create->add_option("--height-m", f->height_m, "ellipsoidal height, metres")
      ->check(cli::FiniteNumber())
      ->default_str("");
  create->add_option("--sigma-m", f->sigma_m, "survey 1-sigma per ENU axis, metres")
      ->check(cli::FiniteNumber());
  create->add_option("--from-csv", f->from_csv,
                     "references CSV (reference_id,lat_deg,lon_deg,height_m[,sigma_m]), as "
                     "written by `ldst simulate`");
  create->add_flag("--skip-existing", f->skip_existing,
                   "with --from-csv: a point that exists already is not an error");
  create->footer(
      "examples:\n  ldstctl reference-points create R1 --lat-deg 45.001 --lon-deg 120.002 "
      "--height-m 55\n"
      "  ldstctl reference-points create --from-csv out/sim/references.csv");
}

}  // namespace

void AddReferencePointCommands(Commands& commands) {
  CLI::App* group =
      commands.Group("reference-points", "surveyed reference points: create, get, list, delete");
  AddCreate(commands, group);

  // ID (get, delete).
  auto add_id = [](CLI::App* verb, std::string* id) {
    verb->add_option("ID", *id, "reference point id or name (R1, referencePoints/R1)")->required();
  };
  auto get_id = std::make_shared<std::string>();
  add_id(commands.Verb(group, "get", "show a reference point", "Shows one reference point.",
                       [get_id](Session& s) {
                         return GetAndPrint<v1::GetReferencePointRequest, v1::ReferencePoint>(
                             s, ReferencePointName(*get_id), &Stub::GetReferencePoint,
                             ReferencePointCells, PointDetail);
                       }),
         get_id.get());

  auto paging = std::make_shared<Paging>();
  CLI::App* list = commands.Verb(
      group, "list", "list reference points",
      "Lists the reference points. --format csv writes a references CSV that\n"
      "`reference-points create --from-csv` and `ldst calibrate --references` read.",
      [paging](Session& s) {
        return ListAndPrint<v1::ListReferencePointsResponse>(
            s, v1::ListReferencePointsRequest{}, *paging, &Stub::ListReferencePoints,
            [](const auto& r) -> const auto& { return r.reference_points(); }, ReferencePointCells);
      });
  AddPagingFlags(*list, paging.get());

  auto delete_id = std::make_shared<std::string>();
  add_id(commands.Verb(
             group, "delete", "delete a reference point",
             "Deletes a reference point (the catalog publishes it deleted, then disposes it).",
             [delete_id](Session& s) { return ReferencePointsDelete(s, *delete_id); }),
         delete_id.get());
}

}  // namespace ldst::ctl
