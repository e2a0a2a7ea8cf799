#include "confgate/core/manifest.hpp"

#include <tinyxml2.h>

#include <string_view>

#include "confgate/core/loader_errors.hpp"

namespace confgate::core {
namespace {

[[noreturn]] void fail(const std::filesystem::path& file, int line, const std::string& what) {
  throw ManifestError("malformed plugin manifest " + file.string() + ":" + std::to_string(line) + ": " + what +
                      ". Fix: a manifest is <library path=\"LIB\"><class name=\"pkg/Class\" type=\"C++ type\" "
                      "base_class_type=\"confgate::sdk::Interface\"><description>...</description></class>"
                      "(one <class> per exported class)</library> (schema: share/confgate/plugin_manifest.xsd)");
}

std::string required_attribute(const tinyxml2::XMLElement& element, const char* name,
                               const std::filesystem::path& file) {
  const char* value = element.Attribute(name);
  if (value == nullptr || std::string_view(value).empty())
    fail(file, element.GetLineNum(), std::string("<") + element.Name() + "> has no '" + name + "' attribute");
  return value;
}

}  // namespace

Manifest read_manifest(const std::filesystem::path& file) {
  tinyxml2::XMLDocument document;
  const tinyxml2::XMLError status = document.LoadFile(file.c_str());
  if (status == tinyxml2::XML_ERROR_FILE_NOT_FOUND || status == tinyxml2::XML_ERROR_FILE_COULD_NOT_BE_OPENED)
    throw ManifestError("cannot open plugin manifest " + file.string() + ". Fix: check the path and permissions");
  if (status != tinyxml2::XML_SUCCESS) {
    const char* detail = document.ErrorStr();
    fail(file, document.ErrorLineNum(), std::string("XML error: ") + (detail ? detail : "unknown"));
  }
  const tinyxml2::XMLElement* library = document.RootElement();
  if (library == nullptr) fail(file, 1, "the document is empty");
  if (std::string_view(library->Name()) != "library")
    fail(file, library->GetLineNum(), std::string("root element is <") + library->Name() + ">, expected <library>");

  Manifest manifest;
  manifest.file = file;
  manifest.library = required_attribute(*library, "path", file);

  if (library->FirstChildElement("class") == nullptr)
    fail(file, library->GetLineNum(), "<library> declares no <class>");
  for (const auto* child = library->FirstChildElement(); child != nullptr; child = child->NextSiblingElement())
    if (std::string_view(child->Name()) != "class")
      fail(file, child->GetLineNum(), std::string("unexpected element <") + child->Name() + "> in <library>");

  for (const auto* element = library->FirstChildElement("class"); element != nullptr;
       element = element->NextSiblingElement("class")) {
    ManifestClass entry;
    entry.name = required_attribute(*element, "name", file);
    entry.type = required_attribute(*element, "type", file);
    entry.base_class_type = required_attribute(*element, "base_class_type", file);
    entry.line = element->GetLineNum();
    if (const auto* description = element->FirstChildElement("description"); description && description->GetText())
      entry.description = description->GetText();
    for (const auto& earlier : manifest.classes)
      if (earlier.name == entry.name)
        fail(file, entry.line,
             "class '" + entry.name + "' is declared twice (first on line " + std::to_string(earlier.line) + ")");
    manifest.classes.push_back(std::move(entry));
  }
  return manifest;
}

std::vector<std::filesystem::path> library_candidates(const Manifest& manifest) {
  const std::filesystem::path written(manifest.library);
  const std::filesystem::path base = written.is_absolute() ? written : manifest.file.parent_path() / written;
  const std::string name = base.filename().string();
  if (name.size() > 3 && (name.ends_with(".so") || name.find(".so.") != std::string::npos)) return {base};
  return {base.parent_path() / ("lib" + name + ".so"), base.parent_path() / (name + ".so"), base};
}

}  // namespace confgate::core
