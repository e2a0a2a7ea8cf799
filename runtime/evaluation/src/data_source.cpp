#include "confgate/evaluation/data_source.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "confgate/core/features.hpp"
#include "confgate/core/text.hpp"
#include "confgate/evaluation/ann_training.hpp"
#include "confgate/io/csv.hpp"
#include "confgate/io/detections_csv.hpp"
#include "confgate/io/dut_import.hpp"
#include "confgate/io/output_file.hpp"
#include "confgate/io/replay_input.hpp"
#include "confgate/sdk/detection_source.hpp"
#include "fnv1a.hpp"

namespace confgate::evaluation {

using namespace confgate::core;
using namespace confgate::io;
namespace fs = std::filesystem;

namespace {

// Bump when what a cache entry holds, or how it is made, changes.
constexpr int kCacheFormat = 3;  // 3: DUT rows carry box_angle, box_elongation, speed_gt
constexpr const char* kChecksums = "checksums.txt";

std::uint64_t hash_file(std::uint64_t h, const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + file.string());
  char buffer[1 << 16];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) h = fnv1a(h, buffer, static_cast<std::size_t>(in.gcount()));
  return h;
}

std::string hex(std::uint64_t v) {
  char b[17];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(v));
  return b;
}

// A build is known by its files' content: a rebuilt (or tampered) simulator
// or trainer makes a new cache entry instead of reusing data it did not make,
// whatever its size and modification time.
std::string build_identity(const fs::path& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) return file.string() + ":unknown";
  return file.string() + ":" + hex(hash_file(kFnv1aBasis, file));
}

/// A cache entry: complete when its marker exists. Built in a private
/// folder and renamed into place, so a crash or a concurrent eval never
/// leaves a half-written entry behind.
class CacheEntry {
 public:
  CacheEntry(const fs::path& cache, const std::string& id, const std::string& key_text)
      : final_(cache / (id + "-" + hex(fnv1a(kFnv1aBasis, key_text.data(), key_text.size())))), key_text_(key_text) {}
  bool complete() const { return fs::exists(final_ / "complete"); }
  /// Complete, and every file as it was when the entry was made (the
  /// checksums it was published with): a cached file changed since is never
  /// served.
  bool usable() const {
    if (!complete()) return false;
    std::ifstream sums(final_ / kChecksums);
    std::string name, sum;
    int files = 0;
    while (sums >> name >> sum) {
      ++files;
      std::error_code ec;
      if (!fs::is_regular_file(final_ / name, ec) || hex(hash_file(kFnv1aBasis, final_ / name)) != sum) return false;
    }
    return files > 0;
  }
  const fs::path& dir() const noexcept { return final_; }
  fs::path building() {
    if (fs::exists(final_) && !usable()) fs::remove_all(final_);  // a changed or half-made entry is made again
    building_ = final_.string() + ".building-" + std::to_string(::getpid());
    fs::remove_all(building_);
    fs::create_directories(building_);
    return building_;
  }
  void publish() {
    {
      std::vector<fs::path> files;
      for (const auto& e : fs::directory_iterator(building_))
        if (e.is_regular_file()) files.push_back(e.path().filename());
      std::sort(files.begin(), files.end());
      std::ofstream sums(building_ / kChecksums);
      for (const auto& f : files) sums << f.string() << " " << hex(hash_file(kFnv1aBasis, building_ / f)) << "\n";
      if (!sums) throw std::runtime_error("cannot write the cache entry " + building_.string());
    }
    {
      std::ofstream key(building_ / "key.txt");
      key << key_text_;
      std::ofstream marker(building_ / "complete");
      marker << "1\n";
      if (!key || !marker) throw std::runtime_error("cannot write the cache entry " + building_.string());
    }
    std::error_code ec;
    fs::rename(building_, final_, ec);
    if (ec) {  // another eval finished the same entry first: keep that one
      fs::remove_all(building_, ec);
      if (!complete()) throw std::runtime_error("cannot move the cache entry into " + final_.string());
    }
  }

 private:
  fs::path final_, building_;
  std::string key_text_;
};

predictors::AnnTrainingOptions training_options(int iterations) {
  predictors::AnnTrainingOptions o;  // as the embedded default's: 48-48, fitted to convergence
  o.validation_fraction = 0.0;       // one run to `iterations`, as the embedded model's
  o.max_iterations = iterations;
  o.epsilon = 1e-10;
  o.seed = 1;
  return o;
}

