// The binary contract between the runtime and a plugin library: one C table
// of classes per library, reached through one exported C function.
#pragma once

#include <cstddef>
#include <cstdint>

extern "C" {

/// Bumped whenever a descriptor's layout or an interface's vtable changes.
/// abi_version is the library descriptor's first field so a mismatch is
/// detectable before any other field is read (version 1 returned a single
/// class descriptor whose first field was also the version; version 3 gave
/// predictors a per-stream context and an uncertainty, and Observation the
/// oriented box).
#define CONFGATE_PLUGIN_ABI_VERSION 3u

/// Name of the single exported entry point of every plugin library.
#define CONFGATE_PLUGIN_ENTRY_SYMBOL "confgate_plugin_entry"

enum confgate_plugin_family : std::uint32_t {
  CONFGATE_FAMILY_RELIABILITY_PROXY = 1,
  CONFGATE_FAMILY_HOLD_POLICY = 2,
  CONFGATE_FAMILY_HEADING_PREDICTOR = 3,
  CONFGATE_FAMILY_DETECTION_SOURCE = 4,
};

enum confgate_param_kind : std::uint32_t {
  CONFGATE_PARAM_NUMBER = 0,   // double
  CONFGATE_PARAM_INTEGER = 1,  // int64
  CONFGATE_PARAM_BOOLEAN = 2,
  CONFGATE_PARAM_STRING = 3,
};

/// What a parameter is to the evaluation harness. A proxy declares at most
/// one threshold: the parameter a calibration may sweep, and in which
/// direction its verdict value passes.
enum confgate_param_role : std::uint32_t {
  CONFGATE_ROLE_PLAIN = 0,
  CONFGATE_ROLE_THRESHOLD_PASS_AT_OR_ABOVE = 1,  // pass iff value >= threshold (e.g. box area)
  CONFGATE_ROLE_THRESHOLD_PASS_AT_OR_BELOW = 2,  // pass iff value <= threshold (e.g. rolling std)
};

/// One declared parameter; the runtime validates user input against it
/// before the plugin's configure() runs.
struct confgate_param_spec {
  const char* name;
  std::uint32_t kind;         // confgate_param_kind
  const char* default_value;  // textual default, parsed like user input
  const char* unit;           // "" when dimensionless
  const char* description;
  double min_value;    // inclusive bounds for number/integer;
  double max_value;    // +-infinity when unbounded
  std::uint32_t role;  // confgate_param_role; 0 (plain) when omitted
};

/// One class a library provides.
struct confgate_class_descriptor {
  std::uint32_t family;         // confgate_plugin_family
  const char* class_name;       // lookup name, e.g. "confgate/AreaProxy"
  const char* base_class_type;  // e.g. "confgate::sdk::ReliabilityProxy"
  const char* description;
  const confgate_param_spec* params;
  std::uint32_t param_count;
  // Factory: returns the base-class pointer as void*, or nullptr with a
  // message in `error` when the constructor threw.
  void* (*create)(char* error, std::size_t error_size);
  // Applies a validated confgate::sdk::ParameterSet; returns 0 on success,
  // non-zero with a message when the plugin rejected the parameters.
  int (*configure)(void* instance, const void* parameter_set, char* error, std::size_t error_size);
  void (*destroy)(void* instance);
};

/// What the entry point returns: every class of the library.
struct confgate_library_descriptor {
  std::uint32_t abi_version;  // must stay first
  std::uint32_t class_count;
  const char* toolchain;  // CONFGATE_TOOLCHAIN_TAG of the library's build
  const confgate_class_descriptor* classes;
};

typedef const confgate_library_descriptor* (*confgate_plugin_entry_fn)(void);

}  // extern "C"
