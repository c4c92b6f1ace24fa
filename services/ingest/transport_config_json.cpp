#include "transport_config_json.hpp"

#include <fmt/format.h>

#include "config_checks.hpp"
#include "io/config_reader.hpp"

namespace ldst::ingest {

using namespace config;  // Bad, Member, Check*, Read*: the shared config checks
using io::ConfigReader;

namespace {

// The serial members read as numbers/text, checked and stored.
Status CheckSerial(const std::string& where, std::int64_t baud, const std::string& parity,
                   std::int64_t data_bits, std::int64_t stop_bits, TransportConfig* t) {
  if (t->device.empty()) return Bad(Member(where, "device"), "must not be empty");
  if (!IsSupportedBaud(static_cast<int>(baud))) {
    return Bad(Member(where, "baud"), std::to_string(baud) +
                                          " is not supported (1200, 2400, 4800, 9600, 19200, "
                                          "38400, 57600, 115200, 230400, 460800, 921600)");
  }
  t->baud = static_cast<int>(baud);
  if (parity == "none")
    t->parity = 'N';
  else if (parity == "even")
    t->parity = 'E';
  else if (parity == "odd")
    t->parity = 'O';
  else
    return Bad(Member(where, "parity"), "'" + parity + "' is not one of none, even, odd");
  LDST_RETURN_IF_ERROR(
      CheckRange(Member(where, "data_bits"), static_cast<double>(data_bits), 5, 8));
  if (stop_bits != 1 && stop_bits != 2) return Bad(Member(where, "stop_bits"), "must be 1 or 2");
  t->data_bits = static_cast<int>(data_bits);
  t->stop_bits = static_cast<int>(stop_bits);
  return Status::Ok();
}

}  // namespace

Status ReadTransport(const io::JsonValue& json, const std::string& where, TransportConfig* t) {
  if (!json.is_object()) return Bad(where, "expected an object");
  const io::JsonValue* type = json.Find("type");
  if (type == nullptr)
    return Bad(Member(where, "type"), "required member is missing (udp, tcp, serial or file)");
  if (!type->is_string())
    return Bad(Member(where, "type"), "expected a string: udp, tcp, serial or file");
  const std::string& name = type->AsString();
  ConfigReader r(json, where);
  std::string ignored;
  r.String("type", &ignored);
  std::int64_t port = t->port;
  std::int64_t baud = t->baud, data_bits = t->data_bits, stop_bits = t->stop_bits;
  std::string parity = "none";
  if (name == "udp") {
    t->type = TransportConfig::Type::kUdp;
    r.String("bind_address", &t->bind_address).Integer("port", &port);
  } else if (name == "tcp") {
    t->type = TransportConfig::Type::kTcp;
    r.String("host", &t->host)
        .Require("port")
        .Integer("port", &port)
        .Number("reconnect_initial_s", &t->reconnect_initial_s)
        .Number("reconnect_max_s", &t->reconnect_max_s);
  } else if (name == "serial") {
    t->type = TransportConfig::Type::kSerial;
    r.Require("device")
        .String("device", &t->device)
        .Integer("baud", &baud)
        .String("parity", &parity)
        .Integer("data_bits", &data_bits)
        .Integer("stop_bits", &stop_bits)
        .Number("reconnect_initial_s", &t->reconnect_initial_s)
        .Number("reconnect_max_s", &t->reconnect_max_s);
  } else if (name == "file") {
    t->type = TransportConfig::Type::kFile;
    r.Require("path")
        .String("path", &t->path)
        .Bool("follow", &t->follow)
        .Number("follow_poll_s", &t->follow_poll_s);
  } else {
    return Bad(Member(where, "type"), "'" + name + "' is not one of udp, tcp, serial, file");
  }
  LDST_RETURN_IF_ERROR(r.Finish());
  if (t->type == TransportConfig::Type::kUdp) {
    LDST_RETURN_IF_ERROR(CheckRange(Member(where, "port"), static_cast<double>(port), 0, 65535));
  }
  if (t->type == TransportConfig::Type::kTcp) {
    LDST_RETURN_IF_ERROR(CheckRange(Member(where, "port"), static_cast<double>(port), 1, 65535));
    if (t->host.empty()) return Bad(Member(where, "host"), "must not be empty");
  }
  t->port = static_cast<int>(port);
  if (t->type == TransportConfig::Type::kTcp || t->type == TransportConfig::Type::kSerial) {
    LDST_RETURN_IF_ERROR(
        CheckDurationS(Member(where, "reconnect_initial_s"), t->reconnect_initial_s));
    LDST_RETURN_IF_ERROR(CheckDurationS(Member(where, "reconnect_max_s"), t->reconnect_max_s));
    if (t->reconnect_max_s < t->reconnect_initial_s) {
      return Bad(Member(where, "reconnect_max_s"), "must be >= reconnect_initial_s");
    }
  }
  if (t->type == TransportConfig::Type::kSerial) {
    LDST_RETURN_IF_ERROR(CheckSerial(where, baud, parity, data_bits, stop_bits, t));
  }
  if (t->type == TransportConfig::Type::kFile) {
    if (t->path.empty()) return Bad(Member(where, "path"), "must not be empty");
    LDST_RETURN_IF_ERROR(CheckDurationS(Member(where, "follow_poll_s"), t->follow_poll_s));
  }
  return Status::Ok();
}

}  // namespace ldst::ingest
