<?xml version="1.0" encoding="UTF-8"?>
<!--
  Cyclone DDS 0.10 DDS Security for lds-tracker: authentication, access control and encryption
  with the built-in plugins Debian's libddsc0debian ships. It adds only the <Security> section:
  list it after a network configuration in CYCLONEDDS_URI (Cyclone merges a comma-separated list
  in order), e.g. on loopback

    CYCLONEDDS_URI=file://<repo>/deploy/cyclonedds/loopback.xml,file://<repo>/deploy/cyclonedds/secure.xml
    LDST_DDS_PKI=/etc/ldst/pki           the folder deploy/security/make-pki.sh made
    LDST_DDS_IDENTITY=positioning        the process's identity: a sub-folder of LDST_DDS_PKI

  Every service already reads CYCLONEDDS_URI; Cyclone expands ${...} from the environment when
  the first participant of a domain is created. README "### DDS" says what is protected.

  The plugins are not on the loader's path (they live in a private folder of the Debian
  package), hence absolute library paths: a name without '/' would be looked up as
  lib<name>.so on LD_LIBRARY_PATH and not found.
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <Security>
      <Authentication>
        <Library path="/usr/lib/x86_64-linux-gnu/libddsc0debian/libdds_security_auth.so"
                 initFunction="init_authentication" finalizeFunction="finalize_authentication"/>
        <IdentityCA>file:${LDST_DDS_PKI}/identity_ca.pem</IdentityCA>
        <IdentityCertificate>file:${LDST_DDS_PKI}/${LDST_DDS_IDENTITY}/cert.pem</IdentityCertificate>
        <PrivateKey>file:${LDST_DDS_PKI}/${LDST_DDS_IDENTITY}/key.pem</PrivateKey>
      </Authentication>
      <Cryptographic>
        <Library path="/usr/lib/x86_64-linux-gnu/libddsc0debian/libdds_security_crypto.so"
                 initFunction="init_crypto" finalizeFunction="finalize_crypto"/>
      </Cryptographic>
      <AccessControl>
        <Library path="/usr/lib/x86_64-linux-gnu/libddsc0debian/libdds_security_ac.so"
                 initFunction="init_access_control" finalizeFunction="finalize_access_control"/>
        <PermissionsCA>file:${LDST_DDS_PKI}/permissions_ca.pem</PermissionsCA>
        <Governance>file:${LDST_DDS_PKI}/governance.p7s</Governance>
        <Permissions>file:${LDST_DDS_PKI}/${LDST_DDS_IDENTITY}/permissions.p7s</Permissions>
      </AccessControl>
    </Security>
  </Domain>
</CycloneDDS>
