// The CoT service's config file: reading, checking and its --help text.
#include <string>

#include <fmt/format.h>

#include "cot_service.hpp"
#include "service/config.hpp"

namespace ldst::cot {
namespace {

// Reads the array member `key` of objects, each with the members `read` knows; an element's
// error names its path ("cot.udp[1].port: ...").
template <typename Element, typename ReadElement>
Status ReadArray(service::ConfigReader& reader, const char* key, std::vector<Element>* out,
                 ReadElement read) {
  const io::JsonValue* array = reader.Child(key);
  if (array == nullptr) return Status::Ok();
  const std::string where = reader.where() + "." + key;
  if (!array->is_array()) return InvalidArgument(where + ": expected an array");
  out->clear();
  for (std::size_t i = 0; i < array->size(); ++i) {
    const io::JsonValue& item = (*array)[i];
    const std::string item_where = fmt::format("{}[{}]", where, i);
    if (!item.is_object()) return InvalidArgument(item_where + ": expected an object");
    service::ConfigReader element(item, item_where);
    Element value;
    read(element, &value);
    if (Status s = element.Finish(); !s.ok()) return s;
    out->push_back(std::move(value));
  }
  return Status::Ok();
}

Status CheckPort(std::int64_t port, const std::string& where) {
  if (port < 1 || port > 65535) return InvalidArgument(where + ".port: must be in [1, 65535]");
  return Status::Ok();
}

// CoT type and how: hierarchical tokens of letters, digits and '_' joined by '-'.
Status CheckTokens(const std::string& value, const std::string& where) {
  // Non-empty tokens: no leading, trailing or doubled '-', every other character a token one.
  // (A plain scan: std::regex trips GCC 12's -Wmaybe-uninitialized in the sanitized builds.)
  const auto token_char = [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
  };
  bool valid = !value.empty() && value.front() != '-' && value.back() != '-' &&
               value.find("--") == std::string::npos;
  for (char c : value) valid = valid && (token_char(c) || c == '-');
  if (!valid)
    return InvalidArgument(where + ": \"" + value +
                           "\" is not a CoT type (tokens of letters, digits, _ joined by -)");
  return Status::Ok();
}

}  // namespace

Status ReadCotConfig(const io::JsonValue& json, CotConfig* config) {
  service::ConfigReader reader(json, "cot");
  reader.Integer("domain", &config->domain)
      .String("log_level", &config->log_level)
      .String("process_id", &config->process_id)
      .String("site", &config->site)
      .String("target_type", &config->target_type)
      .String("tracker_type", &config->tracker_type)
      .Bool("trackers", &config->trackers)
      .Number("stale_s", &config->stale_s)
      .Integer("min_interval_ms", &config->min_interval_ms)
      .Integer("status_period_ms", &config->status_period_ms);
  if (Status s = ReadArray(reader, "udp", &config->udp,
                           [](service::ConfigReader& r, UdpEndpoint* e) {
                             r.Require("host").String("host", &e->host);
                             r.Require("port").Integer("port", &e->port);
                             r.Integer("ttl", &e->ttl);
                           });
      !s.ok())
    return s;
  if (Status s = ReadArray(reader, "tcp", &config->tcp,
                           [](service::ConfigReader& r, TcpEndpoint* e) {
                             r.Require("host").String("host", &e->host);
                             r.Require("port").Integer("port", &e->port);
                             r.Number("reconnect_initial_s", &e->reconnect_initial_s);
                             r.Number("reconnect_max_s", &e->reconnect_max_s);
                           });
      !s.ok())
    return s;
  return reader.Finish();
}

Status ValidateCotConfig(const CotConfig& c) {
  if (Status s = service::CheckDomainAndLogLevel("cot", c.domain, c.log_level); !s.ok()) return s;
  if (c.process_id.size() > 63) return InvalidArgument("cot.process_id: at most 63 bytes");
  if (!c.site.empty()) {
    if (Status s = bus::ValidateSite(c.site); !s.ok())
      return InvalidArgument("cot.site: " + s.message());
  }
  if (Status s = CheckTokens(c.target_type, "cot.target_type"); !s.ok()) return s;
  if (Status s = CheckTokens(c.tracker_type, "cot.tracker_type"); !s.ok()) return s;
  if (!(c.stale_s > 0.0 && c.stale_s <= 86400.0))
    return InvalidArgument(fmt::format("cot.stale_s: must be in (0, 86400], not {}", c.stale_s));
  if (c.min_interval_ms < 0 || c.min_interval_ms > 3'600'000)
    return InvalidArgument("cot.min_interval_ms: must be in [0, 3600000]");
  if (c.status_period_ms < 100 || c.status_period_ms > 60000)
    return InvalidArgument("cot.status_period_ms: must be in [100, 60000]");
  if (c.udp.empty() && c.tcp.empty())
    return InvalidArgument("cot: no output: give at least one of udp[], tcp[]");
  for (std::size_t i = 0; i < c.udp.size(); ++i) {
    const std::string where = fmt::format("cot.udp[{}]", i);
    if (Status s = CheckIpv4(c.udp[i].host, where + ".host"); !s.ok()) return s;
    if (Status s = CheckPort(c.udp[i].port, where); !s.ok()) return s;
    if (c.udp[i].ttl < 1 || c.udp[i].ttl > 255)
      return InvalidArgument(where + ".ttl: must be in [1, 255]");
  }
  for (std::size_t i = 0; i < c.tcp.size(); ++i) {
    const std::string where = fmt::format("cot.tcp[{}]", i);
    const TcpEndpoint& e = c.tcp[i];
    if (Status s = CheckIpv4(e.host, where + ".host"); !s.ok()) return s;
    if (Status s = CheckPort(e.port, where); !s.ok()) return s;
    if (!(e.reconnect_initial_s >= 0.01 && e.reconnect_initial_s <= 60.0))
      return InvalidArgument(where + ".reconnect_initial_s: must be in [0.01, 60]");
    if (!(e.reconnect_max_s >= e.reconnect_initial_s && e.reconnect_max_s <= 3600.0))
      return InvalidArgument(where + ".reconnect_max_s: must be in [reconnect_initial_s, 3600]");
  }
  return Status::Ok();
}

const char* CotConfigHelp() {
  return "config file (--config FILE): a JSON object; flags override it; unknown members are\n"
         "errors naming their path. At least one output (udp or tcp) is required:\n"
         "  {\n"
         "    \"domain\": 0,                 DDS domain id (as --domain)\n"
         "    \"log_level\": \"info\",         debug | info | warn | error (as --log-level)\n"
         "    \"process_id\": \"\",            ProcessStatus key; \"\" = cot@<host>/<pid>\n"
         "    \"site\": \"\",                  uid site part; \"\" = LDST_SITE, else \"default\"\n"
         "    \"target_type\": \"a-u-G\",      CoT type of target events\n"
         "    \"tracker_type\": \"a-f-G-E-S\", CoT type of the trackers' own events\n"
         "    \"trackers\": true,            also send each tracker's own position\n"
         "    \"stale_s\": 60,               stale = time + stale_s, (0, 86400]\n"
         "    \"min_interval_ms\": 1000,     per uid: events at least this far apart in their\n"
         "                                 time (the sighting's stamp); 0 = every one\n"
         "    \"status_period_ms\": 1000,    ProcessStatus heartbeat period, 100..60000\n"
         "    \"udp\": [{\"host\": \"239.2.3.1\", \"port\": 6969, \"ttl\": 1}],\n"
         "                                 datagrams, one event each; IPv4 unicast or\n"
         "                                 multicast (ttl: multicast hops, 1..255)\n"
         "    \"tcp\": [{\"host\": \"127.0.0.1\", \"port\": 8087,\n"
         "             \"reconnect_initial_s\": 0.2, \"reconnect_max_s\": 5}]\n"
         "                                 a TAK server's plain CoT input; reconnects with a\n"
         "                                 delay doubling from initial to max\n"
         "  }\n"
         "counters: positions_in, observations_in, cot_events (made), cot_rate_limited,\n"
         "  cot_invalid (positions not writable as CoT), cot_events_sent_udp,\n"
         "  cot_send_errors_udp, cot_events_sent_tcp, cot_tcp_dropped (not connected or buffer\n"
         "  full), cot_tcp_connects, cot_tcp_disconnects, cot_tcp_connect_failures,\n"
         "  cot_rate_table_resets.\n";
}

}  // namespace ldst::cot
