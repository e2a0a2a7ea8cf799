// The one line a plugin library adds to become loadable:
//   CONFGATE_EXPORT_PLUGIN(Class, Interface, "lab/Name", "what it does", kParams)
// or, for a library of several classes,
//   CONFGATE_EXPORT_PLUGINS(
//       CONFGATE_PLUGIN_CLASS(ProxyA, confgate::sdk::ReliabilityProxy, "lab/A", "...", kParamsA),
//       CONFGATE_PLUGIN_CLASS(PolicyB, confgate::sdk::HoldPolicy, "lab/B", "...", kParamsB))
// Either emits the library's single exported C entry point (its descriptor
// table, with the ABI version and the toolchain tag) and the thunks that
// keep every C++ exception inside the plugin. Use one of them once per library.
#pragma once

#include <cstddef>
#include <cstring>
#include <exception>
#include <span>

#include "confgate/sdk/abi.hpp"
#include "confgate/sdk/family.hpp"
#include "confgate/sdk/parameters.hpp"
#include "confgate/sdk/toolchain.hpp"

namespace confgate::sdk::detail {

inline void copy_error(char* out, std::size_t size, const char* message) noexcept {
  if (out == nullptr || size == 0) return;
  std::strncpy(out, message, size - 1);
  out[size - 1] = '\0';
}

template <typename Class, typename Base>
void* create_thunk(char* error, std::size_t error_size) noexcept {
  try {
    Base* instance = new Class();
    return static_cast<void*>(instance);
  } catch (const std::exception& e) {
    copy_error(error, error_size, e.what());
  } catch (...) {
    copy_error(error, error_size, "non-standard exception");
  }
  return nullptr;
}

template <typename Base>
int configure_thunk(void* instance, const void* parameters, char* error, std::size_t error_size) noexcept {
  try {
    static_cast<Base*>(instance)->configure(*static_cast<const ParameterSet*>(parameters));
    return 0;
  } catch (const std::exception& e) {
    copy_error(error, error_size, e.what());
  } catch (...) {
    copy_error(error, error_size, "non-standard exception");
  }
  return 1;
}

template <typename Base>
void destroy_thunk(void* instance) noexcept {
  delete static_cast<Base*>(instance);  // virtual destructor runs the plugin's
}

template <typename Class, typename Base>
constexpr confgate_class_descriptor make_class(const char* class_name, const char* description,
                                               std::span<const confgate_param_spec> params) noexcept {
  static_assert(std::is_base_of_v<Base, Class>, "plugin class must derive from its interface");
  return confgate_class_descriptor{
      FamilyTraits<Base>::family,
      class_name,
      FamilyTraits<Base>::base_class_type,
      description,
      params.data(),
      static_cast<std::uint32_t>(params.size()),
      &create_thunk<Class, Base>,
      &configure_thunk<Base>,
      &destroy_thunk<Base>,
  };
}

}  // namespace confgate::sdk::detail

namespace confgate::sdk {
/// PARAMS argument for a plugin class without parameters.
inline constexpr std::span<const confgate_param_spec> no_parameters{};
}  // namespace confgate::sdk

/// One entry of CONFGATE_EXPORT_PLUGINS. PARAMS is an array of
/// confgate_param_spec, or confgate::sdk::no_parameters.
#define CONFGATE_PLUGIN_CLASS(CLASS, BASE, CLASS_NAME, DESCRIPTION, PARAMS) \
  ::confgate::sdk::detail::make_class<CLASS, BASE>(CLASS_NAME, DESCRIPTION, \
                                                   std::span<const confgate_param_spec>(PARAMS))

#define CONFGATE_EXPORT_PLUGINS(...)                                                                                   \
  extern "C" __attribute__((visibility("default"))) const confgate_library_descriptor* confgate_plugin_entry(void) {   \
    static const confgate_class_descriptor classes[] = {__VA_ARGS__};                                                  \
    static const confgate_library_descriptor library{CONFGATE_PLUGIN_ABI_VERSION,                                      \
                                                     static_cast<std::uint32_t>(sizeof(classes) / sizeof(classes[0])), \
                                                     CONFGATE_TOOLCHAIN_TAG, classes};                                 \
    return &library;                                                                                                   \
  }

#define CONFGATE_EXPORT_PLUGIN(CLASS, BASE, CLASS_NAME, DESCRIPTION, PARAMS) \
  CONFGATE_EXPORT_PLUGINS(CONFGATE_PLUGIN_CLASS(CLASS, BASE, CLASS_NAME, DESCRIPTION, PARAMS))
