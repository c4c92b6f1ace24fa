/* A hostile peer's raw writer for hostile_peer_test: publishes ldst/Observation samples whose Id
 * strings exceed idl/ldst.idl's bound of 63 bytes, serialized by Cyclone from
 * overbound_observation.idl (the same type with string<255> ids), so the bound is exceeded on the
 * wire.
 *
 *   overbound_publisher DOMAIN READERS TRACKER FIRST_SEQUENCE STAMP_NS
 *
 * Waits (up to 20 s) until READERS readers matched, then writes four samples with sequences
 * FIRST_SEQUENCE.. and stamps STAMP_NS + i ms; every other field is valid for TRACKER:
 *   1. tracker_id = TRACKER padded with 'x' to 64 bytes      (one over the bound)
 *   2. tracker_id = TRACKER padded with 'x' to 255 bytes
 *   3. tracker_id = TRACKER, reference_id of 64 bytes        (a reference sighting)
 *   4. tracker_id = TRACKER, target_id of 200 bytes
 * then waits for every reader's acknowledgement and exits 0 (1 on any DDS error, 2 on bad
 * arguments). QoS as bus/qos.cpp kObservations: reliable, transient-local, keep last 1000. */
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <dds/dds.h>

#include "overbound_observation.h"

static void Pad(char* out, size_t size, const char* prefix, size_t length) {
  memset(out, 0, size);
  snprintf(out, size, "%s", prefix);
  for (size_t i = strlen(out); i < length && i + 1 < size; ++i) out[i] = 'x';
}

static int Fail(const char* what, dds_return_t rc) {
  fprintf(stderr, "overbound_publisher: %s: %s\n", what, dds_strretcode(rc));
  return 1;
}

int main(int argc, char** argv) {
  if (argc != 6) {
    fprintf(stderr, "usage: %s DOMAIN READERS TRACKER FIRST_SEQUENCE STAMP_NS\n", argv[0]);
    return 2;
  }
  const dds_domainid_t domain = (dds_domainid_t)strtoul(argv[1], NULL, 10);
  const uint32_t readers = (uint32_t)strtoul(argv[2], NULL, 10);
  const char* tracker = argv[3];
  const uint64_t first_sequence = strtoull(argv[4], NULL, 10);
  const int64_t stamp_ns = strtoll(argv[5], NULL, 10);

  const dds_entity_t participant = dds_create_participant(domain, NULL, NULL);
  if (participant < 0) return Fail("participant", participant);
  /* The descriptor without its XTypes type information: a reader then matches this writer by
   * type name ("ldst::Observation") alone, as it would a peer built without type information.
   * (With it, Cyclone 0.10.2 does not match the two types: it checks assignability, and the
   * string bounds differ.) */
  const dds_topic_descriptor_t descriptor = {
      .m_size = ldst_Observation_desc.m_size,
      .m_align = ldst_Observation_desc.m_align,
      .m_flagset = ldst_Observation_desc.m_flagset & ~DDS_TOPIC_XTYPES_METADATA,
      .m_nkeys = ldst_Observation_desc.m_nkeys,
      .m_typename = ldst_Observation_desc.m_typename,
      .m_keys = ldst_Observation_desc.m_keys,
      .m_nops = ldst_Observation_desc.m_nops,
      .m_ops = ldst_Observation_desc.m_ops,
      .m_meta = ldst_Observation_desc.m_meta,
      .type_information = {NULL, 0},
      .type_mapping = {NULL, 0},
      .restrict_data_representation = ldst_Observation_desc.restrict_data_representation};
  const dds_entity_t topic =
      dds_create_topic(participant, &descriptor, "ldst/Observation", NULL, NULL);
  if (topic < 0) return Fail("topic", topic);
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1000);
  dds_qset_durability_service(qos, 0, DDS_HISTORY_KEEP_LAST, 1000, DDS_LENGTH_UNLIMITED,
                              DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  const dds_entity_t writer = dds_create_writer(participant, topic, qos, NULL);
  dds_delete_qos(qos);
  if (writer < 0) return Fail("writer", writer);

  dds_publication_matched_status_t matched = {0};
  for (int i = 0; i < 2000 && matched.current_count < readers; ++i) {
    dds_get_publication_matched_status(writer, &matched);
    if (matched.current_count < readers) dds_sleepfor(DDS_MSECS(10));
  }
  if (matched.current_count < readers) {
    fprintf(stderr, "overbound_publisher: %" PRIu32 " of %" PRIu32 " readers matched\n",
            matched.current_count, readers);
    return 1;
  }
  /* Discovery is symmetric but not simultaneous: give the readers' side time to match us. */
  dds_sleepfor(DDS_MSECS(500));

  char tracker_64[256], tracker_255[256], id_64[256], id_200[256];
  Pad(tracker_64, sizeof tracker_64, tracker, 64);
  Pad(tracker_255, sizeof tracker_255, tracker, 255);
  Pad(id_64, sizeof id_64, "R1", 64);
  Pad(id_200, sizeof id_200, "T-hostile", 200);
  struct {
    const char* tracker_id;
    const char* reference_id;
    const char* target_id;
  } cases[] = {
      {tracker_64, "", ""}, {tracker_255, "", ""}, {tracker, id_64, ""}, {tracker, "", id_200}};
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
    ldst_Observation o;
    memset(&o, 0, sizeof o);
    snprintf(o.tracker_id, sizeof o.tracker_id, "%s", cases[i].tracker_id);
    snprintf(o.reference_id, sizeof o.reference_id, "%s", cases[i].reference_id);
    snprintf(o.target_id, sizeof o.target_id, "%s", cases[i].target_id);
    o.stamp_ns = stamp_ns + (int64_t)i * 1000000;
    o.lat_deg = 30.0;
    o.lon_deg = 120.0;
    o.height_m = 10.0;
    o.heading_rad = 0.5;
    o.pitch_rad = 0.01;
    o.roll_rad = 0.0;
    o.range_m = 1000.0;
    o.sigma_position_m = 0.02;
    o.sigma_heading_rad = 1e-4;
    o.sigma_pitch_rad = 1e-4;
    o.sigma_roll_rad = 1e-4;
    o.sigma_range_m = 0.1;
    o.sequence = first_sequence + i;
    const dds_return_t rc = dds_write(writer, &o);
    if (rc != DDS_RETCODE_OK) return Fail("write", rc);
  }
  const dds_return_t acked = dds_wait_for_acks(writer, DDS_SECS(10));
  if (acked != DDS_RETCODE_OK) return Fail("wait_for_acks", acked);
  printf("overbound_publisher: wrote %zu samples, acknowledged by %" PRIu32 " readers\n",
         sizeof cases / sizeof cases[0], matched.current_count);
  dds_delete(participant);
  return 0;
}
