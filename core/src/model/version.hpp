// The framework's version, one place for it: the CLI's --version, plugin-info and every robot's
// announcement on the wire say the same.
#pragma once

#include <string>

namespace comutar {

// The release, from the CMake project ("0.1.0").
const char* version() noexcept;
// The release and the plugin ABI this build loads ("comutar 0.1.0 (plugin ABI 4)").
std::string version_line();

}  // namespace comutar
