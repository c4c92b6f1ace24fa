#!/usr/bin/env bash
# deploy/security/make-pki.sh: the DDS Security PKI of a secured lds-tracker deployment (openssl).
#
# Makes in OUTDIR:
#   identity_ca.pem, permissions_ca.pem   the two CA certificates (self-signed, EC P-256)
#   private/{identity,permissions}_ca.key their private keys (mode 600; keep them off the hosts)
#   governance.xml, governance.p7s        the domain rules, S/MIME-signed by the permissions CA
#   <identity>/cert.pem, <identity>/key.pem        the identity's certificate (identity CA) + key
#   <identity>/permissions.xml, permissions.p7s    what it may publish and subscribe (signed)
# for the identities
#   ingest-<TRACKER> (one per --tracker)  publishes Observation, PoseSample, RangeSample in its
#                                         tracker's partition only; ReferencePoint (its
#                                         simulator) and ProcessStatus in the site's
#   positioning                           Observation, CalibrationParameters -> TargetPosition
#   calibration                           the only publisher of CalibrationParameters
#   gateway                               publishes ReferencePoint, CalibrationRequest; reads all
#   probe                                 reads ProcessStatus, publishes nothing but its own status
#   bench                                 tests/bench/bus_bench (publishes Observation in the
#                                         site's partition, unbound to a tracker) and ddsperf's
#                                         DDSPerf* topics
# Permissions are per topic and partition. The site's partition is the default partition ("" =
# no LDST_SITE) or, with --site S, S. Tracker T's partition is "S.trk.T" ("trk.T" without a
# site; common/bus/tracker_partition.hpp): only ingest-T may publish Observation, PoseSample and
# RangeSample there, and nobody but bench in the site's partition. Their readers are granted
# the site's partition and the pattern "S.trk.*" (every tracker's). The services accept an
# Observation only when its tracker_id is its writer's partition's tracker, so ingest-T1 cannot
# send T2's sightings (README "### DDS").
#
# usage: deploy/security/make-pki.sh OUTDIR [--tracker ID]... [--site S] [--days N]
#            [--domains MIN-MAX] [--data-protection KIND] [--metadata-protection KIND]
#   --tracker ID   an ingest identity for tracker ID (repeatable; default: tracker-1)
#   --site S       the DDS partition (LDST_SITE) the permissions grant; default: none ("")
#   --days N       validity of certificates and permissions (default 365)
#   --domains A-B  DDS domain ids governed and granted (default 0-230: the most Cyclone 0.10
#                  parses)
#   --data-protection KIND      governance data_protection_kind of every topic: ENCRYPT (default),
#                               SIGN or NONE
#   --metadata-protection KIND  metadata_protection_kind (RTPS submessages): SIGN (default),
#                               ENCRYPT, SIGN_WITH_ORIGIN_AUTHENTICATION, ... or NONE
# Exit 0 on success, 1 when openssl fails, 2 on bad usage. Existing files in OUTDIR are replaced.
set -euo pipefail

usage() {
  awk 'NR > 1 && /^set -euo/ { exit } NR > 1' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//' >&2
  exit 2
}

out="${1:-}"
[[ -n "${out}" && "${out}" != -* ]] || usage
shift
trackers=()
site=""
days=365
domains="0-230"
data_protection=ENCRYPT
metadata_protection=SIGN
while [[ $# -gt 0 ]]; do
  case "$1" in
    --tracker) trackers+=("${2:?--tracker needs an id}"); shift 2 ;;
    --site) site="${2?--site needs a name}"; shift 2 ;;
    --days) days="${2:?--days needs a number}"; shift 2 ;;
    --domains) domains="${2:?--domains needs MIN-MAX}"; shift 2 ;;
    --data-protection) data_protection="${2:?--data-protection needs a kind}"; shift 2 ;;
    --metadata-protection) metadata_protection="${2:?--metadata-protection needs a kind}"; shift 2 ;;
    -h|--help) usage ;;
    *) echo "make-pki.sh: unknown argument '$1'" >&2; usage ;;
  esac
