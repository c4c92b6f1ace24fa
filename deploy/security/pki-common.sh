# shellcheck shell=bash disable=SC2154
# deploy/security/pki-common.sh: the functions make-pki.sh, issue-identity.sh,
# withdraw-identity.sh and install-pki.sh share (sourced, not run). They work on the PKI folder
# "${pki}" (openssl; EC P-256):
#   identity_ca.pem, permissions_ca.pem   the CA certificates
#   identity_ca.crl                       the identity CA's revocation list (withdrawn identities)
#   governance.xml, governance.p7s        the domain rules, signed by the permissions CA
#   pki.env                               the PKI's settings (site, domains) every identity uses
#   <identity>/cert.pem, key.pem, permissions.xml, permissions.p7s, identity.env (kind, tracker)
#   private/                              CA keys, serial, revocation database, every certificate
#                                         issued (private/issued/<identity>.<serial>.pem)
# The caller sets pki (the folder) before calling any of them.

org="O=lds-tracker"

# pki_usage: the running script's header comment (its usage) on stderr, exit 2.
pki_usage() {
  awk 'NR > 1 && /^set -euo/ { exit } NR > 1' "$0" | sed 's/^# \{0,1\}//' >&2
  exit 2
}

pki_die() { echo "$(basename "$0"): $2" >&2; exit "$1"; }

pki_require_openssl() {
  command -v openssl >/dev/null || pki_die 1 "openssl not found (apt-get install openssl)"
}

# pki_check_name WHAT VALUE: a tracker or host label is [A-Za-z0-9._-]{1,63}.
pki_check_name() {
  [[ "$2" =~ ^[A-Za-z0-9._-]+$ ]] || pki_die 2 "$1 '$2' is not [A-Za-z0-9._-]+"
  [[ ${#2} -le 63 ]] || pki_die 2 "$1 '$2' is longer than 63 bytes"
}

pki_check_days() {
  [[ "$1" =~ ^[0-9]+$ && "$1" -gt 0 ]] || pki_die 2 "--days '$1' is not a positive number"
}

# pki_load: the settings the PKI was made with (pki.env), so that every identity is granted the
# same site and domains.
pki_load() {
  [[ -f "${pki}/pki.env" && -f "${pki}/identity_ca.pem" && -f "${pki}/private/identity_ca.key" &&
     -f "${pki}/permissions_ca.pem" && -f "${pki}/private/permissions_ca.key" ]] ||
    pki_die 2 "${pki} is not a PKI made by make-pki.sh (pki.env, CAs and private/ CA keys needed)"
  # shellcheck disable=SC1090,SC1091
  source "${pki}/pki.env"
  site="${LDST_PKI_SITE}"
  domain_min="${LDST_PKI_DOMAIN_MIN}"
  domain_max="${LDST_PKI_DOMAIN_MAX}"
  trk_prefix="${site:+${site}.}trk."
}

# new_key FILE: an EC P-256 private key, readable by its owner only.
new_key() {
  (umask 077 && openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$1" 2>/dev/null)
}

# sign_document XML P7S: S/MIME-signs XML with the permissions CA (what Cyclone checks).
sign_document() {
  openssl smime -sign -in "$1" -text -out "$2" -signer "${pki}/permissions_ca.pem" \
    -inkey "${pki}/private/permissions_ca.key"
}

# partition_name WORD: site -> the site's partition (the default partition "" without a site);
# trackers -> the pattern of every tracker's ("S.trk.*"); trk=T -> tracker T's ("S.trk.T");
# any -> "*" (every partition).
partition_name() {
  case "$1" in
    site) printf '%s' "${site}" ;;
    trackers) printf '%s*' "${trk_prefix}" ;;
    trk=*) printf '%s%s' "${trk_prefix}" "${1#trk=}" ;;
    any) printf '*' ;;
    *) pki_die 1 "internal error: partition word '$1'" ;;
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

# identity_rules KIND TRACKER: the rules (one per line, see rule) of an identity of KIND
# (docs/security.md "DDS" has the table).
identity_rules() {
  local status="ldst/ProcessStatus" per_tracker="ldst/Observation ldst/PoseSample ldst/RangeSample"
  case "$1" in
    ingest)
      echo "publish trk=$2 ${per_tracker}"
      echo "publish site ldst/ReferencePoint ${status}" ;;
    positioning)
      echo "publish site ldst/TargetPosition ${status}"
      echo "subscribe site,trackers ldst/Observation"
      echo "subscribe site ldst/CalibrationParameters" ;;
    calibration)
      echo "publish site ldst/CalibrationParameters ldst/CalibrationReply ${status}"
      echo "subscribe site,trackers ldst/Observation"
      echo "subscribe site ldst/ReferencePoint ldst/CalibrationRequest" ;;
    gateway)
      echo "publish site ldst/ReferencePoint ldst/CalibrationRequest ${status}"
      echo "subscribe site,trackers ldst/Observation"
      echo "subscribe site ldst/TargetPosition ldst/CalibrationParameters ldst/CalibrationReply ${status}" ;;
    probe)
      echo "publish site ${status}"
      echo "subscribe site ${status}" ;;
    bench)
      echo "publish site ldst/Observation ${status}"
      echo "subscribe site ldst/TargetPosition ${status}"
      echo "publish any DDSPerf*"
      echo "subscribe any DDSPerf*" ;;
    *) pki_die 2 "unknown identity kind '$1' (ingest, positioning, calibration, gateway, probe, bench)" ;;
  esac
}