void train_on_every_row(const fs::path& training_csv, int iterations, const fs::path& model_file) {
  const ReplayInput input = read_replay_input(training_csv, {.require_theta_hat = false});
  std::vector<std::size_t> rows(input.rows.size());
  for (std::size_t r = 0; r < rows.size(); ++r) rows[r] = r;
  train_ann_model(input, rows, training_options(iterations), model_file);
}

// One vision-mode tour, the rows `confgate sim --mode vision` writes (frames without a box are left out).
void simulate_vision(PluginLoader& loader, int frames, std::uint64_t seed, const fs::path& out_csv) {
  ParameterInputs p;
  const auto set = [&](const char* k, const std::string& v) { p[k] = ParameterInput{v, "experiment.vision"}; };
  set("scenario", "tour");
  set("frames", std::to_string(frames));
  set("seed", std::to_string(seed));
  set("mode", "vision");
  auto source = loader.create<sdk::DetectionSource>("confgate/SimulatedCamera", p);
  OutputFile writer(out_csv);
  auto& out = writer.stream();
  const DetectionCsvColumns columns{.theta_gt = true, .theta_hat = false};
  write_detection_csv_header(out, columns);
  sdk::Detection d;
  for (;;) {
    const sdk::SourceStatus status = source->next(d);
    if (status == sdk::SourceStatus::kEnd) break;
    if (status == sdk::SourceStatus::kError) throw std::runtime_error(source->error_message());
    if (has_box(d)) write_detection_csv_row(out, d, features_of(d), columns, std::nan(""));
  }
  writer.commit();
}

fs::path self_executable() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : p;
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

fs::path default_cache_directory() {
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) return fs::path(xdg) / "confgate" / "eval";
  if (const char* home = std::getenv("HOME"); home && *home) return fs::path(home) / ".cache" / "confgate" / "eval";
  return fs::temp_directory_path() / "confgate-cache" / "eval";
}

PreparedSource prepare_vision_source(const VisionSourceSettings& s, int iterations, const fs::path& cache,
                                     PluginLoader& loader, const StageReporter& say) {
  const auto start = std::chrono::steady_clock::now();
  if (s.frames < 10 || s.training_frames < 10)
    throw std::invalid_argument("experiment.vision: frames and training_frames need at least 10 frames each");
  if (s.seed == s.training_seed)
    throw std::invalid_argument(
        "experiment.vision: seed and training_seed must differ (the training tour would be "
        "the evaluated one)");
  std::ostringstream key;
  key << "vision format=" << kCacheFormat << " frames=" << s.frames << " seed=" << s.seed
      << " training_frames=" << s.training_frames << " training_seed=" << s.training_seed
      << " iterations=" << iterations << "\n"
      << build_identity(loader.describe("confgate/SimulatedCamera").library_file) << "\n"
      << build_identity(self_executable()) << "\n";
  CacheEntry entry(cache, "vision", key.str());
  PreparedSource out;
  out.id = "vision";
  out.title = "sim vision (rendered + detected)";
  out.training_rule = "a vision-mode tour of its own (seed " + std::to_string(s.training_seed) + ", " +
                      std::to_string(s.training_frames) + " frames); evaluated: seed " + std::to_string(s.seed) + ", " +
                      std::to_string(s.frames) + " frames";
  if (!entry.usable()) {
    if (say && entry.complete())
      say("vision: the cache entry " + entry.dir().string() + " changed since it was made: making it again");
    const fs::path dir = entry.building();
    if (say)
      say("vision: rendering and detecting the training tour (" + std::to_string(s.training_frames) + " frames)");
    simulate_vision(loader, s.training_frames, s.training_seed, dir / "training.csv");
    if (say) say("vision: training the ann predictor on it (" + std::to_string(iterations) + " iterations at most)");
    train_on_every_row(dir / "training.csv", iterations, dir / "model.yml");
    if (say) say("vision: rendering and detecting the evaluation tour (" + std::to_string(s.frames) + " frames)");
    simulate_vision(loader, s.frames, s.seed, dir / "data.csv");
    entry.publish();
  } else {
    out.from_cache = true;
    if (say) say("vision: from the cache " + entry.dir().string());
  }
  out.data = entry.dir() / "data.csv";
  out.training = entry.dir() / "training.csv";
  out.model = entry.dir() / "model.yml";
  out.seconds = seconds_since(start);
  return out;
}

