<?xml version="1.0" encoding="UTF-8"?>
<!--
  Cyclone DDS 0.10 DDS Security for lds-tracker: authentication, access control and encryption
  with the built-in plugins Debian's libddsc0debian ships. It adds only the <Security> section:
  list it after a network configuration in CYCLONEDDS_URI (Cyclone merges a comma-separated list
  in order), e.g. on loopback

    CYCLONEDDS_URI=file://<repo>/deploy/cyclonedds/loopback.xml,file://<repo>/deploy/cyclonedds/secure.xml
    LDST_DDS_PKI=/etc/ldst/pki           the host's PKI folder (deploy/security/install-pki.sh)
    LDST_DDS_IDENTITY=positioning-mast3  the process's identity: a sub-folder of LDST_DDS_PKI
    LDST_DDS_PLUGINS                     the folder of the plugins (see below; normally unset)

  Every service already reads CYCLONEDDS_URI; Cyclone expands ${...} from the environment when
  the first participant of a domain is created. docs/security.md "DDS" says what is protected.

  The plugins are not on the loader's path (Debian's libddsc0debian keeps them in a private
  folder, /usr/lib/<multiarch>/libddsc0debian/), so a library name without '/' would not be
  found, and the folder differs per architecture. Every ldst process sets LDST_DDS_PLUGINS, when
  it is unset, to the plugin folder beside the libddsc it loaded (common/bus/security_plugins.hpp,
  found at run time); another Cyclone program (ddsperf) needs it set in its environment.

  The identity CA's revocation list: identity_ca.crl (deploy/security/withdraw-identity.sh writes it;
  make-pki.sh an empty one). Cyclone reads it when a process creates its participant and then
  refuses the handshake of any participant whose certificate it lists.
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <Security>
      <Authentication>
        <Library path="${LDST_DDS_PLUGINS}/libdds_security_auth.so"
                 initFunction="init_authentication" finalizeFunction="finalize_authentication"/>
        <IdentityCA>file:${LDST_DDS_PKI}/identity_ca.pem</IdentityCA>
        <IdentityCertificate>file:${LDST_DDS_PKI}/${LDST_DDS_IDENTITY}/cert.pem</IdentityCertificate>
        <PrivateKey>file:${LDST_DDS_PKI}/${LDST_DDS_IDENTITY}/key.pem</PrivateKey>
        <CRL>file:${LDST_DDS_PKI}/identity_ca.crl</CRL>
      </Authentication>
      <Cryptographic>
        <Library path="${LDST_DDS_PLUGINS}/libdds_security_crypto.so"
                 initFunction="init_crypto" finalizeFunction="finalize_crypto"/>
      </Cryptographic>
      <AccessControl>
        <Library path="${LDST_DDS_PLUGINS}/libdds_security_ac.so"
                 initFunction="init_access_control" finalizeFunction="finalize_access_control"/>
        <PermissionsCA>file:${LDST_DDS_PKI}/permissions_ca.pem</PermissionsCA>
        <Governance>file:${LDST_DDS_PKI}/governance.p7s</Governance>
        <Permissions>file:${LDST_DDS_PKI}/${LDST_DDS_IDENTITY}/permissions.p7s</Permissions>
      </AccessControl>
    </Security>
  </Domain>
</CycloneDDS>
