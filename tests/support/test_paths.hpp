#pragma once
// The absolute paths the tests run with. Each test target defines the ones it uses in a
// generated source (ldst_test_paths() in cmake/LdstTestPaths.cmake), so the test's own sources
// hold no path and compile to the same objects in every clone and build folder. A test that
// uses a path its target does not set fails to link, naming it.

namespace ldst::test_paths {

// Binaries of this build folder ($<TARGET_FILE:...>).
extern const char* const kLdst;                // ldst (services/ldst)
extern const char* const kIngest;              // ldst-ingest
extern const char* const kPositioning;         // ldst-positioning
extern const char* const kCalibration;         // ldst-calibration
extern const char* const kGateway;             // ldst-gateway
extern const char* const kCot;                 // ldst-cot
extern const char* const kLdstctl;             // ldstctl
extern const char* const kBusProbe;            // ldst_bus_probe (tests/integration/bus)
extern const char* const kOverboundPublisher;  // overbound_publisher (tests/integration/hostile)
extern const char* const kDdssecIntruder;      // ddssec_intruder (tests/e2e/ddssec)

// Files of this source tree.
extern const char* const kSourceDir;       // the project's source folder (PROJECT_SOURCE_DIR)
extern const char* const kBusLoopbackUri;  // file:// URI of the loopback-only Cyclone DDS config

}  // namespace ldst::test_paths
