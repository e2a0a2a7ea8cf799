#include "confgate/io/output_file.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <iostream>
#include <stdexcept>
#include <system_error>

#include "confgate/core/input_error.hpp"

namespace confgate::io {

using namespace confgate::core;
namespace fs = std::filesystem;

bool is_stream_target(const fs::path& path) {
  if (path == "-") return true;
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return false;
  return S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode);
}

OutputFile::OutputFile(fs::path target) : target_(std::move(target)) {
  if (target_ == "-") {
    out_ = &std::cout;
  } else if (is_stream_target(target_)) {
    file_.open(target_, std::ios::out);  // in place: a device or pipe stays what it is
    if (!file_) throw std::runtime_error("cannot write " + target_.string() + " (permissions?)");
    out_ = &file_;
  } else {
    if (fs::is_directory(target_)) throw std::runtime_error("cannot write " + target_.string() + ": it is a directory");
    temporary_ = target_;
    temporary_ += ".tmp." + std::to_string(::getpid());
    file_.open(temporary_, std::ios::out | std::ios::trunc);
    if (!file_) throw std::runtime_error("cannot write " + target_.string() + " (is the directory writable?)");
    out_ = &file_;
  }
  out_->precision(17);
}

OutputFile::~OutputFile() {
  if (!committed_ && !temporary_.empty()) {
    file_.close();
    std::error_code ec;
    fs::remove(temporary_, ec);
  }
}

void OutputFile::commit() {
  out_->flush();
  if (!*out_) throw std::runtime_error("writing " + target_.string() + " failed (disk full or closed pipe?)");
  if (!temporary_.empty()) {
    file_.close();
    if (!file_) throw std::runtime_error("writing " + target_.string() + " failed (disk full?)");
    fs::rename(temporary_, target_);
  } else if (file_.is_open()) {
    file_.close();
  }
  committed_ = true;
}

namespace {
bool same_file(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec);  // also hard links
  return fs::weakly_canonical(a, ec) == fs::weakly_canonical(b, ec);
}
bool exempt(const NamedPath& p) { return p.path.empty() || is_stream_target(p.path); }
}  // namespace

void check_distinct_paths(std::span<const NamedPath> inputs, std::span<const NamedPath> outputs) {
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    if (exempt(outputs[i])) continue;
    for (const auto& in : inputs)
      if (!exempt(in) && same_file(outputs[i].path, in.path))
        throw InputError(outputs[i].path, 0, "",
                         "the output of " + outputs[i].name + " is the same file as " + in.name + " (" +
                             in.path.string() + "): writing it would destroy the input; choose another output");
    for (std::size_t j = 0; j < i; ++j)
      if (!exempt(outputs[j]) && same_file(outputs[i].path, outputs[j].path))
        throw InputError(outputs[i].path, 0, "",
                         "the output of " + outputs[i].name + " is the same file as that of " + outputs[j].name +
                             ": one output would overwrite the other");
  }
}

}  // namespace confgate::io
