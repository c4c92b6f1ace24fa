// ldst-cot's config file: members, errors naming their path, range checks.
#include <string>

#include <gtest/gtest.h>

#include "cot_service.hpp"

namespace ldst::cot {
namespace {

/// The error of reading then validating `text` ("" when accepted); `config` gets the result.
std::string Check(const std::string& text, CotConfig* config = nullptr) {
  CotConfig local;
  CotConfig* c = config != nullptr ? config : &local;
  Result<io::JsonValue> json = io::ParseJson(text);
  if (!json.ok()) return json.status().message();
  if (Status s = ReadCotConfig(*json, c); !s.ok()) return s.message();
  if (Status s = ValidateCotConfig(*c); !s.ok()) return s.message();
  return "";
}

TEST(CotConfig, ReadsEveryMember) {
  CotConfig c;
  ASSERT_EQ(Check(R"({"domain": 3, "log_level": "debug", "process_id": "cot-1", "site": "north",
    "target_type": "a-h-G", "tracker_type": "a-f-G-U-C", "trackers": false, "stale_s": 5,
    "min_interval_ms": 0, "status_period_ms": 500,
    "udp": [{"host": "239.2.3.1", "port": 6969, "ttl": 2}],
    "tcp": [{"host": "127.0.0.1", "port": 8087, "reconnect_initial_s": 0.5,
             "reconnect_max_s": 10}]})",
                  &c),
            "");
  EXPECT_EQ(c.domain, 3);
  EXPECT_EQ(c.site, "north");
  EXPECT_EQ(c.target_type, "a-h-G");
  EXPECT_EQ(c.tracker_type, "a-f-G-U-C");
  EXPECT_FALSE(c.trackers);
  EXPECT_EQ(c.stale_s, 5);
  EXPECT_EQ(c.min_interval_ms, 0);
  ASSERT_EQ(c.udp.size(), 1u);
  EXPECT_EQ(c.udp[0].host, "239.2.3.1");
  EXPECT_EQ(c.udp[0].ttl, 2);
  ASSERT_EQ(c.tcp.size(), 1u);
  EXPECT_EQ(c.tcp[0].port, 8087);
  EXPECT_EQ(c.tcp[0].reconnect_max_s, 10);
}

TEST(CotConfig, ErrorsNameTheMember) {
  const std::string tcp = R"("tcp": [{"host": "127.0.0.1", "port": 8087}])";
  EXPECT_EQ(Check("{}"), "cot: no output: give at least one of udp[], tcp[]");
  EXPECT_EQ(Check(R"({"bogus": 1, )" + tcp + "}"), "cot.bogus: unknown member");
  EXPECT_EQ(Check(R"({"udp": [{"host": "127.0.0.1", "port": 1, "prot": 2}]})"),
            "cot.udp[0].prot: unknown member");
  EXPECT_NE(Check(R"({"tcp": [{"host": "127.0.0.1"}]})").find("cot.tcp[0]"), std::string::npos);
  EXPECT_EQ(Check(R"({"tcp": [{"host": "tak.example", "port": 8087}]})"),
            "cot.tcp[0].host: \"tak.example\" is not an IPv4 address (a.b.c.d)");
  EXPECT_EQ(Check(R"({"udp": [{"host": "127.0.0.1", "port": 70000}]})"),
            "cot.udp[0].port: must be in [1, 65535]");
  EXPECT_EQ(Check(R"({"udp": [{"host": "239.2.3.1", "port": 6969, "ttl": 0}]})"),
            "cot.udp[0].ttl: must be in [1, 255]");
  EXPECT_NE(Check(R"({"target_type": "a u G", )" + tcp + "}").find("cot.target_type"),
            std::string::npos);
  EXPECT_NE(Check(R"({"stale_s": 0, )" + tcp + "}").find("cot.stale_s"), std::string::npos);
  EXPECT_NE(Check(R"({"min_interval_ms": -1, )" + tcp + "}").find("cot.min_interval_ms"),
            std::string::npos);
  EXPECT_NE(Check(R"({"tcp": [{"host": "127.0.0.1", "port": 8087, "reconnect_initial_s": 2,
    "reconnect_max_s": 1}]})")
                .find("cot.tcp[0].reconnect_max_s"),
            std::string::npos);
  EXPECT_EQ(Check(R"({"udp": {}})"), "cot.udp: expected an array");
}

}  // namespace
}  // namespace ldst::cot
