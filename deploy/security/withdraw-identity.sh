#!/usr/bin/env bash
# deploy/security/withdraw-identity.sh: one identity withdrawn. Every certificate ever issued to
# it (renewals included: PKI/private/issued/IDENTITY.*.pem) is revoked in the identity CA's
# database, and PKI/identity_ca.crl is written anew. Once a host has that CRL (install-pki.sh
# --crl-only, or a copy of identity_ca.crl to its PKI folder) and its units are restarted
# (Cyclone reads the CRL when a process creates its participant), its processes refuse the
# withdrawn identity's handshake: it matches nothing there. The identity's folder is moved to
# PKI/withdrawn/IDENTITY.<time>, so the name can be issued again (a new key).
#
# usage: deploy/security/withdraw-identity.sh PKI IDENTITY
# Exit 0 on success, 1 when openssl fails, 2 on bad usage (no such identity).
set -euo pipefail
# shellcheck source=deploy/security/pki-common.sh
source "$(dirname "${BASH_SOURCE[0]}")/pki-common.sh"

[[ $# -eq 2 && "$1" != -* && "$2" != -* ]] || pki_usage
pki="$1"
name="$2"
pki_check_name identity "${name}"
pki_require_openssl
pki_load
shopt -s nullglob
issued=("${pki}/private/issued/${name}".*.pem)
[[ ${#issued[@]} -gt 0 ]] || pki_die 2 "no certificate of '${name}' was issued by ${pki}"
ca_config
for cert in "${issued[@]}"; do
  serial="$(openssl x509 -in "${cert}" -noout -serial)"
  serial="${serial#serial=}"
  if ! grep -q "^R.*	${serial}	" "${pki}/private/identity_ca.index"; then
    openssl ca -config "${pki}/private/identity_ca.cnf" -revoke "${cert}" 2>/dev/null
  fi
done
write_crl
if [[ -d "${pki}/${name}" ]]; then
  mkdir -p "${pki}/withdrawn"
  mv "${pki}/${name}" "${pki}/withdrawn/${name}.$(date -u +%Y%m%dT%H%M%SZ)"
fi
echo "withdraw-identity.sh: ${name} withdrawn (${#issued[@]} certificate(s) revoked); install ${pki}/identity_ca.crl on every host and restart its units"
