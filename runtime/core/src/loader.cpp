#include "confgate/core/loader.hpp"

#include "confgate/core/paths.hpp"

#include <dlfcn.h>

#include "confgate/sdk/toolchain.hpp"

#include <algorithm>
#include <array>
#include <cstdlib>
#include <set>
#include <system_error>

namespace confgate::core {
namespace fs = std::filesystem;

namespace {

std::string join_paths(const std::vector<fs::path>& paths, const char* separator = ", ") {
  std::string out;
  for (const auto& p : paths) out += (out.empty() ? "" : separator) + p.string();
  return out;
}

// "compiler;stdlib;sdk-N": the fields after the compiler must agree (the
// compiler families share the Itanium C++ ABI; the standard library types
// inside ParameterSet and the SDK's vtables do not survive a mismatch).
std::string binary_part(const std::string& tag) {
  const auto first = tag.find(';');
  return first == std::string::npos ? tag : tag.substr(first + 1);
}

}  // namespace

PluginLibrary::PluginLibrary(fs::path file, void* handle, const confgate_library_descriptor* descriptor)
    : file_(std::move(file)), handle_(handle), descriptor_(descriptor) {}

const confgate_class_descriptor* PluginLibrary::find_class(const std::string& class_name) const noexcept {
  for (std::uint32_t i = 0; i < descriptor_->class_count; ++i) {
    const confgate_class_descriptor& c = descriptor_->classes[i];
    if (c.class_name != nullptr && class_name == c.class_name) return &c;
  }
  return nullptr;
}

std::string PluginLibrary::class_names() const {
  std::string out;
  for (std::uint32_t i = 0; i < descriptor_->class_count; ++i) {
    const char* name = descriptor_->classes[i].class_name;
    out += (out.empty() ? "" : ", ") + std::string(name ? name : "(unnamed)");
  }
  return out.empty() ? "none" : out;
}

PluginLibrary::~PluginLibrary() {
  if (handle_ != nullptr) dlclose(handle_);
}

std::vector<fs::path> PluginLoader::default_search_path() {
  std::vector<fs::path> path;
  if (const char* env = std::getenv("CONFGATE_PLUGIN_PATH"); env != nullptr) {
    std::string value(env);
    std::size_t start = 0;
    while (start <= value.size()) {
      const std::size_t end = std::min(value.find(':', start), value.size());
      if (end > start) path.emplace_back(value.substr(start, end - start));
      start = end + 1;
    }
  }
  if (const fs::path dir = runtime_library_directory(); !dir.empty()) path.push_back(dir / "confgate" / "plugins");
  path.emplace_back(CONFGATE_INSTALL_PLUGIN_DIR);
  return path;
}

PluginLoader::PluginLoader(std::vector<fs::path> search_path) : search_path_(std::move(search_path)) {
  std::set<fs::path> seen_dirs;
  for (const fs::path& dir : search_path_) {
    std::error_code ec;
    const fs::path canonical = fs::canonical(dir, ec);
    if (ec || !fs::is_directory(canonical) || !seen_dirs.insert(canonical).second) continue;
    std::vector<fs::path> manifests;
    for (const auto& item : fs::directory_iterator(canonical, ec))
      if (item.is_regular_file() && item.path().extension() == ".xml") manifests.push_back(item.path());
    std::sort(manifests.begin(), manifests.end());
    for (const fs::path& file : manifests) {
      try {
        const Manifest manifest = read_manifest(file);
        for (const ManifestClass& cls : manifest.classes) {
          auto [it, inserted] = entries_.try_emplace(cls.name, Entry{cls, manifest, {}});
          if (!inserted) {
            it->second.duplicates.push_back(file);
            diagnostics_.push_back("duplicate class name '" + cls.name + "' in " + file.string() +
                                   " (first declared in " + it->second.manifest.file.string() + ")");
          }
        }
      } catch (const ManifestError& e) {
        diagnostics_.emplace_back(e.what());
        broken_manifests_.push_back(file);
      }
    }
  }
}

std::vector<ClassInfo> PluginLoader::classes() const {
  std::vector<ClassInfo> out;
  for (const auto& [name, entry] : entries_) out.push_back(ClassInfo{entry.cls, entry.manifest});
  return out;
}

const PluginLoader::Entry& PluginLoader::find(const std::string& class_name) const {
  const auto it = entries_.find(class_name);
  if (it == entries_.end()) {
    std::string available;
    for (const auto& [name, entry] : entries_) available += (available.empty() ? "" : ", ") + name;
    std::string message = "unknown plugin class '" + class_name +
                          "'. Available: " + (available.empty() ? "none" : available) +
                          ". Searched: " + join_paths(search_path_) + ".";
    if (!broken_manifests_.empty())
      message += " Malformed manifests skipped (one may declare it): " + join_paths(broken_manifests_) + ".";
    message += " Fix: check the spelling, or add the directory holding the plugin's manifest to CONFGATE_PLUGIN_PATH";
    throw UnknownClassError(message);
  }
  if (!it->second.duplicates.empty()) {
    std::vector<fs::path> all{it->second.manifest.file};
    all.insert(all.end(), it->second.duplicates.begin(), it->second.duplicates.end());
    throw DuplicateClassError("plugin class '" + class_name + "' is declared by " + std::to_string(all.size()) +
                              " manifests: " + join_paths(all) +
                              ". Fix: rename the class in one of them, or remove one directory from "
                              "CONFGATE_PLUGIN_PATH");
  }
  return it->second;
}

std::shared_ptr<PluginLibrary> PluginLoader::load(const Entry& entry) {
  const Manifest& manifest = entry.manifest;
  const std::vector<fs::path> candidates = library_candidates(manifest);
  fs::path file;
  for (const fs::path& candidate : candidates) {
    std::error_code ec;
    if (fs::is_regular_file(candidate, ec)) {
      file = fs::canonical(candidate, ec);
      break;
    }
  }
  if (file.empty())
    throw LibraryNotFoundError("library of plugin class '" + entry.cls.name + "' not found; manifest " +
                               manifest.file.string() + " says path=\"" + manifest.library +
                               "\". Tried: " + join_paths(candidates) +
                               ". Fix: build/install the plugin library next to its manifest, or correct the "
                               "path attribute");

  std::lock_guard lock(mutex_);
  if (auto cached = libraries_[file].lock()) return cached;

  dlerror();
  // RTLD_NODELETE: a plugin library stays mapped until the process exits, so
  // a thread a plugin left running never executes unmapped code at unload.
  void* handle = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
  if (handle == nullptr) {
    const char* why = dlerror();
    throw LibraryLoadError("cannot load plugin library " + file.string() + " (class '" + entry.cls.name +
                           "'): " + (why ? why : "unknown dlopen error") + ". Fix: check its dependencies with `ldd " +
                           file.string() + "` and that it was built for this machine and this confgate version");
  }
  const auto close_and_throw = [&](auto error) {
    dlclose(handle);
    throw error;
  };
  void* symbol = dlsym(handle, CONFGATE_PLUGIN_ENTRY_SYMBOL);
  if (symbol == nullptr)
    close_and_throw(MissingEntryPointError(
        "plugin library " + file.string() +
        " does not export the entry point '" CONFGATE_PLUGIN_ENTRY_SYMBOL
        "'. Fix: add CONFGATE_EXPORT_PLUGIN(Class, Interface, \"" +
        entry.cls.name + "\", ...) to one source file and build the library with confgate_add_plugin()"));
  const auto entry_fn = reinterpret_cast<confgate_plugin_entry_fn>(symbol);
  const confgate_library_descriptor* descriptor = entry_fn();
  if (descriptor == nullptr)
    close_and_throw(MissingEntryPointError("plugin library " + file.string() +
                                           " returned no descriptor from " CONFGATE_PLUGIN_ENTRY_SYMBOL
                                           ". Fix: use CONFGATE_EXPORT_PLUGIN to define the entry point"));
  if (descriptor->abi_version != CONFGATE_PLUGIN_ABI_VERSION)
    close_and_throw(AbiMismatchError("plugin library " + file.string() + " was built for plugin ABI version " +
                                     std::to_string(descriptor->abi_version) + ", this runtime expects version " +
                                     std::to_string(CONFGATE_PLUGIN_ABI_VERSION) +
                                     ". Fix: rebuild the plugin against this confgate SDK (find_package(confgate))"));
  const std::string theirs = descriptor->toolchain ? descriptor->toolchain : "(none)";
  const std::string ours = CONFGATE_TOOLCHAIN_TAG;
  if (binary_part(theirs) != binary_part(ours))
    close_and_throw(ToolchainMismatchError(
        "plugin library " + file.string() + " was built with toolchain '" + theirs + "', this runtime with '" + ours +
        "' (compiler;standard library/dual ABI;SDK): their standard library types and vtables are not "
        "compatible. Fix: rebuild the plugin with the runtime's standard library and "
        "_GLIBCXX_USE_CXX11_ABI setting against this SDK (find_package(confgate))"));
  if (descriptor->class_count == 0 || descriptor->classes == nullptr)
    close_and_throw(MissingEntryPointError("plugin library " + file.string() +
                                           " exports an empty class table. Fix: use CONFGATE_EXPORT_PLUGIN(S)"));
  auto library = std::make_shared<PluginLibrary>(file, handle, descriptor);
  libraries_[file] = library;
  return library;
}

const confgate_class_descriptor& PluginLoader::class_of(const Entry& entry, const PluginLibrary& library) const {
  const std::string where = "manifest " + entry.manifest.file.string() + ":" + std::to_string(entry.cls.line);
  const confgate_class_descriptor* d = library.find_class(entry.cls.name);
  if (d == nullptr)
    throw DescriptorMismatchError(
        where + " declares class '" + entry.cls.name + "' but " + library.file().string() + " exports " +
        library.class_names() + ". Fix: make the manifest's name attribute and the CONFGATE_EXPORT_PLUGIN name agree");
  const std::string base = d->base_class_type ? d->base_class_type : "";
  if (base != entry.cls.base_class_type)
    throw DescriptorMismatchError(where + " says '" + entry.cls.name + "' implements " + entry.cls.base_class_type +
                                  " but the library implements " + base +
                                  ". Fix: correct base_class_type in the manifest");
  if (d->create == nullptr || d->configure == nullptr || d->destroy == nullptr)
    throw MissingEntryPointError("plugin library " + library.file().string() + " has an incomplete descriptor for '" +
                                 entry.cls.name +
                                 "' (create/configure/destroy missing). "
                                 "Fix: use CONFGATE_EXPORT_PLUGIN to define the entry point");
  return *d;
}

ClassDescription PluginLoader::describe(const std::string& class_name) {
  const Entry& entry = find(class_name);
  ClassDescription out;
  out.info = ClassInfo{entry.cls, entry.manifest};
  out.library = load(entry);
  const confgate_class_descriptor& d = class_of(entry, *out.library);
  out.library_file = out.library->file();
  out.family = d.family;
  out.description = d.description ? d.description : "";
  out.parameters.assign(d.params, d.params + d.param_count);
  return out;
}

PluginLoader::Created PluginLoader::create_raw(const std::string& class_name, std::uint32_t family,
                                               const char* base_class_type, const ParameterInputs& parameters) {
  const Entry& entry = find(class_name);
  const auto wrong_family = [&](const std::string& actual) {
    std::string same_family;
    for (const auto& [name, other] : entries_)
      if (other.cls.base_class_type == base_class_type) same_family += (same_family.empty() ? "" : ", ") + name;
    return WrongFamilyError("plugin class '" + class_name + "' implements " + actual + ", but a " +
                            sdk::family_label(family) + " (" + base_class_type +
                            ") was requested. Fix: use one of: " + (same_family.empty() ? "none found" : same_family));
  };
  if (entry.cls.base_class_type != base_class_type) throw wrong_family(entry.cls.base_class_type);

  std::shared_ptr<PluginLibrary> library = load(entry);
  const confgate_class_descriptor& d = class_of(entry, *library);
  if (d.family != family) throw wrong_family(sdk::family_label(d.family));

  const sdk::ParameterSet set = build_parameter_set(class_name, d.params, d.param_count, parameters);
  std::array<char, 1024> error{};
  void* instance = d.create(error.data(), error.size());
  if (instance == nullptr)
    throw FactoryError("the constructor of plugin class '" + class_name + "' (" + library->file().string() +
                       ") failed: " + error.data() + ". Fix: see the plugin's documentation for what it needs");
  if (d.configure(instance, &set, error.data(), error.size()) != 0) {
    d.destroy(instance);
    throw ParameterError("plugin class '" + class_name + "' rejected its parameters: " + std::string(error.data()) +
                         ". Fix: see `confgate plugins describe " + class_name + "`");
  }
  return {instance, std::move(library), d.destroy};
}

}  // namespace confgate::core
