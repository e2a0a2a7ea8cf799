// Plugin manifests: one XML file per plugin library, pluginlib style, one
// <class> per class the library exports.
//   <library path="confgate_area_proxy">
//     <class name="confgate/AreaProxy" type="..." base_class_type="...">
//       <description>...</description>
//     </class>
//   </library>
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace confgate::core {

struct ManifestClass {
  std::string name;             // lookup name used in configs
  std::string type;             // C++ implementation type
  std::string base_class_type;  // interface it implements
  std::string description;
  int line = 0;  // line of the <class> element
};

struct Manifest {
  std::filesystem::path file;
  std::string library;                 // the path attribute as written
  std::vector<ManifestClass> classes;  // at least one, names distinct
};

/// Parses one manifest; throws ManifestError naming file and line.
Manifest read_manifest(const std::filesystem::path& file);

/// Candidate files for a manifest's library attribute, in the order tried:
/// "name" -> dir/name, dir/libname.so, dir/name.so (an absolute path is kept).
std::vector<std::filesystem::path> library_candidates(const Manifest& manifest);

}  // namespace confgate::core