std::vector<std::string> dut_training_clips(const std::vector<std::string>& sorted_clips) {
  // By location (the name before its last '_': intersection, roundabout),
  // the 2nd, 4th, ... clip trains.
  std::map<std::string, int> seen;
  std::vector<std::string> out;
  for (const auto& clip : sorted_clips) {
    const auto cut = clip.rfind('_');
    const std::string location = cut == std::string::npos ? std::string() : clip.substr(0, cut);
    if (seen[location]++ % 2 == 1) out.push_back(clip);
  }
  return out;
}

PreparedSource prepare_dut_source(const fs::path& dut_dir, int iterations, const fs::path& cache,
                                  const StageReporter& say) {
  const auto start = std::chrono::steady_clock::now();
  if (!fs::is_directory(dut_dir))
    throw std::invalid_argument("the DUT folder " + dut_dir.string() +
                                " does not exist (give the folder with frames.csv and trajectories/)");
  // Every input file, by content: same tracks, same entry, wherever they are.
  std::vector<fs::path> inputs{dut_dir / "frames.csv"};
  for (const char* sub : {"trajectories", "trajectories_filtered"})
    if (fs::is_directory(dut_dir / sub))
      for (const auto& e : fs::directory_iterator(dut_dir / sub))
        if (e.path().extension() == ".csv") inputs.push_back(e.path());
  std::sort(inputs.begin(), inputs.end());
  std::uint64_t content = kFnv1aBasis;
  for (const auto& f : inputs) {
    const std::string name = f.lexically_relative(dut_dir).string();
    content = fnv1a(content, name.data(), name.size());
    if (fs::exists(f)) content = hash_file(content, f);
  }
  std::ostringstream key;
  key << "dut format=" << kCacheFormat << " content=" << hex(content) << " iterations=" << iterations << "\n"
      << build_identity(self_executable()) << "\n";
  CacheEntry entry(cache, "dut", key.str());
  PreparedSource out;
  out.id = "dut";
  out.title = "DUT (real drone-view tracks)";
  if (!entry.usable()) {
    if (say && entry.complete())
      say("dut: the cache entry " + entry.dir().string() + " changed since it was made: making it again");
    const fs::path dir = entry.building();
    if (say) say("dut: importing " + dut_dir.string());
    const auto clips = import_dut(dut_dir, dir / "clips");
    std::vector<std::string> names;
    for (const auto& c : clips) names.push_back(c.clip);
    std::sort(names.begin(), names.end());
    const std::vector<std::string> training = dut_training_clips(names);
    // Both files in the replay layout, each clip's vehicles as streams "clip/vehicle".
    OutputFile train_writer(dir / "training.csv"), data_writer(dir / "data.csv");
    std::size_t columns_written = 0;
    for (const auto& name : names) {
      const bool trains = std::find(training.begin(), training.end(), name) != training.end();
      std::ifstream in(dir / "clips" / (name + ".csv"));
      std::string line;
      if (!std::getline(in, line) || line.rfind("stream,", 0) != 0)
        throw std::runtime_error("DUT import of " + name + " has no stream column");
      if (columns_written++ == 0) {
        train_writer.stream() << line << "\n";
        data_writer.stream() << line << "\n";
      }
      std::ostream& to = trains ? train_writer.stream() : data_writer.stream();
      while (std::getline(in, line))
        if (!line.empty()) to << name << "/" << line << "\n";
    }
    train_writer.commit();
    data_writer.commit();
    fs::remove_all(dir / "clips");
    std::string list;
    for (const auto& t : training) list += (list.empty() ? "" : ", ") + t;
    {
      std::ofstream rule(dir / "training_clips.txt");
      rule << list << "\n";
    }
    if (say)
      say("dut: training the ann predictor on " + std::to_string(training.size()) + " of " +
          std::to_string(names.size()) + " clips (" + std::to_string(iterations) + " iterations at most)");
    train_on_every_row(dir / "training.csv", iterations, dir / "model.yml");
    entry.publish();
  } else {
    out.from_cache = true;
    if (say) say("dut: from the cache " + entry.dir().string());
  }
  std::string clips;
  std::getline(std::ifstream(entry.dir() / "training_clips.txt"), clips);
  out.training_rule = "other clips of the same locations (every second clip by name trains: " + clips + ")";
  out.data = entry.dir() / "data.csv";
  out.training = entry.dir() / "training.csv";
  out.model = entry.dir() / "model.yml";
  out.seconds = seconds_since(start);
  return out;
}

}  // namespace confgate::evaluation
