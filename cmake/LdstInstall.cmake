# Install layout (`cmake --install build --prefix /usr`, and the Debian package of LdstPackage):
#   bin/                       the service binaries, ldstctl, ldst, ldst-probe
#   share/ldst/config/         example service configs (deploy/config, ingest examples)
#   share/ldst/cyclonedds/     Cyclone DDS configs: loopback and one per host role
#   share/ldst/web/            the gateway's web page (services/gateway/web/page)
#   share/ldst/security/       the DDS Security PKI scripts (deploy/security: make-pki.sh, ...)
#   share/doc/ldst/            deployment.md (deploy/README.md) and copyright (DEP-5)
#   lib/systemd/system/        the systemd units of deploy/systemd
#   lib/sysctl.d/60-ldst.conf  the socket buffer limit Cyclone's configs ask for
#   /etc/ldst/                 conffiles: the host's settings and the services' configs
# The programs find share/ldst relative to their own bin/ (common/service/installed_data.hpp:
# its DataLocation constants name the files of this layout), so any prefix works.
# /var/lib/ldst (the stores) is made by the package's postinst, owned by the system user ldst.
include(GNUInstallDirs)

set(ldst_installed_programs
    ldst-ingest ldst-positioning ldst-calibration ldst-gateway ldst-cot ldstctl ldst ldst-probe)
foreach(program ${ldst_installed_programs})
  if(TARGET ${program})
    install(TARGETS ${program} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endforeach()

set(ldst_deploy ${PROJECT_SOURCE_DIR}/deploy)
install(DIRECTORY ${ldst_deploy}/config/ DESTINATION ${CMAKE_INSTALL_DATADIR}/ldst/config
        FILES_MATCHING PATTERN "*.json")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/services/ingest/examples/
        DESTINATION ${CMAKE_INSTALL_DATADIR}/ldst/examples/ingest FILES_MATCHING PATTERN "*.json")
install(DIRECTORY ${ldst_deploy}/cyclonedds/ DESTINATION ${CMAKE_INSTALL_DATADIR}/ldst/cyclonedds
        FILES_MATCHING PATTERN "*.xml")
# The gateway's web page (http.root defaults to this folder: service::kWebPage).
install(DIRECTORY ${PROJECT_SOURCE_DIR}/services/gateway/web/page/
        DESTINATION ${CMAKE_INSTALL_DATADIR}/ldst/web)
# The PKI scripts: install-pki.sh runs on each host, the others where the CA keys are.
install(PROGRAMS ${ldst_deploy}/security/make-pki.sh ${ldst_deploy}/security/issue-identity.sh
                 ${ldst_deploy}/security/withdraw-identity.sh ${ldst_deploy}/security/install-pki.sh
        DESTINATION ${CMAKE_INSTALL_DATADIR}/ldst/security)
install(FILES ${ldst_deploy}/security/pki-common.sh DESTINATION ${CMAKE_INSTALL_DATADIR}/ldst/security)
install(FILES ${ldst_deploy}/README.md DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/ldst
        RENAME deployment.md)
install(FILES ${ldst_deploy}/package/copyright DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/ldst)
# Under the prefix: /usr/lib/systemd/system for the package (a unit path of systemd; /lib is
# /usr/lib on Debian 12).
# The units and their shared drop-in (ldst-.service.d applies to every ldst-* unit).
install(DIRECTORY ${ldst_deploy}/systemd/ DESTINATION lib/systemd/system)
# net.core.rmem_max for the 4 MiB DDS receive buffers (tracker.xml, central.xml); systemd-sysctl
# applies it at boot (postinst: `sysctl -p /usr/lib/sysctl.d/60-ldst.conf` applies it at once).
install(FILES ${ldst_deploy}/package/sysctl/60-ldst.conf DESTINATION lib/sysctl.d)
# /etc/ldst: the files an operator edits (listed as conffiles by LdstPackage).
set(LDST_INSTALL_CONFDIR /etc/ldst CACHE PATH
    "Where the conffiles go (absolute: a prefix install into a clean folder uses DESTDIR)")
install(DIRECTORY ${ldst_deploy}/package/etc/ DESTINATION ${LDST_INSTALL_CONFDIR})
