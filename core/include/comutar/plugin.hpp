// The plugin boundary: one extern "C" entry point per shared library, carrying an ABI number
// and the entry's size, through which a plugin registers its actions, resource kinds and types.
// No exception crosses it. Use COMUTAR_PLUGIN in exactly one .cpp of a plugin.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <type_traits>

#include "comutar/action.hpp"
#include "comutar/information_type.hpp"
#include "comutar/resource.hpp"

// Bumped whenever a change to the SDK headers breaks binary compatibility with built plugins.
// 2: Action::score_motion (a new virtual).
#ifndef COMUTAR_PLUGIN_ABI_VERSION
#define COMUTAR_PLUGIN_ABI_VERSION 4
#endif

namespace comutar {

using ActionFactoryFn = std::function<std::unique_ptr<Action>()>;

class PluginRegistrar {
 public:
  virtual ~PluginRegistrar() = default;
  virtual void add_action(ActionManifest manifest, ActionFactoryFn factory) = 0;
  virtual void add_resource_kind(std::shared_ptr<const ResourceKind> kind) = 0;
  virtual void add_information_type(InformationType type) = 0;

  // Registers T, which must derive from Action and declare `static ActionManifest manifest()`.
  template <class T>
  void add_action() {
    static_assert(std::is_base_of_v<Action, T>, "an action must derive from comutar::Action");
    static_assert(std::is_same_v<decltype(T::manifest()), ActionManifest>,
                  "an action must declare `static comutar::ActionManifest manifest()`");
    static_assert(std::is_default_constructible_v<T>, "an action must be default-constructible");
    add_action(T::manifest(), [] { return std::unique_ptr<Action>(new T()); });
  }
};

extern "C" {
// Layout frozen forever: the loader reads abi_version and entry_size before anything else.
struct ComutarPluginEntry {
  std::uint32_t abi_version;
  std::uint32_t entry_size;
  const char* plugin_name;
  // Returns 0 on success; otherwise writes a NUL-terminated reason into error[error_size].
  int (*register_plugin)(PluginRegistrar* registrar, char* error, std::size_t error_size) noexcept;
};
}

inline constexpr const char* kPluginEntrySymbol = "comutar_plugin_entry";

namespace detail {
int run_registration(void (*body)(PluginRegistrar&), PluginRegistrar* registrar, char* error,
                     std::size_t error_size) noexcept;
}

}  // namespace comutar

// COMUTAR_PLUGIN("my_plugin", registrar) { registrar.add_action<MyAction>(); }
#define COMUTAR_PLUGIN(PLUGIN_NAME, REGISTRAR)                                                    \
  static void comutar_plugin_register_(::comutar::PluginRegistrar& REGISTRAR);                    \
  static int comutar_plugin_trampoline_(::comutar::PluginRegistrar* r, char* e, std::size_t n) noexcept { \
    return ::comutar::detail::run_registration(&comutar_plugin_register_, r, e, n);               \
  }                                                                                               \
  extern "C" __attribute__((visibility("default"))) const ::comutar::ComutarPluginEntry*          \
  comutar_plugin_entry() noexcept {                                                               \
    static const ::comutar::ComutarPluginEntry entry{                                             \
        COMUTAR_PLUGIN_ABI_VERSION, static_cast<std::uint32_t>(sizeof(::comutar::ComutarPluginEntry)), \
        PLUGIN_NAME, &comutar_plugin_trampoline_};                                                \
    return &entry;                                                                                \
  }                                                                                               \
  static void comutar_plugin_register_(::comutar::PluginRegistrar& REGISTRAR)
