#pragma once
// Where the DDS Security plugins of the Cyclone DDS this process runs on live, for
// deploy/cyclonedds/secure.xml, which names them ${LDST_DDS_PLUGINS}/libdds_security_auth.so
// (_crypto, _ac). Debian's libddsc0debian keeps them in a private folder beside the library
// (/usr/lib/<multiarch>/libddsc0debian/), off the loader's path, and the multiarch name differs
// per architecture; a Cyclone built from source puts them beside libddsc itself.

#include <string>

namespace ldst::bus {

/// The plugin folder of the libddsc this process loaded (found with dladdr): its folder's
/// "libddsc0debian" sub-folder, else its folder itself, whichever holds
/// libdds_security_auth.so; "" when neither does.
std::string DdsSecurityPluginDir();

/// LDST_DDS_PLUGINS, when unset or empty, becomes DdsSecurityPluginDir() (once per process;
/// an operator's value is kept). Participant::Create calls it before creating a participant,
/// when Cyclone expands the configuration.
void SetDdsSecurityPluginDirUnlessSet();

}  // namespace ldst::bus
