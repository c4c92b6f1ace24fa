#!/usr/bin/env bash
# deploy/security/issue-identity.sh: one identity issued, or renewed, with the CAs of an existing
# PKI (deploy/security/make-pki.sh made it). Nothing else of the PKI changes, so the hosts that
# already run keep their files: adding tracker T is
#   issue-identity.sh PKI ingest T; issue-identity.sh PKI positioning T
# then install-pki.sh on T's host only (deploy/README.md, "DDS Security in production").
#
# usage: deploy/security/issue-identity.sh PKI KIND [TRACKER] [--days N]
#        deploy/security/issue-identity.sh PKI --renew IDENTITY [--days N]
#   KIND       ingest (TRACKER required: identity ingest-TRACKER, publishes only in TRACKER's
#              partition), positioning (identity positioning-TRACKER, or positioning without
#              one), calibration, gateway, probe, bench: the permissions of make-pki.sh's table
#   --renew    a new certificate for IDENTITY's existing key and subject, and its permissions
#              re-signed with the new validity (same rules): install its cert.pem and
#              permissions.p7s on its host and restart its unit before the old ones expire
#   --days N   validity of the certificate and permissions from now (default 365)
# The site and domains are the PKI's (PKI/pki.env). A new identity that exists already is
# refused (use --renew, or withdraw-identity.sh first).
# Exit 0 on success, 1 when openssl fails, 2 on bad usage.
set -euo pipefail
# shellcheck source=deploy/security/pki-common.sh
source "$(dirname "${BASH_SOURCE[0]}")/pki-common.sh"


pki="${1:-}"
[[ -n "${pki}" && "${pki}" != -* ]] || pki_usage
shift
days=365
renew=""
kind=""
tracker=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --days) days="${2:?--days needs a number}"; shift 2 ;;
    --renew) renew="${2:?--renew needs an identity}"; shift 2 ;;
    -h|--help) pki_usage ;;
    -*) echo "issue-identity.sh: unknown argument '$1'" >&2; pki_usage ;;
    *)
      if [[ -z "${kind}" ]]; then kind="$1"
      elif [[ -z "${tracker}" ]]; then tracker="$1"
      else echo "issue-identity.sh: unexpected argument '$1'" >&2; pki_usage
      fi
      shift ;;
  esac
done
pki_check_days "${days}"
pki_require_openssl
pki_load

if [[ -n "${renew}" ]]; then
  [[ -z "${kind}" ]] || pki_die 2 "--renew takes no KIND"
  pki_check_name identity "${renew}"
  renew_identity "${renew}" "${days}"
  echo "issue-identity.sh: ${renew} renewed for ${days} days (same key): $(openssl x509 -in "${pki}/${renew}/cert.pem" -noout -enddate)"
  exit 0
fi

[[ -n "${kind}" ]] || pki_usage
identity_rules "${kind}" "${tracker}" >/dev/null  # an unknown kind stops here
[[ "${kind}" != ingest || -n "${tracker}" ]] || pki_die 2 "an ingest identity needs its TRACKER"
[[ -z "${tracker}" ]] || pki_check_name tracker "${tracker}"
[[ -z "${tracker}" || "${kind}" == ingest || "${kind}" == positioning ]] ||
  pki_die 2 "a ${kind} identity takes no TRACKER"
name="$(identity_name "${kind}" "${tracker}")"
[[ ! -e "${pki}/${name}" ]] || pki_die 2 "${pki}/${name} exists (renew it with --renew ${name})"
make_identity "${name}" "${kind}" "${tracker}" "${days}"
echo "issue-identity.sh: ${name} issued in ${pki}/${name} for ${days} days"
