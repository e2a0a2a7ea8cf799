#include "confgate/runtime/loader.hpp"

#include "confgate/runtime/paths.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <set>
#include <system_error>

namespace confgate::runtime {
namespace fs = std::filesystem;

namespace {

std::string join_paths(const std::vector<fs::path>& paths, const char* separator = ", ") {
  std::string out;
  for (const auto& p : paths) out += (out.empty() ? "" : separator) + p.string();
  return out;
}

}  // namespace

PluginLibrary::PluginLibrary(fs::path file, void* handle, const confgate_plugin_descriptor* descriptor)
    : file_(std::move(file)), handle_(handle), descriptor_(descriptor) {}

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
        Manifest manifest = read_manifest(file);
        auto [it, inserted] = entries_.try_emplace(manifest.entry.name, Entry{manifest, {}});
        if (!inserted) {
          it->second.duplicates.push_back(file);
          diagnostics_.push_back("duplicate class name '" + manifest.entry.name + "' in " + file.string() +
                                 " (first declared in " + it->second.manifest.file.string() + ")");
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
  for (const auto& [name, entry] : entries_) out.push_back(ClassInfo{entry.manifest});
  return out;
}

const PluginLoader::Entry& PluginLoader::find(const std::string& class_name) const {
  const auto it = entries_.find(class_name);
  if (it == entries_.end()) {
    std::string available;
    for (const auto& [name, entry] : entries_)
      available += (available.empty() ? "" : ", ") + name;
    std::string message = "unknown plugin class '" + class_name + "'. Available: " +
                           (available.empty() ? "none" : available) + ". Searched: " + join_paths(search_path_) + ".";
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
    throw LibraryNotFoundError("library of plugin class '" + manifest.entry.name + "' not found; manifest " +
                               manifest.file.string() + " says path=\"" + manifest.library +
                               "\". Tried: " + join_paths(candidates) +
                               ". Fix: build/install the plugin library next to its manifest, or correct the "
                               "path attribute");

  std::lock_guard lock(mutex_);
  if (auto cached = libraries_[file].lock()) return cached;

  dlerror();
  void* handle = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* why = dlerror();
    throw LibraryLoadError("cannot load plugin library " + file.string() + " (class '" + manifest.entry.name +
                           "'): " + (why ? why : "unknown dlopen error") +
                           ". Fix: check its dependencies with `ldd " + file.string() +
                           "` and that it was built for this machine and this confgate version");
  }
  const auto close_and_throw = [&](auto error) {
    dlclose(handle);
    throw error;
  };
  void* symbol = dlsym(handle, CONFGATE_PLUGIN_ENTRY_SYMBOL);
  if (symbol == nullptr)
    close_and_throw(MissingEntryPointError(
        "plugin library " + file.string() + " does not export the entry point '" CONFGATE_PLUGIN_ENTRY_SYMBOL
        "'. Fix: add CONFGATE_EXPORT_PLUGIN(Class, Interface, \"" + manifest.entry.name +
        "\", ...) to one source file and build the library with confgate_add_plugin()"));
  const auto entry_fn = reinterpret_cast<confgate_plugin_entry_fn>(symbol);
  const confgate_plugin_descriptor* descriptor = entry_fn();
  if (descriptor == nullptr)
    close_and_throw(MissingEntryPointError("plugin library " + file.string() +
                                           " returned no descriptor from " CONFGATE_PLUGIN_ENTRY_SYMBOL
                                           ". Fix: use CONFGATE_EXPORT_PLUGIN to define the entry point"));
  if (descriptor->abi_version != CONFGATE_PLUGIN_ABI_VERSION)
    close_and_throw(AbiMismatchError(
        "plugin library " + file.string() + " was built for plugin ABI version " +
        std::to_string(descriptor->abi_version) + ", this runtime expects version " +
        std::to_string(CONFGATE_PLUGIN_ABI_VERSION) +
        ". Fix: rebuild the plugin against this confgate SDK (find_package(confgate))"));
  const std::string descriptor_name = descriptor->class_name ? descriptor->class_name : "";
  if (descriptor_name != manifest.entry.name)
    close_and_throw(DescriptorMismatchError(
        "manifest " + manifest.file.string() + ":" + std::to_string(manifest.entry.line) + " declares class '" +
        manifest.entry.name + "' but " + file.string() + " exports '" + descriptor_name +
        "'. Fix: make the manifest's name attribute and the CONFGATE_EXPORT_PLUGIN name agree"));
  const std::string descriptor_base = descriptor->base_class_type ? descriptor->base_class_type : "";
  if (descriptor_base != manifest.entry.base_class_type)
    close_and_throw(DescriptorMismatchError(
        "manifest " + manifest.file.string() + ":" + std::to_string(manifest.entry.line) + " says '" +
        manifest.entry.name + "' implements " + manifest.entry.base_class_type + " but the library implements " +
        descriptor_base + ". Fix: correct base_class_type in the manifest"));
  if (descriptor->create == nullptr || descriptor->configure == nullptr || descriptor->destroy == nullptr)
    close_and_throw(MissingEntryPointError("plugin library " + file.string() +
                                           " has an incomplete descriptor (create/configure/destroy missing). "
                                           "Fix: use CONFGATE_EXPORT_PLUGIN to define the entry point"));
  auto library = std::make_shared<PluginLibrary>(file, handle, descriptor);
  libraries_[file] = library;
  return library;
}

ClassDescription PluginLoader::describe(const std::string& class_name) {
  const Entry& entry = find(class_name);
  ClassDescription out;
  out.info = ClassInfo{entry.manifest};
  out.library = load(entry);
  const confgate_plugin_descriptor& d = out.library->descriptor();
  out.library_file = out.library->file();
  out.family = d.family;
  out.description = d.description ? d.description : "";
  out.parameters.assign(d.params, d.params + d.param_count);
  return out;
}

std::pair<void*, std::shared_ptr<PluginLibrary>> PluginLoader::create_raw(const std::string& class_name,
                                                                         std::uint32_t family,
                                                                         const char* base_class_type,
                                                                         const ParameterInputs& parameters) {
  const Entry& entry = find(class_name);
  const auto wrong_family = [&](const std::string& actual) {
    std::string same_family;
    for (const auto& [name, other] : entries_)
      if (other.manifest.entry.base_class_type == base_class_type)
        same_family += (same_family.empty() ? "" : ", ") + name;
    return WrongFamilyError("plugin class '" + class_name + "' implements " + actual + ", but a " +
                            sdk::family_label(family) + " (" + base_class_type + ") was requested. Fix: use one of: " +
                            (same_family.empty() ? "none found" : same_family));
  };
  if (entry.manifest.entry.base_class_type != base_class_type) throw wrong_family(entry.manifest.entry.base_class_type);

  std::shared_ptr<PluginLibrary> library = load(entry);
  const confgate_plugin_descriptor& d = library->descriptor();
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
  return {instance, std::move(library)};
}

}  // namespace confgate::runtime
