#!/usr/bin/env bash
# deploy/security/make-pki.sh: a new DDS Security PKI of a secured lds-tracker deployment
# (openssl), with its first identities. Later identities (a tracker added), renewals and
# withdrawals use this PKI's CAs: deploy/security/issue-identity.sh, withdraw-identity.sh; a
# host's files are installed with deploy/security/install-pki.sh (deploy/README.md, "DDS
# Security in production").
#
# Makes in OUTDIR (which must not hold a PKI yet: the CAs are never replaced):
#   identity_ca.pem, permissions_ca.pem   the two CA certificates (self-signed, EC P-256)
#   private/                              their keys (mode 600; keep them off the hosts), the
#                                         serial, the revocation database, issued certificates
#   identity_ca.crl                       the identity CA's revocation list (empty)
#   governance.xml, governance.p7s        the domain rules, S/MIME-signed by the permissions CA
#   pki.env                               the site and domains every identity of it is granted
#   <identity>/cert.pem, <identity>/key.pem        the identity's certificate (identity CA) + key
#   <identity>/permissions.xml, permissions.p7s    what it may publish and subscribe (signed)
#   <identity>/identity.env                        its kind and tracker (for renewal)
# for the identities
#   ingest-<TRACKER> (one per --tracker)  publishes Observation, PoseSample, RangeSample in its
#                                         tracker's partition only; ReferencePoint (its
#                                         simulator) and ProcessStatus in the site's
#   positioning-<TRACKER> (one per --tracker), positioning
#                                         Observation, CalibrationParameters -> TargetPosition
#                                         (one per tracker host, so that one host's can be
#                                         withdrawn; "positioning" for a central one and tests)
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
# send T2's sightings (docs/security.md "DDS").
#
# usage: deploy/security/make-pki.sh OUTDIR [--tracker ID]... [--site S] [--days N]
#            [--domains MIN-MAX] [--data-protection KIND] [--metadata-protection KIND]
#   --tracker ID   ingest-ID and positioning-ID identities (repeatable; default: tracker-1)
#   --site S       the DDS partition (LDST_SITE) the permissions grant; default: none ("")
#   --days N       validity of the CAs, certificates and permissions (default 365); identities
#                  issued later get their own --days (issue-identity.sh)
#   --domains A-B  DDS domain ids governed and granted (default 0-230: the most Cyclone 0.10
#                  parses)
#   --data-protection KIND      governance data_protection_kind of every topic: ENCRYPT (default),
#                               SIGN or NONE
#   --metadata-protection KIND  metadata_protection_kind (RTPS submessages): SIGN (default),
#                               ENCRYPT, SIGN_WITH_ORIGIN_AUTHENTICATION, ... or NONE
# Exit 0 on success, 1 when openssl fails, 2 on bad usage or when OUTDIR already holds a PKI.
set -euo pipefail
# shellcheck source=deploy/security/pki-common.sh
source "$(dirname "${BASH_SOURCE[0]}")/pki-common.sh"


pki="${1:-}"
[[ -n "${pki}" && "${pki}" != -* ]] || pki_usage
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
    -h|--help) pki_usage ;;
    *) echo "make-pki.sh: unknown argument '$1'" >&2; pki_usage ;;
  esac
done
[[ ${#trackers[@]} -gt 0 ]] || trackers=(tracker-1)
for t in "${trackers[@]}"; do pki_check_name tracker "${t}"; done
[[ -z "${site}" ]] || pki_check_name site "${site}"
[[ ".${site}." != *.trk.* ]] || pki_die 2 "site '${site}' has the element 'trk' (reserved for tracker partitions)"
pki_check_days "${days}"
[[ "${domains}" =~ ^([0-9]+)-([0-9]+)$ ]] || pki_die 2 "--domains '${domains}' is not MIN-MAX"
domain_min="${BASH_REMATCH[1]}"
domain_max="${BASH_REMATCH[2]}"
[[ "${data_protection}" =~ ^(NONE|SIGN|ENCRYPT)$ ]] || pki_die 2 "--data-protection '${data_protection}' is not NONE, SIGN or ENCRYPT"
[[ "${metadata_protection}" =~ ^(NONE|SIGN|ENCRYPT)(_WITH_ORIGIN_AUTHENTICATION)?$ ]] || pki_die 2 "--metadata-protection '${metadata_protection}' is not a protection kind"
[[ ! -e "${pki}/identity_ca.pem" && ! -e "${pki}/private/identity_ca.key" ]] ||
  pki_die 2 "${pki} already holds a PKI; issue identities with its CAs: deploy/security/issue-identity.sh ${pki} KIND [TRACKER]"
pki_require_openssl
trk_prefix="${site:+${site}.}trk."

mkdir -p "${pki}/private"
chmod 700 "${pki}/private"

# make_ca NAME CN: a self-signed CA certificate NAME.pem with its key in private/NAME.key. It may
# also sign S/MIME documents directly (digitalSignature): the permissions CA signs governance and
# permissions itself, and OpenSSL's S/MIME verification refuses a signer without that usage.
make_ca() {
  new_key "${pki}/private/$1.key"
  openssl req -x509 -new -key "${pki}/private/$1.key" -out "${pki}/$1.pem" -days "${days}" \
    -subj "/${org}/CN=$2" -addext "basicConstraints=critical,CA:TRUE" \
    -addext "keyUsage=critical,keyCertSign,cRLSign,digitalSignature" 2>/dev/null
}

write_governance() {
  cat >"${pki}/governance.xml" <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<!-- lds-tracker DDS governance (deploy/security/make-pki.sh; docs/security.md "DDS" explains it):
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
  sign_document "${pki}/governance.xml" "${pki}/governance.p7s"
}

make_ca identity_ca "lds-tracker identity CA"
make_ca permissions_ca "lds-tracker permissions CA"
write_governance
printf 'LDST_PKI_SITE=%s\nLDST_PKI_DOMAIN_MIN=%s\nLDST_PKI_DOMAIN_MAX=%s\n' "${site}" \
  "${domain_min}" "${domain_max}" >"${pki}/pki.env"
write_crl

names=()
for t in "${trackers[@]}"; do
  make_identity "ingest-${t}" ingest "${t}" "${days}"
  make_identity "positioning-${t}" positioning "${t}" "${days}"
  names+=("ingest-${t}" "positioning-${t}")
done
for kind in positioning calibration gateway probe bench; do
  make_identity "${kind}" "${kind}" "" "${days}"
  names+=("${kind}")
done

echo "make-pki.sh: PKI in ${pki}: identities ${names[*]}"
