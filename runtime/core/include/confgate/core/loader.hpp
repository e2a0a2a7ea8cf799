// Finds plugin manifests on a search path, loads libraries on demand and
// creates configured instances. An instance keeps its library loaded: a
// library is unloaded only after the loader and every instance are gone.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "confgate/core/loader_errors.hpp"
#include "confgate/core/manifest.hpp"
#include "confgate/core/parameter_input.hpp"
#include "confgate/sdk/abi.hpp"
#include "confgate/sdk/family.hpp"

namespace confgate::core {

/// A dlopen()ed plugin library; closed when the last owner lets go.
class PluginLibrary {
 public:
  PluginLibrary(std::filesystem::path file, void* handle, const confgate_library_descriptor* descriptor);
  ~PluginLibrary();
  PluginLibrary(const PluginLibrary&) = delete;
  PluginLibrary& operator=(const PluginLibrary&) = delete;

  const std::filesystem::path& file() const noexcept { return file_; }
  const confgate_library_descriptor& descriptor() const noexcept { return *descriptor_; }
  /// The class's descriptor in the library's table, or nullptr.
  const confgate_class_descriptor* find_class(const std::string& class_name) const noexcept;
  /// "a, b" for messages.
  std::string class_names() const;

 private:
  std::filesystem::path file_;
  void* handle_;
  const confgate_library_descriptor* descriptor_;
};

/// Deleter that destroys the instance inside its own library, then releases
/// the library (so the code of the destructor is still mapped when it runs).
struct PluginDeleter {
  // mutable: unique_ptr::reset() keeps its deleter, and the library must be
  // released together with the instance, not when the handle object dies.
  mutable std::shared_ptr<PluginLibrary> library;
  void (*destroy)(void*) = nullptr;  // the class's thunk, inside `library`
  void operator()(void* instance) const noexcept {
    if (instance != nullptr && destroy != nullptr) destroy(instance);
    library.reset();
  }
};

template <typename T>
struct TypedPluginDeleter : PluginDeleter {
  void operator()(T* instance) const noexcept { PluginDeleter::operator()(static_cast<void*>(instance)); }
};

template <typename T>
using PluginPtr = std::unique_ptr<T, TypedPluginDeleter<T>>;

/// What `plugins list` shows per class.
struct ClassInfo {
  ManifestClass entry;  // this class
  Manifest manifest;    // its library's manifest (every class of it)
};

/// Descriptor contents once a library is loaded (`plugins describe`).
struct ClassDescription {
  ClassInfo info;
  std::filesystem::path library_file;
  std::uint32_t family = 0;
  std::string description;
  std::vector<confgate_param_spec> parameters;  // strings point into the loaded library
  std::shared_ptr<PluginLibrary> library;       // keeps the strings above valid
};

class PluginLoader {
 public:
  /// Scans every directory for *.xml manifests. Broken manifests and
  /// duplicate names do not stop the scan; they are reported by
  /// diagnostics() and raised when the affected class is requested.
  explicit PluginLoader(std::vector<std::filesystem::path> search_path);

  /// CONFGATE_PLUGIN_PATH entries (':'-separated), then the built-in
  /// directory next to the runtime library (build tree or install prefix),
  /// then the configured install directory if it differs.
  static std::vector<std::filesystem::path> default_search_path();

  const std::vector<std::filesystem::path>& search_path() const noexcept { return search_path_; }
  /// Classes found, sorted by name (duplicates appear once per manifest).
  std::vector<ClassInfo> classes() const;
  /// Problems found while scanning (malformed manifests, duplicates).
  const std::vector<std::string>& diagnostics() const noexcept { return diagnostics_; }

  ClassDescription describe(const std::string& class_name);

  template <typename Base>
  PluginPtr<Base> create(const std::string& class_name, const ParameterInputs& parameters = {}) {
    auto [instance, library, destroy] =
        create_raw(class_name, sdk::FamilyTraits<Base>::family, sdk::FamilyTraits<Base>::base_class_type, parameters);
    TypedPluginDeleter<Base> deleter;
    deleter.library = std::move(library);
    deleter.destroy = destroy;
    return PluginPtr<Base>(static_cast<Base*>(instance), std::move(deleter));
  }

 private:
  struct Entry {
    ManifestClass cls;
    Manifest manifest;
    std::vector<std::filesystem::path> duplicates;  // other manifests declaring the same name
  };
  struct Created {
    void* instance;
    std::shared_ptr<PluginLibrary> library;
    void (*destroy)(void*);
  };

  const Entry& find(const std::string& class_name) const;
  std::shared_ptr<PluginLibrary> load(const Entry& entry);
  // The entry's class in its library, checked against the manifest.
  const confgate_class_descriptor& class_of(const Entry& entry, const PluginLibrary& library) const;
  Created create_raw(const std::string& class_name, std::uint32_t family, const char* base_class_type,
                     const ParameterInputs& parameters);

  std::vector<std::filesystem::path> search_path_;
  std::map<std::string, Entry> entries_;
  std::vector<std::string> diagnostics_;
  std::vector<std::filesystem::path> broken_manifests_;
  std::mutex mutex_;
  std::map<std::filesystem::path, std::weak_ptr<PluginLibrary>> libraries_;
};

}  // namespace confgate::core
