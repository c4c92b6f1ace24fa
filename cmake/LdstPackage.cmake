# The Debian package (`cpack -G DEB` in the build folder, or deploy/package/build-deb.sh):
# ldst_<version>_amd64.deb with the layout of LdstInstall under /usr, runtime dependencies from
# dpkg-shlibdeps (Debian's shared-library packages), /etc/ldst/* as conffiles, and maintainer
# scripts that make the system user ldst and /var/lib/ldst and track the units' enablement with
# deb-systemd-helper (deploy/package/postinst; postrm disables them and locks the user on purge).
# Installed under /usr whatever CMAKE_INSTALL_PREFIX the build was configured with: the programs
# find their data relative to themselves (common/service/installed_data.hpp).
set(ldst_package_dir ${PROJECT_SOURCE_DIR}/deploy/package)
file(GLOB ldst_conffiles RELATIVE ${ldst_package_dir}/etc ${ldst_package_dir}/etc/*)
list(SORT ldst_conffiles)
list(TRANSFORM ldst_conffiles PREPEND "${LDST_INSTALL_CONFDIR}/")
list(JOIN ldst_conffiles "\n" ldst_conffiles_text)
file(WRITE ${PROJECT_BINARY_DIR}/package/conffiles "${ldst_conffiles_text}\n")

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME ldst)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_VENDOR "lds-tracker")
set(CPACK_PACKAGE_CONTACT "lds-tracker maintainers <ldst@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "INS/GPS + laser range target positioning and attitude/boresight calibration over DDS")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # ldst_<version>_<arch>.deb
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "passwd, init-system-helpers, proj-data, libjs-leaflet")
# useradd/usermod; deb-systemd-helper (the maintainer scripts); the EGM96 geoid for NMEA;
# Leaflet for the gateway's web page (/usr/share/javascript/leaflet)
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "chrony | linuxptp")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    ${PROJECT_BINARY_DIR}/package/conffiles ${ldst_package_dir}/postinst ${ldst_package_dir}/prerm
    ${ldst_package_dir}/postrm)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_STRIP_FILES ON)
include(CPack)
