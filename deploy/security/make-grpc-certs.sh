#!/usr/bin/env bash
# Makes a throw-away PKI for the gateway's gRPC TLS in OUT_DIR (tests, demos; never commit it):
#   ca.crt / ca.key                    the test CA (signs the server and the client certificates)
#   server.crt / server.key            the gateway: SAN DNS:localhost, IP:127.0.0.1
#   client-<name>.crt / .key           one client per name (CN = SAN DNS = ldst-<name>)
#   rogue-ca.crt, rogue-client.crt/.key  a second CA and a client it signed (CN ldst-admin), for
#                                      "a certificate from a CA the gateway does not trust"
# Usage: deploy/security/make-grpc-certs.sh OUT_DIR [CLIENT_NAME...]   (default: admin operator
# viewer). Keys are EC P-256, mode 600; certificates are valid for 2 days. Needs openssl.
set -euo pipefail

if (($# < 1)); then
  echo "usage: $0 OUT_DIR [CLIENT_NAME...]" >&2
  exit 2
fi
out=$1
shift
clients=("$@")
((${#clients[@]} > 0)) || clients=(admin operator viewer)
command -v openssl >/dev/null || {
  echo "make-grpc-certs: openssl is not installed (deploy/install-deps.sh)" >&2
  exit 1
}
mkdir -p "${out}"
cd "${out}"
umask 077
days=2

new_key() { openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$1" 2>/dev/null; }

# new_ca NAME CN
new_ca() {
  new_key "$1.key"
  openssl req -x509 -new -key "$1.key" -subj "/CN=$2" -days "${days}" -sha256 \
    -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,keyCertSign,cRLSign" \
    -out "$1.crt" 2>/dev/null
}

# new_leaf NAME CN CA SAN EXTENDED_KEY_USAGE
new_leaf() {
  new_key "$1.key"
  openssl req -new -key "$1.key" -subj "/CN=$2" -out "$1.csr" 2>/dev/null
  printf 'basicConstraints=CA:FALSE\nkeyUsage=critical,digitalSignature\nextendedKeyUsage=%s\nsubjectAltName=%s\n' \
    "$5" "$4" >"$1.ext"
  openssl x509 -req -in "$1.csr" -CA "$3.crt" -CAkey "$3.key" -CAcreateserial -days "${days}" \
    -sha256 -extfile "$1.ext" -out "$1.crt" 2>/dev/null
  rm -f "$1.csr" "$1.ext"
}

new_ca ca "ldst test CA"
new_leaf server localhost ca "DNS:localhost,IP:127.0.0.1" serverAuth
for name in "${clients[@]}"; do
  new_leaf "client-${name}" "ldst-${name}" ca "DNS:ldst-${name}" clientAuth
done
new_ca rogue-ca "ldst rogue CA"
new_leaf rogue-client ldst-admin rogue-ca "DNS:ldst-admin" clientAuth
chmod 644 ./*.crt
echo "make-grpc-certs: wrote CA, server and ${#clients[@]} client certificates to ${out}"