# identity_name KIND LABEL: ingest-<tracker>, positioning[-<label>], or the kind itself.
identity_name() {
  case "$1" in
    ingest) printf 'ingest-%s' "$2" ;;
    positioning) printf 'positioning%s' "${2:+-$2}" ;;
    *) printf '%s' "$1" ;;
  esac
}

# write_permissions NAME KIND TRACKER DAYS: NAME/permissions.xml granting KIND's rules from now
# (minus a day of clock slack) for DAYS days, then signed.
write_permissions() {
  local name="$1" kind="$2" tracker="$3" days="$4" dir="${pki}/$1" r not_before not_after
  not_before="$(date -u -d '-1 day' +%Y-%m-%dT%H:%M:%S)"
  not_after="$(date -u -d "+${days} days" +%Y-%m-%dT%H:%M:%S)"
  {
    cat <<XML
<?xml version="1.0" encoding="UTF-8"?>
<!-- lds-tracker DDS permissions of '${name}' (deploy/security/issue-identity.sh). -->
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
XML
    while IFS= read -r r; do rule "${r}"; done < <(identity_rules "${kind}" "${tracker}")
    cat <<XML
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
XML
  } >"${dir}/permissions.xml"
  sign_document "${dir}/permissions.xml" "${dir}/permissions.p7s"
}

# issue_certificate NAME DAYS: NAME/cert.pem (CN=NAME) for NAME/key.pem, signed by the identity
# CA; a copy is kept in private/issued/ (withdraw-identity.sh revokes every one of NAME's).
issue_certificate() {
  local name="$1" days="$2" dir="${pki}/$1" serial
  openssl req -new -key "${dir}/key.pem" -subj "/${org}/CN=${name}" -out "${dir}/cert.csr" 2>/dev/null
  openssl x509 -req -in "${dir}/cert.csr" -CA "${pki}/identity_ca.pem" \
    -CAkey "${pki}/private/identity_ca.key" -CAcreateserial -CAserial "${pki}/private/identity_ca.srl" \
    -days "${days}" -out "${dir}/cert.pem" 2>/dev/null
  rm -f "${dir}/cert.csr"
  serial="$(openssl x509 -in "${dir}/cert.pem" -noout -serial)"
  mkdir -p "${pki}/private/issued"
  cp "${dir}/cert.pem" "${pki}/private/issued/${name}.${serial#serial=}.pem"
}

# The identity CA's revocation database for `openssl ca` (revoke, gencrl).
ca_config() {
  cat >"${pki}/private/identity_ca.cnf" <<CNF
[ca]
default_ca = ldst_identity_ca
[ldst_identity_ca]
database = ${pki}/private/identity_ca.index
crlnumber = ${pki}/private/identity_ca.crlnumber
certificate = ${pki}/identity_ca.pem
private_key = ${pki}/private/identity_ca.key
default_md = sha256
unique_subject = no
CNF
  [[ -f "${pki}/private/identity_ca.index" ]] || : >"${pki}/private/identity_ca.index"
  [[ -f "${pki}/private/identity_ca.crlnumber" ]] || echo 01 >"${pki}/private/identity_ca.crlnumber"
}

# write_crl: identity_ca.crl listing every revoked certificate, valid until the identity CA
# expires (an expired CRL would fail every handshake: Cyclone checks it with OpenSSL's
# X509_V_FLAG_CRL_CHECK).
write_crl() {
  local ca_end days_left
  ca_config
  ca_end="$(date -u -d "$(openssl x509 -in "${pki}/identity_ca.pem" -noout -enddate | cut -d= -f2)" +%s)"
  days_left=$(( (ca_end - $(date -u +%s)) / 86400 ))
  [[ ${days_left} -ge 1 ]] || days_left=1
  openssl ca -config "${pki}/private/identity_ca.cnf" -gencrl -crldays "${days_left}" \
    -out "${pki}/identity_ca.crl" 2>/dev/null
}

# make_identity NAME KIND TRACKER DAYS: a new key, its certificate and its permissions.
make_identity() {
  local name="$1" kind="$2" tracker="$3" days="$4"
  mkdir -p "${pki}/${name}"
  new_key "${pki}/${name}/key.pem"
  issue_certificate "${name}" "${days}"
  printf 'LDST_IDENTITY_KIND=%s\nLDST_IDENTITY_TRACKER=%s\n' "${kind}" "${tracker}" \
    >"${pki}/${name}/identity.env"
  write_permissions "${name}" "${kind}" "${tracker}" "${days}"
}

# renew_identity NAME DAYS: a new certificate for NAME's existing key and subject, and its
# permissions re-signed with a new validity (same rules, from identity.env).
renew_identity() {
  local name="$1" days="$2"
  [[ -f "${pki}/${name}/key.pem" && -f "${pki}/${name}/identity.env" ]] ||
    pki_die 2 "${pki}/${name}: no key.pem and identity.env to renew"
  # shellcheck disable=SC1090,SC1091
  source "${pki}/${name}/identity.env"
  issue_certificate "${name}" "${days}"
  write_permissions "${name}" "${LDST_IDENTITY_KIND}" "${LDST_IDENTITY_TRACKER}" "${days}"
}
