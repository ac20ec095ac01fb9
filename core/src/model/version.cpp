#include "model/version.hpp"

#include "comutar/plugin.hpp"

#ifndef COMUTAR_VERSION_STRING
#error "COMUTAR_VERSION_STRING is set by core/CMakeLists.txt from the project's version"
#endif

namespace comutar {

const char* version() noexcept { return COMUTAR_VERSION_STRING; }

std::string version_line() {
  return std::string("comutar ") + version() + " (plugin ABI " + std::to_string(COMUTAR_PLUGIN_ABI_VERSION) + ")";
}

}  // namespace comutar