done
[[ ${#trackers[@]} -gt 0 ]] || trackers=(tracker-1)
for t in "${trackers[@]}"; do
  [[ "${t}" =~ ^[A-Za-z0-9._-]+$ ]] || { echo "make-pki.sh: tracker '${t}' is not [A-Za-z0-9._-]+" >&2; exit 2; }
done
for t in "${trackers[@]}"; do
  [[ ${#t} -le 63 ]] || { echo "make-pki.sh: tracker '${t}' is longer than 63 bytes" >&2; exit 2; }
done
[[ -z "${site}" || "${site}" =~ ^[A-Za-z0-9._-]+$ ]] || { echo "make-pki.sh: site '${site}' is not [A-Za-z0-9._-]+" >&2; exit 2; }
[[ ".${site}." != *.trk.* ]] || { echo "make-pki.sh: site '${site}' has the element 'trk' (reserved for tracker partitions)" >&2; exit 2; }
[[ "${days}" =~ ^[0-9]+$ && "${days}" -gt 0 ]] || { echo "make-pki.sh: --days '${days}' is not a positive number" >&2; exit 2; }
[[ "${domains}" =~ ^([0-9]+)-([0-9]+)$ ]] || { echo "make-pki.sh: --domains '${domains}' is not MIN-MAX" >&2; exit 2; }
domain_min="${BASH_REMATCH[1]}"
domain_max="${BASH_REMATCH[2]}"
[[ "${data_protection}" =~ ^(NONE|SIGN|ENCRYPT)$ ]] || { echo "make-pki.sh: --data-protection '${data_protection}' is not NONE, SIGN or ENCRYPT" >&2; exit 2; }
[[ "${metadata_protection}" =~ ^(NONE|SIGN|ENCRYPT)(_WITH_ORIGIN_AUTHENTICATION)?$ ]] || { echo "make-pki.sh: --metadata-protection '${metadata_protection}' is not a protection kind" >&2; exit 2; }
command -v openssl >/dev/null || { echo "make-pki.sh: openssl not found (apt-get install openssl)" >&2; exit 1; }

mkdir -p "${out}/private"
chmod 700 "${out}/private"
org="O=lds-tracker"

# new_key FILE: an EC P-256 private key, readable by its owner only.
new_key() {
  (umask 077 && openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$1" 2>/dev/null)
}

# make_ca NAME CN: a self-signed CA certificate NAME.pem with its key in private/NAME.key. It may
# also sign S/MIME documents directly (digitalSignature): the permissions CA signs governance and
# permissions itself, and OpenSSL's S/MIME verification refuses a signer without that usage.
make_ca() {
  new_key "${out}/private/$1.key"
  openssl req -x509 -new -key "${out}/private/$1.key" -out "${out}/$1.pem" -days "${days}" \
    -subj "/${org}/CN=$2" -addext "basicConstraints=critical,CA:TRUE" \
    -addext "keyUsage=critical,keyCertSign,cRLSign,digitalSignature" 2>/dev/null
}

# sign_document XML P7S: S/MIME-signs XML with the permissions CA (what Cyclone checks).
sign_document() {
  openssl smime -sign -in "$1" -text -out "$2" -signer "${out}/permissions_ca.pem" \
    -inkey "${out}/private/permissions_ca.key"
}

# The grant's time window (UTC, the format the DDS Security permissions schema requires).
not_before="$(date -u -d '-1 day' +%Y-%m-%dT%H:%M:%S)"
not_after="$(date -u -d "+${days} days" +%Y-%m-%dT%H:%M:%S)"

# The prefix of every tracker partition of the site: "S.trk." or "trk.".
trk_prefix="${site:+${site}.}trk."

# partition_name WORD: site -> the site's partition (the default partition "" without --site);
# trackers -> the pattern of every tracker's ("S.trk.*"); trk=T -> tracker T's ("S.trk.T");
# any -> "*" (every partition).
partition_name() {
  case "$1" in
    site) printf '%s' "${site}" ;;
    trackers) printf '%s*' "${trk_prefix}" ;;
    trk=*) printf '%s%s' "${trk_prefix}" "${1#trk=}" ;;
    any) printf '*' ;;
    *) echo "make-pki.sh: internal error: partition word '$1'" >&2; exit 1 ;;
  esac
}

# rule "KIND PARTITIONS TOPIC...": a <publish> or <subscribe> rule granting the topics in the
# partitions (comma-separated partition_name words). Cyclone 0.10 grants nothing without a
# <partitions> element.
rule() {
  local kind parts topics_text topic part
  local -a words topics
  read -r kind parts topics_text <<<"$1"
  read -r -a topics <<<"${topics_text}"
  IFS=',' read -r -a words <<<"${parts}"
  printf '        <%s>\n          <topics>\n' "${kind}"
  for topic in "${topics[@]}"; do printf '            <topic>%s</topic>\n' "${topic}"; done
  printf '          </topics>\n          <partitions>\n'
  for part in "${words[@]}"; do
    printf '            <partition>%s</partition>\n' "$(partition_name "${part}")"
  done
  printf '          </partitions>\n        </%s>\n' "${kind}"
}

# write_permissions NAME RULE...: NAME/permissions.xml with one rule per RULE (see rule), then
# signed.
write_permissions() {
  local name="$1" dir="${out}/$1" r
  shift
  {
    cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<!-- lds-tracker DDS permissions of '${name}' (deploy/security/make-pki.sh). -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="https://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="ldst-${name}">
      <subject_name>CN=${name},${org}</subject_name>
      <validity>
        <not_before>${not_before}</not_before>
        <not_after>${not_after}</not_after>
      </validity>
      <allow_rule>
        <domains><id_range><min>${domain_min}</min><max>${domain_max}</max></id_range></domains>
EOF
    for r in "$@"; do rule "${r}"; done
    cat <<EOF
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
  } >"${dir}/permissions.xml"
  sign_document "${dir}/permissions.xml" "${dir}/permissions.p7s"
}

# make_identity NAME RULE...: key, certificate (CN=NAME) and permissions (write_permissions).
make_identity() {
  local name="$1" dir="${out}/$1"
  mkdir -p "${dir}"
  new_key "${dir}/key.pem"
  openssl req -new -key "${dir}/key.pem" -subj "/${org}/CN=${name}" -out "${dir}/cert.csr" 2>/dev/null
  openssl x509 -req -in "${dir}/cert.csr" -CA "${out}/identity_ca.pem" \
    -CAkey "${out}/private/identity_ca.key" -CAcreateserial -CAserial "${out}/private/identity_ca.srl" \
    -days "${days}" -out "${dir}/cert.pem" 2>/dev/null
  rm -f "${dir}/cert.csr"
  shift
  write_permissions "${name}" "$@"
}

write_governance() {
  cat >"${out}/governance.xml" <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<!-- lds-tracker DDS governance (deploy/security/make-pki.sh; README "### DDS" explains it):
     only authenticated participants whose permissions let them join; discovery and liveliness
     encrypted; every ldst topic needs a grant to read or write it; its data protection is
     ${data_protection} and its RTPS submessages' (heartbeats, acknacks, gaps) ${metadata_protection}. -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="https://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>${domain_min}</min><max>${domain_max}</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>${metadata_protection}</metadata_protection_kind>
          <data_protection_kind>${data_protection}</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF
  sign_document "${out}/governance.xml" "${out}/governance.p7s"
}

make_ca identity_ca "lds-tracker identity CA"
make_ca permissions_ca "lds-tracker permissions CA"
write_governance

status="ldst/ProcessStatus"
per_tracker="ldst/Observation ldst/PoseSample ldst/RangeSample"
for t in "${trackers[@]}"; do
  make_identity "ingest-${t}" "publish trk=${t} ${per_tracker}" \
    "publish site ldst/ReferencePoint ${status}"
done
make_identity positioning "publish site ldst/TargetPosition ${status}" \
  "subscribe site,trackers ldst/Observation" "subscribe site ldst/CalibrationParameters"
make_identity calibration "publish site ldst/CalibrationParameters ldst/CalibrationReply ${status}" \
  "subscribe site,trackers ldst/Observation" \
  "subscribe site ldst/ReferencePoint ldst/CalibrationRequest"
make_identity gateway "publish site ldst/ReferencePoint ldst/CalibrationRequest ${status}" \
  "subscribe site,trackers ldst/Observation" \
  "subscribe site ldst/TargetPosition ldst/CalibrationParameters ldst/CalibrationReply ${status}"
make_identity probe "publish site ${status}" "subscribe site ${status}"
make_identity bench "publish site ldst/Observation ${status}" \
  "subscribe site ldst/TargetPosition ${status}" "publish any DDSPerf*" "subscribe any DDSPerf*"

echo "make-pki.sh: PKI in ${out}: identities ${trackers[*]/#/ingest-} positioning calibration gateway probe bench"
