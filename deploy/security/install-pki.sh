#!/usr/bin/env bash
# deploy/security/install-pki.sh: a host's DDS Security files, from the PKI folder (or a copy of
# the parts named here), into DEST (normally /etc/ldst/pki, which LDST_DDS_PKI names), readable
# by the services' group and no one else:
#   DEST/                       0750, group G
#   identity_ca.pem, permissions_ca.pem, governance.p7s, identity_ca.crl    0644
#   DEST/<identity>/            0750, group G
#   cert.pem, permissions.p7s   0644;   key.pem   0640, group G (the units run as ldst:ldst)
# The owner is whoever runs it (root on a host). Nothing of PKI/private/ is ever copied: the CA
# keys stay on the machine that issues identities. A host needs only its own identities (a
# tracker host: ingest-<tracker> and positioning-<tracker>).
#
# usage: deploy/security/install-pki.sh PKI DEST IDENTITY... [--group G]
#        deploy/security/install-pki.sh PKI DEST --crl-only [--group G]
#   --group G    the group that may read the keys (default ldst, the package's system user's)
#   --crl-only   only identity_ca.crl (after withdraw-identity.sh); restart the host's units
# Existing files are replaced (a renewed identity: its new cert.pem and permissions.p7s). Exit 0
# on success, 2 on bad usage or when a file is missing.
set -euo pipefail
# shellcheck source=deploy/security/pki-common.sh
source "$(dirname "${BASH_SOURCE[0]}")/pki-common.sh"


[[ $# -ge 3 && "$1" != -* && "$2" != -* ]] || pki_usage
pki="$1"
dest="$2"
shift 2
group=ldst
crl_only=""
identities=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --group) group="${2:?--group needs a group}"; shift 2 ;;
    --crl-only) crl_only=1; shift ;;
    -h|--help) pki_usage ;;
    -*) echo "install-pki.sh: unknown argument '$1'" >&2; pki_usage ;;
    *) pki_check_name identity "$1"; identities+=("$1"); shift ;;
  esac
done
[[ -n "${crl_only}" || ${#identities[@]} -gt 0 ]] || pki_usage
getent group "${group}" >/dev/null ||
  pki_die 2 "group '${group}' does not exist (install the ldst package first, or --group G)"

need() { [[ -f "$1" ]] || pki_die 2 "$1 is missing"; }
# put SOURCE TARGET MODE: a copy with MODE, group G.
put() {
  need "$1"
  install -m "$3" "$1" "$2"
  chgrp "${group}" "$2"
}

install -d -m 0750 "${dest}"
chgrp "${group}" "${dest}"
put "${pki}/identity_ca.crl" "${dest}/identity_ca.crl" 0644
if [[ -n "${crl_only}" ]]; then
  echo "install-pki.sh: ${dest}/identity_ca.crl installed; restart the ldst units of this host"
  exit 0
fi
for f in identity_ca.pem permissions_ca.pem governance.p7s; do put "${pki}/${f}" "${dest}/${f}" 0644; done
for name in "${identities[@]}"; do
  for f in cert.pem key.pem permissions.p7s; do need "${pki}/${name}/${f}"; done
  install -d -m 0750 "${dest}/${name}"
  chgrp "${group}" "${dest}/${name}"
  put "${pki}/${name}/cert.pem" "${dest}/${name}/cert.pem" 0644
  put "${pki}/${name}/permissions.p7s" "${dest}/${name}/permissions.p7s" 0644
  put "${pki}/${name}/key.pem" "${dest}/${name}/key.pem" 0640
done
echo "install-pki.sh: ${dest}: CAs, governance, CRL and ${identities[*]} (keys 0640 group ${group})"
