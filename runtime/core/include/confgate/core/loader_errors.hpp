// Typed errors of the plugin loader. Every message says what failed and how
// to fix it, so it can be shown to a user as is.
#pragma once

#include <stdexcept>
#include <string>

namespace confgate::core {

class PluginError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The manifest's library file is not where the manifest says (lists the paths tried).
class LibraryNotFoundError : public PluginError {
  using PluginError::PluginError;
};
/// dlopen() refused the file (carries dlerror()'s text).
class LibraryLoadError : public PluginError {
  using PluginError::PluginError;
};
/// The library has no confgate_plugin_entry symbol.
class MissingEntryPointError : public PluginError {
  using PluginError::PluginError;
};
/// Built against another plugin ABI (expected vs found).
class AbiMismatchError : public PluginError {
  using PluginError::PluginError;
};
/// Built with another standard library, dual-ABI setting or SDK (both tags named).
class ToolchainMismatchError : public PluginError {
  using PluginError::PluginError;
};
/// The class exists but implements another interface than requested.
class WrongFamilyError : public PluginError {
  using PluginError::PluginError;
};
/// No manifest on the search path declares the name (lists those that exist).
class UnknownClassError : public PluginError {
  using PluginError::PluginError;
};
/// The plugin's constructor threw (carries its message).
class FactoryError : public PluginError {
  using PluginError::PluginError;
};
/// Two manifests on the search path declare the same class name.
class DuplicateClassError : public PluginError {
  using PluginError::PluginError;
};
/// A manifest is not well-formed or misses a required attribute (file and line).
class ManifestError : public PluginError {
  using PluginError::PluginError;
};
/// The manifest and the library's descriptor disagree (class name, base class).
class DescriptorMismatchError : public PluginError {
  using PluginError::PluginError;
};
/// A parameter is unknown, of the wrong type, or out of range; or configure() rejected it.
class ParameterError : public PluginError {
  using PluginError::PluginError;
};

}  // namespace confgate::core
